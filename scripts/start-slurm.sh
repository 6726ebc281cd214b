#!/usr/bin/env bash
# Starts a one-node Slurm cluster on this machine: Debian 12's slurm-wlm (22.05) and munge,
# slurmctld and slurmd on localhost, the node's CPUs and memory this machine's. The slurm
# executor's tests (`--executor slurm`, tests/slurm.rs) run against it, and a user can try
# the executor on a workstation with it before taking a folder to a real cluster.
#
# Idempotent: where Slurm already answers and takes a job (this cluster started before, or a
# real cluster this machine is a client of) it says so and changes nothing. Otherwise it
# installs slurm-wlm and munge with apt-get where they are missing, writes
# /etc/slurm/slurm.conf (only where there is none, or where the one there is this script's
# own), starts munged, slurmctld and slurmd, and waits until a job runs on the node.
# Needs root (or sudo) for that; where it cannot, it says what is missing and why, with the
# daemons' logs, and exits non-zero.

set -euo pipefail

conf=/etc/slurm/slurm.conf
marker="# Written by sheetflow's scripts/start-slurm.sh"

# A job through the whole chain (munge, slurmctld, slurmd, slurmstepd) within `timeout`.
takes_a_job() {
    command -v srun >/dev/null 2>&1 && timeout "$1" srun --quiet --ntasks=1 --time=1 true >/dev/null 2>&1
}

if command -v sinfo >/dev/null 2>&1 && timeout 10 sinfo -h >/dev/null 2>&1 && takes_a_job 30; then
    echo "Slurm is running: $(sinfo -h -o '%P %D node(s) %c CPUs %T' | head -n 1)."
    exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
    as_root=()
elif command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
else
    echo "error: starting a local Slurm cluster needs root (to install slurm-wlm and munge and to run" >&2
    echo "slurmctld and slurmd); run this script as root, or point it at a cluster whose sinfo answers here" >&2
    exit 1
fi

missing=()
for tool in sbatch squeue srun slurmctld slurmd munged; do
    command -v "$tool" >/dev/null 2>&1 || [ -x "/usr/sbin/$tool" ] || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "error: Slurm is missing (${missing[*]}) and apt-get is not available: install Slurm 22.05 or" >&2
        echo "newer (slurmctld, slurmd and the client commands) and munge by hand" >&2
        exit 1
    fi
    echo "Installing Debian's slurm-wlm and munge (missing: ${missing[*]})."
    export DEBIAN_FRONTEND=noninteractive
    "${as_root[@]}" apt-get update -qq || echo "warning: apt-get update failed; trying the install with the current lists" >&2
    "${as_root[@]}" apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

# munge: the key the package made, or a new one; munged runs as its own user.
if ! (munge -n | unmunge) >/dev/null 2>&1; then
    if [ ! -s /etc/munge/munge.key ]; then
        "${as_root[@]}" mungekey --create --keyfile /etc/munge/munge.key
        "${as_root[@]}" chown munge:munge /etc/munge/munge.key
        "${as_root[@]}" chmod 0400 /etc/munge/munge.key
    fi
    "${as_root[@]}" install -d -o munge -g munge -m 0755 /run/munge
    "${as_root[@]}" install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    "${as_root[@]}" runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do
        (munge -n | unmunge) >/dev/null 2>&1 && break
        sleep 0.2
    done
    if ! (munge -n | unmunge) >/dev/null 2>&1; then
        echo "error: munged did not start, so Slurm cannot authenticate; its log:" >&2
        tail -n 20 /var/log/munge/munged.log >&2 || true
        exit 1
    fi
fi

# The cluster's configuration: this machine as its one node, as slurmd sees it.
if [ -e "$conf" ] && ! grep -qF "$marker" "$conf"; then
    echo "error: $conf exists and was not written by this script, but Slurm does not take a job here." >&2
    echo "Fix that cluster (sinfo, and the logs its SlurmctldLogFile and SlurmdLogFile name), or move" >&2
    echo "$conf aside to let this script write a one-node cluster of its own." >&2
    exit 1
fi
host=$(hostname -s)
node=$(/usr/sbin/slurmd -C | head -n 1 | sed -e "s/^NodeName=[^ ]*/NodeName=$host NodeAddr=127.0.0.1/")
"${as_root[@]}" install -d -m 0755 /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
"${as_root[@]}" tee "$conf" >/dev/null <<EOF
$marker: a one-node cluster on this machine,
# for sheetflow's --executor slurm. Run the script again to restart it; remove this file to
# take it away.
ClusterName=sheetflow
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
InactiveLimit=0
MinJobAge=300
KillWait=10
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

# Daemons left from an earlier start with another configuration are stopped first.
for daemon in slurmd slurmctld; do
    if pkill -x "$daemon" 2>/dev/null; then
        for _ in $(seq 50); do
            pgrep -x "$daemon" >/dev/null || break
            sleep 0.2
        done
    fi
done
"${as_root[@]}" /usr/sbin/slurmctld
"${as_root[@]}" /usr/sbin/slurmd

started=$SECONDS
until takes_a_job 20; do
    if [ $((SECONDS - started)) -gt 90 ]; then
        echo "error: slurmctld and slurmd were started but no job ran within 90 s; their logs:" >&2
        tail -n 15 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
        sinfo -N -l >&2 || true
        exit 1
    fi
    # A node that was down when slurmctld last saw it is put back.
    scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
    sleep 1
done
echo "Slurm is running: $(sinfo -h -o '%P %D node(s) %c CPUs %T' | head -n 1)."

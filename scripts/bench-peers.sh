#!/usr/bin/env bash
# Benchmarks sheetflow against the peer DEM codes LAMMPS and LIGGGHTS on the reference scene.
#
# The script installs LAMMPS, LIGGGHTS and OpenMPI from Debian when they are missing, builds
# sheetflow in release mode, lets `sheetflow bench --write-peers DIR` write the peer inputs for the
# settled reference bed into DIR (output/bench-peers), and then runs, ROUNDS times (default 1), at 1
# and at 2 processes or threads: sheetflow, LAMMPS and LIGGGHTS, one after the other. Every code runs
# the settled bed and then the shaken bed. The logs stay in DIR.
#
# It prints a table of the wall-clock time per particle and step in nanoseconds for each code, phase
# and process count (the best of the rounds), and ends with one line per peer code giving the
# peer's total time per particle-step (settled and shaken together) divided by sheetflow's at the
# same process or thread count.
#
# Environment: ROUNDS (number of rounds, default 1); SCALE (the scene SCALE times longer, with as
# many times the grains at the same depth, `sheetflow bench --scale`; default 1, its inputs and logs
# in output/bench-peers-xSCALE); STEPS (the steps of each phase for every code, `sheetflow bench
# --steps`; default the case's 20,000); PROCS (the process and thread counts, default "1 2").
# CARGO_BUILD_JOBS limits the build's jobs as usual.

set -euo pipefail

ROUNDS="${ROUNDS:-1}"
SCALE="${SCALE:-1}"
STEPS="${STEPS:-}"
[[ "$SCALE" =~ ^[1-9][0-9]*$ ]] || { echo "bench-peers: error: SCALE=$SCALE is not a whole number of at least 1" >&2; exit 1; }
[[ -z "$STEPS" || "$STEPS" =~ ^[1-9][0-9]*$ ]] || { echo "bench-peers: error: STEPS=$STEPS is not a whole number of at least 1" >&2; exit 1; }
read -r -a COUNTS <<<"${PROCS:-1 2}"
for n in "${COUNTS[@]}"; do
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "bench-peers: error: PROCS holds '$n', not a whole number of at least 1" >&2; exit 1; }
done
((${#COUNTS[@]} > 0)) || { echo "bench-peers: error: PROCS is empty; give the process counts, e.g. PROCS=\"1 2\"" >&2; exit 1; }
# The flags every sheetflow bench call takes: the scale, and the steps where STEPS is set.
scene=(--scale "$SCALE")
[[ -z "$STEPS" ]] || scene+=(--steps "$STEPS")

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"
dir="output/bench-peers"
[[ "$SCALE" == 1 ]] || dir="output/bench-peers-x$SCALE"
sheetflow="target/release/sheetflow"

die() {
    echo "bench-peers: error: $*" >&2
    exit 1
}

note() {
    echo "bench-peers: $*" >&2
}

[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || die "ROUNDS must be a positive integer, not '$ROUNDS'"

# Installs the peer codes and OpenMPI from Debian where they are missing.
install_peers() {
    local missing=()
    command -v lmp >/dev/null 2>&1 || missing+=(lammps)
    command -v liggghts >/dev/null 2>&1 || missing+=(liggghts)
    command -v mpirun >/dev/null 2>&1 || missing+=(openmpi-bin)
    ((${#missing[@]} == 0)) && return 0

    command -v apt-get >/dev/null 2>&1 ||
        die "${missing[*]} not installed and apt-get is not available; install LAMMPS (binary lmp, with the GRANULAR package), LIGGGHTS 3.8 (binary liggghts) and OpenMPI (mpirun) by hand"
    local sudo=()
    if ((EUID != 0)); then
        command -v sudo >/dev/null 2>&1 || die "${missing[*]} not installed, and installing needs root or sudo"
        sudo=(sudo)
    fi
    note "installing ${missing[*]} from Debian"
    if ! apt-cache show "${missing[@]}" >/dev/null 2>&1 ||
        [[ -z "$(apt-cache policy "${missing[@]}" | awk '$1 == "Candidate:" && $2 != "(none)"')" ]]; then
        "${sudo[@]}" apt-get update
    fi
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}" ||
        die "apt-get could not install ${missing[*]}"
}

install_peers
for exe in lmp liggghts mpirun; do
    command -v "$exe" >/dev/null 2>&1 || die "$exe is still missing after the install step"
done
lmp_help="$(lmp -h 2>/dev/null || true)"
grep -q 'gran/hooke/history' <<<"$lmp_help" || die "this LAMMPS (lmp) lacks the GRANULAR package (pair style gran/hooke/history)"

note "building sheetflow"
cargo build --release
[[ -x "$sheetflow" ]] || die "cargo build did not produce $sheetflow"

mkdir -p "$dir"
rm -f "$dir"/lammps.in "$dir"/lammps.data "$dir"/liggghts.in "$dir"/liggghts.data
note "writing the peer inputs into $dir"
"$sheetflow" bench "${scene[@]}" --write-peers "$dir"
for f in lammps.in lammps.data liggghts.in liggghts.data; do
    [[ -s "$dir/$f" ]] || die "sheetflow bench --write-peers did not write $dir/$f"
done

# Results, keyed "code:count:phase" with phase settled, shaken or total; each holds the best
# (smallest) time per particle-step in nanoseconds over the rounds so far.
declare -A best=()
# Particle counts seen, keyed by code, to check that all codes ran the same scene.
declare -A particles=()

# Keeps the smaller of the stored and the given value under a key of `best`.
keep_best() {
    local key="$1" value="$2"
    if [[ -z "${best[$key]:-}" ]] || awk -v a="$value" -v b="${best[$key]}" 'BEGIN { exit !(a < b) }'; then
        best[$key]="$value"
    fi
}

# Runs sheetflow with N threads in round R and records its settled, shaken and total times.
run_sheetflow() {
    local n="$1" r="$2"
    local log="$dir/sheetflow-np$n-r$r.log"
    note "round $r: sheetflow, $n thread(s)"
    "$sheetflow" bench "${scene[@]}" --threads "$n" >"$log" 2>&1 || die "sheetflow bench --threads $n failed; see $log"
    local parsed
    parsed="$(awk -v n="$n" '
        $1 == "BENCH" {
            delete v
            for (i = 2; i <= NF; i++) { k = index($i, "="); if (k) v[substr($i, 1, k - 1)] = substr($i, k + 1) }
            if (v["threads"] == n && (v["phase"] == "settled" || v["phase"] == "shaken")) {
                ns[v["phase"]] = v["ns_per_particle_step"]; steps[v["phase"]] = v["steps"]; atoms = v["particles"]
            }
        }
        END {
            if (!("settled" in ns) || !("shaken" in ns)) exit 1
            total = (ns["settled"] * steps["settled"] + ns["shaken"] * steps["shaken"]) / (steps["settled"] + steps["shaken"])
            printf "%s %s %.6g %s\n", ns["settled"], ns["shaken"], total, atoms
        }' "$log")" || die "sheetflow printed no 'BENCH phase=settled' and 'BENCH phase=shaken' lines with threads=$n; see $log"
    local settled shaken total atoms
    read -r settled shaken total atoms <<<"$parsed"
    keep_best "sheetflow:$n:settled" "$settled"
    keep_best "sheetflow:$n:shaken" "$shaken"
    keep_best "sheetflow:$n:total" "$total"
    particles[sheetflow]="$atoms"
}

# Runs a peer code (lammps or liggghts) on N MPI processes in round R and records its times.
run_peer() {
    local code="$1" n="$2" r="$3"
    local exe input name
    case "$code" in
        lammps) exe=lmp input=lammps.in name=LAMMPS ;;
        liggghts) exe=liggghts input=liggghts.in name=LIGGGHTS ;;
        *) die "unknown peer code $code" ;;
    esac
    local log="$code-np$n-r$r.log" screen="$code-np$n-r$r.screen"
    local launch=("$exe")
    ((n > 1)) && launch=(mpirun --allow-run-as-root -np "$n" "$exe")
    note "round $r: $name, $n process(es)"
    rm -f "$dir/$log"
    (cd "$dir" && OMP_NUM_THREADS=1 "${launch[@]}" -in "$input" -log "$log" >"$screen" 2>&1) ||
        die "$name on $n process(es) failed; see $dir/$log and $dir/$screen"
    [[ -f "$dir/$log" ]] || die "$name on $n process(es) wrote no log $dir/$log; see $dir/$screen"
    if grep -q '^ERROR' "$dir/$log" "$dir/$screen"; then
        die "$name on $n process(es) reported an error; see $dir/$log"
    fi
    grep -h '^WARNING' "$dir/$log" | grep -v 'New thermo_style command' | sort -u | sed "s/^/bench-peers: $name: /" >&2 || true
    local loops
    loops="$(awk '$1 == "Loop" && $2 == "time" && $3 == "of" { print $4, $6, $9, $12 }' "$dir/$log")"
    [[ -n "$loops" ]] || die "$name on $n process(es) produced no 'Loop time' line; see $dir/$log"
    local count
    count="$(wc -l <<<"$loops")"
    ((count == 2)) || die "$name on $n process(es) produced $count 'Loop time' line(s), not 2 (settled and shaken); see $dir/$log"
    local parsed
    parsed="$(awk -v n="$n" '
        { if ($2 != n) bad = 1; sec[NR] = $1; ps[NR] = $3 * $4; atoms = $4 }
        END {
            if (bad || ps[1] <= 0 || ps[2] <= 0) exit 1
            printf "%.6g %.6g %.6g %s\n", sec[1] / ps[1] * 1e9, sec[2] / ps[2] * 1e9, (sec[1] + sec[2]) / (ps[1] + ps[2]) * 1e9, atoms
        }' <<<"$loops")" || die "$name's 'Loop time' lines in $dir/$log do not show $n process(es) and a positive number of steps and atoms"
    local settled shaken total atoms
    read -r settled shaken total atoms <<<"$parsed"
    keep_best "$code:$n:settled" "$settled"
    keep_best "$code:$n:shaken" "$shaken"
    keep_best "$code:$n:total" "$total"
    particles[$code]="$atoms"
    local dangerous
    dangerous="$(awk '/^Dangerous builds/ { s += $NF } END { print s + 0 }' "$dir/$log")"
    ((dangerous == 0)) || note "warning: $name on $n process(es) had $dangerous dangerous neighbour-list builds"
}

for ((r = 1; r <= ROUNDS; r++)); do
    for n in "${COUNTS[@]}"; do
        run_sheetflow "$n" "$r"
        run_peer lammps "$n" "$r"
        run_peer liggghts "$n" "$r"
    done
done

for code in lammps liggghts; do
    if [[ "${particles[$code]}" != "${particles[sheetflow]}" ]]; then
        note "warning: $code ended with ${particles[$code]} atoms but sheetflow reported ${particles[sheetflow]} particles"
    fi
done

echo
echo "Wall-clock time per particle-step in ns, best of $ROUNDS round(s); total = settled and shaken together"
printf '%-10s %6s %10s %10s %10s\n' code procs settled shaken total
for code in sheetflow lammps liggghts; do
    for n in "${COUNTS[@]}"; do
        printf '%-10s %6s %10.2f %10.2f %10.2f\n' "$code" "$n" \
            "${best[$code:$n:settled]}" "${best[$code:$n:shaken]}" "${best[$code:$n:total]}"
    done
done
echo

for code in lammps liggghts; do
    case "$code" in
        lammps) name=LAMMPS ;;
        liggghts) name=LIGGGHTS ;;
    esac
    line="speedup vs $name:"
    for n in "${COUNTS[@]}"; do
        line+="$(awk -v n="$n" -v p="${best[$code:$n:total]}" -v s="${best[sheetflow:$n:total]}" \
            'BEGIN { printf " %d %s %.2fx,", n, (n == 1 ? "process or thread" : "processes or threads"), p / s }')"
    done
    echo "${line%,}"
done

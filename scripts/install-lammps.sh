#!/usr/bin/env bash
# Installs the second DEM engine a case may choose (`[engine] kind = "lammps"`): Debian's
# LAMMPS (20220106) as its shared library `liblammps.so.0`, which sheetflow loads at run time,
# with its GRANULAR package, and Open MPI's `mpirun`, which starts its processes.
#
# Idempotent: does nothing when liblammps.so.0 and mpirun are already there. Needs apt-get and
# root (or sudo). Where neither is available it says so and exits non-zero, naming what to
# install by hand.

set -euo pipefail

have_library() {
    if [ -n "${SHEETFLOW_LIBLAMMPS:-}" ]; then
        [ -f "$SHEETFLOW_LIBLAMMPS" ]
    else
        /sbin/ldconfig -p 2>/dev/null | grep -q 'liblammps\.so\.0 '
    fi
}

missing=()
have_library || missing+=(liblammps.so.0)
command -v mpirun >/dev/null 2>&1 || missing+=(mpirun)
if [ ${#missing[@]} -eq 0 ]; then
    echo "LAMMPS is installed ($(command -v mpirun), liblammps.so.0)."
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "error: LAMMPS is missing (${missing[*]}) and apt-get is not available." >&2
    echo "Install LAMMPS (20220106 or newer, with its GRANULAR package) as a shared library and an MPI" >&2
    echo "with mpirun; set SHEETFLOW_LIBLAMMPS to the library's path where it is not on the loader's path." >&2
    exit 1
fi

if [ "$(id -u)" -eq 0 ]; then
    as_root=()
elif command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
else
    echo "error: installing LAMMPS needs root; run: sudo apt-get install -y liblammps0 openmpi-bin" >&2
    exit 1
fi

echo "Installing Debian's LAMMPS library and Open MPI (missing: ${missing[*]})."
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq || echo "warning: apt-get update failed; trying the install with the current lists" >&2
"${as_root[@]}" apt-get install -y -qq --no-install-recommends liblammps0 lammps openmpi-bin

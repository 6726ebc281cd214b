#!/usr/bin/env bash
# Installs the fluid solver the cross-check and the coupled runs use: Debian's `openfoam`
# package (v1912, binaries in /usr/bin, data in /usr/share/openfoam).
#
# Idempotent: does nothing when pimpleFoam, boundaryFoam and blockMesh are already on PATH.
# Needs apt-get and root (or sudo). Where neither is available it says so and exits non-zero,
# naming what to install by hand.

set -euo pipefail

needed=(pimpleFoam boundaryFoam blockMesh postProcess)
missing=()
for tool in "${needed[@]}"; do
    command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "OpenFOAM is installed ($(command -v pimpleFoam))."
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "error: OpenFOAM is missing (${missing[*]} not on PATH) and apt-get is not available." >&2
    echo "Install OpenFOAM v1912 or newer so that pimpleFoam, boundaryFoam, blockMesh and postProcess" >&2
    echo "are on PATH, and set WM_PROJECT_DIR to its data folder (Debian: /usr/share/openfoam)." >&2
    exit 1
fi

if [ "$(id -u)" -eq 0 ]; then
    as_root=()
elif command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
else
    echo "error: installing OpenFOAM needs root; run: sudo apt-get install -y openfoam" >&2
    exit 1
fi

echo "Installing Debian's openfoam package (missing: ${missing[*]})."
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq || echo "warning: apt-get update failed; trying the install with the current lists" >&2
"${as_root[@]}" apt-get install -y -qq --no-install-recommends openfoam

for tool in "${needed[@]}"; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "error: apt-get installed openfoam but $tool is still not on PATH" >&2
        exit 1
    fi
done
echo "OpenFOAM is installed ($(command -v pimpleFoam))."

#!/usr/bin/env bash
# Installs the independent VTK reader the export test reads our ParaView files back with:
# Debian's python3-vtk9 (VTK 9.1, importable from /usr/bin/python3 only; the python3 on PATH
# may be another interpreter). Idempotent; says what to do where apt-get is not available.

set -euo pipefail

if /usr/bin/python3 -c "import vtk" >/dev/null 2>&1; then
    echo "python3-vtk9 is installed ($(/usr/bin/python3 -c 'import vtk; print(vtk.vtkVersion.GetVTKVersion())'))."
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "error: /usr/bin/python3 cannot import vtk and apt-get is not available: install VTK's Python" >&2
    echo "bindings (Debian: python3-vtk9) so that /usr/bin/python3 -c 'import vtk' works." >&2
    exit 1
fi
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get install -y -qq --no-install-recommends python3-vtk9 \
    || { "${as_root[@]}" apt-get update -qq && "${as_root[@]}" apt-get install -y -qq --no-install-recommends python3-vtk9; }
/usr/bin/python3 -c "import vtk" || { echo "error: python3-vtk9 installed but /usr/bin/python3 cannot import vtk" >&2; exit 1; }
echo "python3-vtk9 is installed."

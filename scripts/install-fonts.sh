#!/usr/bin/env bash
# Installs the TrueType font the program's PNG charts are lettered with (Debian's
# fonts-dejavu-core). Idempotent; says what to do where apt-get is not available.

set -euo pipefail

if [ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ]; then
    echo "DejaVu Sans is installed."
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "error: no DejaVu Sans font and no apt-get: install a TrueType sans-serif font" >&2
    echo "(DejaVu Sans, Liberation Sans or FreeSans) for the charts." >&2
    exit 1
fi
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get install -y -qq --no-install-recommends fonts-dejavu-core \
    || { "${as_root[@]}" apt-get update -qq && "${as_root[@]}" apt-get install -y -qq --no-install-recommends fonts-dejavu-core; }
echo "DejaVu Sans is installed."

#!/usr/bin/env bash
# Times a coupled case end to end with two builds of sheetflow side by side: a base commit and the
# working tree. Each round runs, for each build in turn, `sheetflow run` of the case over PERIODS
# flow periods in a fresh folder (the bed settled there) and `sheetflow post` on it, and takes the
# wall clock of both together: the time a user waits for a result. Rounds alternate the builds so
# that the shared machine's drift falls on both alike.
#
# Usage: BASE=<commit> [PERIODS=P] [ROUNDS=R] [THREADS=N] scripts/bench-end-to-end.sh CASE.toml
#   BASE     the commit to compare with (required; built in a worktree under output/, with its
#            own target folder)
#   PERIODS  flow periods of each run (default 0.2)
#   ROUNDS   rounds (default 2)
#   THREADS  threads of each run (default: all cores)
#   The working tree's case file is given to both builds, with its coupling.periods replaced;
#   a case option the base build does not know makes it fail with its own error.
#
# Prints each run's seconds, the best of the rounds per build, and base ÷ working tree. Runs and
# logs stay in output/bench-end-to-end. CARGO_BUILD_JOBS limits the builds' jobs as usual.

set -euo pipefail

die() {
    echo "bench-end-to-end: error: $*" >&2
    exit 1
}
note() {
    echo "bench-end-to-end: $*" >&2
}

[[ $# -eq 1 ]] || die "give one coupled case file, e.g. BASE=e2d0f95 scripts/bench-end-to-end.sh cases/paper-coupled.toml"
[[ -n "${BASE:-}" ]] || die "BASE is not set: name the commit to compare with, e.g. BASE=e2d0f95"
PERIODS="${PERIODS:-0.2}"
ROUNDS="${ROUNDS:-2}"
[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || die "ROUNDS=$ROUNDS is not a whole number of at least 1"
[[ "$PERIODS" =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]] || die "PERIODS=$PERIODS is not a positive number"
threads=()
[[ -z "${THREADS:-}" ]] || threads=(--threads "$THREADS")

case_file="$(realpath "$1")" || die "cannot find the case file $1"
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"
dir="$repo_root/output/bench-end-to-end"
mkdir -p "$dir"

# shellcheck source=scripts/base-build.sh
source "$repo_root/scripts/base-build.sh"
build_both "$dir" "$BASE" --bin sheetflow
declare -A binary=([base]="$worktree/target/release/sheetflow" [new]="$repo_root/target/release/sheetflow")

# The case with its periods replaced: exactly one `periods = ...` line, in [coupling].
name="$(basename "$case_file" .toml)"
case_copy="$dir/$name.toml"
count="$(awk '/^\[/ { section = $0 } section == "[coupling]" && /^periods[ \t]*=/ { n++ } END { print n + 0 }' "$case_file")"
((count == 1)) || die "$case_file has $count 'periods = ' lines in [coupling], not 1; set coupling.periods there"
awk -v p="$PERIODS" '/^\[/ { section = $0 } section == "[coupling]" && /^periods[ \t]*=/ { print "periods = " p; next } { print }' \
    "$case_file" >"$case_copy"

declare -A best=()
for ((r = 1; r <= ROUNDS; r++)); do
    for build in base new; do
        out="$dir/$build-r$r"
        rm -rf "$out"
        log="$dir/$build-r$r.log"
        note "round $r: $build"
        start="$(date +%s.%N)"
        "${binary[$build]}" run "$case_copy" --out "$out" "${threads[@]}" >"$log" 2>&1 ||
            die "$build: sheetflow run failed; see $log"
        "${binary[$build]}" post "$out" >>"$log" 2>&1 || die "$build: sheetflow post failed; see $log"
        seconds="$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')"
        echo "round $r $build $seconds s"
        if [[ -z "${best[$build]:-}" ]] || awk -v a="$seconds" -v b="${best[$build]}" 'BEGIN { exit !(a < b) }'; then
            best[$build]="$seconds"
        fi
    done
done

echo
echo "$name, $PERIODS periods, run + post, best of $ROUNDS round(s):"
echo "base ($base): ${best[base]} s"
echo "working tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo ', with changes')): ${best[new]} s"
awk -v a="${best[base]}" -v b="${best[new]}" 'BEGIN { printf "base / working tree = %.3f\n", a / b }'

#!/usr/bin/env bash
# Holds the working tree's outputs against a base commit's, file by file: the check of a change
# that must not change a result (a refactoring). Each build in turn runs the same commands into
# a folder of its own:
#   quick      sheetflow run cases/quick.toml                     (a coupled one-way run)
#   two-way    the same case with [coupling] mode = "two-way"      (a coupled two-way run)
#   ensemble   sheetflow ensemble cases/quick.toml --members 2, then sheetflow post on it
#   dem        sheetflow validate dem
#   coupling   sheetflow validate coupling
#   fluid      sheetflow validate fluid cases/column.toml          (with OpenFOAM on PATH)
# and then every file of the base's folders is compared byte for byte with the working tree's
# (`cmp`). Files that hold wall-clock times or the run folder's path cannot match: a JSON file
# is compared with them taken out (with jq), a text file without the lines that quote a time;
# each such file is listed as "timings and the folder's path removed", and OpenFOAM's own logs
# are listed as not compared. Any other difference is printed, and the script exits 1.
#   COMPARE_ONLY=1 compares the folders of the last run again without running anything.
#
# Usage: BASE=<commit> [THREADS=N] scripts/compare-outputs.sh
#   BASE     the commit to compare with (built in a worktree under output/, own target folder)
#   THREADS  threads of each run (default 1: the results do not depend on it, the time does)
# Runs and logs stay in output/compare-outputs.

set -euo pipefail

die() {
    echo "compare-outputs: error: $*" >&2
    exit 1
}
note() {
    echo "compare-outputs: $*" >&2
}

[[ -n "${BASE:-}" ]] || die "BASE is not set: name the commit to compare with, e.g. BASE=09d572b"
THREADS="${THREADS:-1}"
command -v jq >/dev/null || die "jq is not installed: apt-get install jq"
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"
dir="$repo_root/output/compare-outputs"
mkdir -p "$dir"

# shellcheck source=scripts/base-build.sh
source "$repo_root/scripts/base-build.sh"
build_both "$dir" "$BASE" --bins
declare -A binary=([base]="$worktree/target/release/sheetflow" [new]="$repo_root/target/release/sheetflow")

two_way="$dir/quick-two-way.toml"
sed 's/^mode = "one-way"/mode = "two-way"/' cases/quick.toml >"$two_way"
grep -q '^mode = "two-way"' "$two_way" || die "cases/quick.toml has no line mode = \"one-way\" to turn two-way"

for build in base new; do
    [[ -z "${COMPARE_ONLY:-}" ]] || break
    out="$dir/$build"
    rm -rf "$out"
    mkdir -p "$out"
    bin="${binary[$build]}"
    note "$build: runs into $out"
    (
        set -x
        "$bin" run cases/quick.toml --out "$out/quick" --threads "$THREADS"
        "$bin" run "$two_way" --out "$out/two-way" --threads "$THREADS"
        "$bin" ensemble cases/quick.toml --members 2 --out "$out/ensemble" --threads-per-member "$THREADS" --jobs 2
        "$bin" post "$out/ensemble"
        "$bin" validate dem --out "$out/dem" --threads "$THREADS"
        "$bin" validate coupling --out "$out/coupling"
        if command -v pimpleFoam >/dev/null; then
            "$bin" validate fluid cases/column.toml --out "$out/fluid"
        fi
    ) >"$dir/$build.log" 2>&1 || die "the $build build's commands failed; see $dir/$build.log"
done

# What cannot match between two builds' runs: wall-clock times (a key that names one, a
# stage's seconds, a figure named "... wall time, s" or "... s" of meshing, the speed-up they
# give), the run folder's own path (base/ or new/), and OpenFOAM's own logs (its clock, host
# and process id). Everything else must be the same byte for byte.
timing='wall|seconds|elapsed|per_step|steps_per_second|ns_per|non_dem_fraction|duration'
json_filter="walk(if type == \"object\" then with_entries(select(.key | test(\"$timing\") | not)) \
  elif type == \"array\" and length == 2 and (.[0] | type) == \"string\" and (.[0] | test(\"wall time|speed-up|meshing and reading\")) then null \
  elif type == \"string\" then sub(\"/compare-outputs/(base|new)/\"; \"/compare-outputs/RUN/\") else . end)"
text_filter() {
    grep -Eiv 'wall|[0-9] ?s\b|seconds|elapsed|speed-up|meshing and reading' "$1" | sed -E 's#/compare-outputs/(base|new)/#/compare-outputs/RUN/#g'
}
status=0
same=0
while IFS= read -r -d '' file; do
    rel="${file#"$dir/base/"}"
    other="$dir/new/$rel"
    if [[ ! -f "$other" ]]; then
        echo "missing in the working tree's outputs: $rel"
        status=1
        continue
    fi
    if cmp -s "$file" "$other"; then
        same=$((same + 1))
        continue
    fi
    case "$rel" in
    */openfoam/log.*)
        echo "not compared, OpenFOAM's own log: $rel"
        continue
        ;;
    *.json)
        if cmp -s <(jq -S "$json_filter" "$file") <(jq -S "$json_filter" "$other"); then
            echo "same, timings and the folder's path removed: $rel"
            continue
        fi
        ;;
    *.md | *.log | *.csv)
        if cmp -s <(text_filter "$file") <(text_filter "$other"); then
            echo "same, timings and the folder's path removed: $rel"
            continue
        fi
        ;;
    esac
    echo "differs: $rel"
    status=1
done < <(find "$dir/base" -type f -print0 | sort -z)
while IFS= read -r -d '' file; do
    rel="${file#"$dir/new/"}"
    [[ -f "$dir/base/$rel" ]] || {
        echo "new in the working tree's outputs: $rel"
        status=1
    }
done < <(find "$dir/new" -type f -print0 | sort -z)
echo "byte-identical: $same files"
exit "$status"

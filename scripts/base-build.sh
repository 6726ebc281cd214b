# Sourced by the scripts that hold the working tree against a base commit (bench-end-to-end.sh,
# compare-outputs.sh): `build_both DIR BASE CARGO_ARGS...` checks the commit BASE out into a
# worktree DIR/base-COMMIT (once; it has its own target folder), builds it and the working tree
# with `cargo build --release CARGO_ARGS...`, logs in DIR, and sets `worktree` to the base's
# folder. The caller defines `die` and `note`.

build_both() {
    local dir="$1" base_name="$2"
    shift 2
    local base
    base="$(git rev-parse --verify --quiet "$base_name^{commit}")" ||
        die "BASE=$base_name is not a commit of this repository"
    worktree="$dir/base-$base"
    if [[ ! -d "$worktree" ]]; then
        note "checking out $base into $worktree"
        git worktree add --detach "$worktree" "$base" >"$dir/worktree.log" 2>&1 ||
            die "cannot check out $base into $worktree; see $dir/worktree.log"
    fi
    note "building the base ($base)"
    (cd "$worktree" && cargo build --release "$@") >"$dir/build-base.log" 2>&1 ||
        die "the base did not build; see $dir/build-base.log"
    note "building the working tree"
    cargo build --release "$@" >"$dir/build-new.log" 2>&1 || die "the working tree did not build; see $dir/build-new.log"
}

#!/usr/bin/env bash
# Builds and tests the whole workspace, then runs the engine's verification suite.
#
# First runs every scripts/install-*.sh, in name order, so that a test's external
# dependency (a fluid solver, a peer code) is installed by the project's own script. Then one
# build profile, release, for everything: the build of all targets, the tests (unit tests, the
# engine's verification and guard tests, tests/cli.rs against the release binary), and
# `sheetflow validate dem`, `sheetflow validate coupling` and `sheetflow validate dem --against
# lammps` (LAMMPS against the built-in engine), whose tables end with
# "N passed, 0 failed"; then the fluid
# column's cross-check against OpenFOAM on the paper's flow (oscillatory, laminar, steady,
# and over a bed held in place: the two-way terms OpenFOAM has),
# each of which exits non-zero beyond its tolerances. The installers put OpenFOAM in place,
# LAMMPS, and VTK's Python, and scripts/start-slurm.sh starts a one-node Slurm cluster here (or finds
# one running), so the tests that need them are required to run (SHEETFLOW_REQUIRE_OPENFOAM,
# SHEETFLOW_REQUIRE_VTK, SHEETFLOW_REQUIRE_SLURM, SHEETFLOW_REQUIRE_LAMMPS), not skipped.
#
# Works from any folder. CARGO_BUILD_JOBS limits the build's jobs as usual.

set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

shopt -s nullglob
installers=(scripts/install-*.sh)
shopt -u nullglob
for installer in "${installers[@]}"; do
    echo "== $installer"
    bash "$installer"
done

echo "== scripts/start-slurm.sh"
bash scripts/start-slurm.sh

echo "== cargo build --release --workspace --all-targets"
cargo build --release --workspace --all-targets

export SHEETFLOW_REQUIRE_OPENFOAM=1 SHEETFLOW_REQUIRE_VTK=1 SHEETFLOW_REQUIRE_SLURM=1 SHEETFLOW_REQUIRE_LAMMPS=1
sheetflow="${CARGO_TARGET_DIR:-target}/release/sheetflow"

echo "== cargo test --release --workspace"
cargo test --release --workspace

echo "== sheetflow validate dem"
"$sheetflow" validate dem

echo "== sheetflow validate coupling"
"$sheetflow" validate coupling

echo "== sheetflow validate dem --against lammps"
"$sheetflow" validate dem --against lammps

for mode in "" --laminar --steady --two-way; do
    echo "== sheetflow validate fluid cases/column.toml $mode"
    "$sheetflow" validate fluid cases/column.toml $mode
done

//! `sheetflow-hook SOCKET`: holds a pimpleFoam in lock-step with the DEM (see
//! `coupling::hook`).

fn main() {
    coupling::hook::main();
}

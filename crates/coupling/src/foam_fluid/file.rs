//! The file transport (restart mode): each exchange rewrites the sources and the end time,
//! runs pimpleFoam from the latest written time to the exchange time, and reads the written
//! U, k and ε back. Exact, and slow: about 0.09 s per call, most of it start-up.

use super::{write_atomically, Channel, Fields, Solver};
use crate::coupler::CouplingError;
use crate::openfoam::case::{num, time_folders, Extras};
use crate::openfoam::fields::read_field;
use crate::openfoam::FoamError;

/// One pimpleFoam call per exchange.
pub(super) struct Restarts;

impl Restarts {
    /// Writes and meshes the case for runs of one exchange interval that write their fields
    /// at its end (`substeps` fluid steps).
    pub(super) fn open(solver: &Solver, substeps: u64) -> Result<Self, FoamError> {
        solver.write_case(&Extras {
            end_time: Some(solver.interval),
            write_every: Some(substeps as usize),
            sources: "#include \"sources\"".into(),
            no_wall_probes: true,
            ..Extras::default()
        })?;
        Ok(Restarts)
    }

    /// Reads the latest written time and removes the older ones.
    fn read_written(solver: &Solver) -> Result<Fields, FoamError> {
        let folders = time_folders(&solver.dir)?;
        let Some((time, folder)) = folders.last().cloned() else {
            return Err(FoamError::NoOutput {
                program: "pimpleFoam".into(),
                case: solver.dir.clone(),
                what: "no time folder after 0".into(),
                log: solver.dir.join("log.pimpleFoam"),
            });
        };
        let n = solver.case.grid.len();
        let u = read_field(&folder.join("U"), n)?.internal.x();
        let (k, epsilon) = if solver.case.turbulent() {
            (
                read_field(&folder.join("k"), n)?.internal.x(),
                read_field(&folder.join("epsilon"), n)?.internal.x(),
            )
        } else {
            (vec![0.0; n], vec![0.0; n])
        };
        for (t, old) in &folders[..folders.len() - 1] {
            if *t < time {
                let _ = std::fs::remove_dir_all(old);
            }
        }
        Ok(Fields { time, u, k, epsilon })
    }
}

impl Channel for Restarts {
    /// Each call re-reads every dictionary, porosity coefficients included.
    fn implicit_drag(&self) -> bool {
        true
    }

    /// Sets the controlDict's end time to `until`, runs pimpleFoam there from the latest
    /// written time, and reads what it wrote.
    fn run_to(&mut self, solver: &Solver, until: f64) -> Result<Fields, CouplingError> {
        let control = solver.dir.join("system/controlDict");
        let dict = std::fs::read_to_string(&control).map_err(super::io(&control))?;
        let dict: String = dict
            .lines()
            .map(|l| {
                if l.starts_with("endTime") {
                    format!("endTime         {};", num(until))
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        write_atomically(&control, &(dict + "\n"))?;
        solver.foam.run("pimpleFoam", &[], &solver.dir, solver.timeout)?;
        Ok(Self::read_written(solver)?)
    }

    /// Each call ended its solver: nothing is left running.
    fn finish(&mut self, _solver: &Solver) -> Result<(), FoamError> {
        Ok(())
    }
}

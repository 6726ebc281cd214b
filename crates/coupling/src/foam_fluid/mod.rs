//! OpenFOAM as the fluid of a coupled run ([`FoamFluid`], a [`FluidSolver`]). What the
//! fluid does at an exchange (write the sources, take U, k and ε back, check them) is here;
//! how pimpleFoam is run exchange by exchange is a [`Channel`], one file each:
//!
//! - [`file::Restarts`] (`coupling.transport = "file"`): one pimpleFoam call per exchange.
//! - [`socket::Persistent`] (`"socket"`): one pimpleFoam for the whole run, held at each
//!   exchange by its hook.
//!
//! Either way a solver that exits, hangs past the timeout or writes something unreadable
//! stops the run with a [`FoamError`] that says so.

mod file;
mod socket;

pub use socket::Launch;

use crate::coupler::{CouplingError, FluidSolver, FluidSources};
use crate::exchange::Profile;
use crate::openfoam::case::{cell_zones, entry, implicit_sink, num, ColumnCase, Extras};
use crate::openfoam::{FoamError, Installation};
use crate::protocol::Stamp;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How the coupler talks to OpenFOAM (the case's `coupling.transport`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Transport {
    /// One pimpleFoam call per exchange.
    File,
    /// One running pimpleFoam in lock-step; `hook` is the path of `sheetflow-hook`.
    Socket {
        /// The hook program.
        hook: PathBuf,
    },
}

/// What a transport drives: the installation, the case folder (absolute), the column, the
/// exchange interval (s) and the longest wait for the solver.
struct Solver {
    foam: Installation,
    dir: PathBuf,
    case: ColumnCase,
    interval: f64,
    timeout: Duration,
}

impl Solver {
    /// Writes the case with the transport's `extras` and empty sources, and meshes it.
    fn write_case(&self, extras: &Extras) -> Result<(), FoamError> {
        self.case.write_with(&self.dir, extras)?;
        write_atomically(&self.dir.join("constant/sources"), "")?;
        self.foam.run("blockMesh", &[], &self.dir, self.timeout)?;
        crate::openfoam::case::mesh_centres(&self.foam, &self.dir, &self.case.grid, self.timeout)?;
        Ok(())
    }
}

/// The fields pimpleFoam hands back at the end of an exchange interval: its time (s) and
/// U (m/s), k (m²/s²) and ε (m²/s³) at the cell centres (k and ε zero for a laminar case).
struct Fields {
    time: f64,
    u: Vec<f64>,
    k: Vec<f64>,
    epsilon: Vec<f64>,
}

/// One way of running pimpleFoam exchange by exchange.
trait Channel {
    /// Whether the solver re-reads the porosity coefficients at each exchange, so that the
    /// drag's implicit part S_i can be solved implicitly.
    fn implicit_drag(&self) -> bool;
    /// Runs the solver, its sources written, to the exchange time `until` (s) and reads
    /// its fields there.
    fn run_to(&mut self, solver: &Solver, until: f64) -> Result<Fields, CouplingError>;
    /// Ends the solver and checks that it finished cleanly.
    fn finish(&mut self, solver: &Solver) -> Result<(), FoamError>;
}

/// OpenFOAM's pimpleFoam as the fluid of a coupled run.
pub struct FoamFluid {
    solver: Solver,
    channel: Box<dyn Channel>,
    latest: Profile,
    /// Wall time inside OpenFOAM calls or waiting for the solver, s.
    pub solver_seconds: f64,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FoamError + '_ {
    move |source| FoamError::Io {
        path: path.to_path_buf(),
        error: source,
    }
}

/// Writes `text` to `path` through the project's atomic writer.
fn write_atomically(path: &Path, text: &str) -> Result<(), FoamError> {
    crate::files::write_atomically(path, text.as_bytes()).map_err(|e| FoamError::Io {
        path: e.path,
        error: e.error,
    })
}

impl FoamFluid {
    /// Writes `case` (its initial state the built-in column's) into `dir`, meshes it, and
    /// prepares the transport; `substeps` fluid steps of `case.dt` make one exchange
    /// interval, and `case.steps` steps the whole run.
    pub fn start(
        foam: Installation,
        case: ColumnCase,
        dir: &Path,
        substeps: u64,
        transport: Transport,
        timeout: Duration,
    ) -> Result<Self, FoamError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        // The solver runs in the case folder: the socket's path must not be relative.
        let dir = std::fs::canonicalize(dir).map_err(io(dir))?;
        let solver = Solver {
            foam,
            dir,
            interval: case.dt * substeps as f64,
            case,
            timeout,
        };
        let channel: Box<dyn Channel> = match &transport {
            Transport::File => Box::new(file::Restarts::open(&solver, substeps)?),
            Transport::Socket { hook } => Box::new(socket::Persistent::open(&solver, substeps, hook)?),
        };
        let case = &solver.case;
        let n = case.grid.len();
        let (k, epsilon) = if case.turbulent() {
            (case.initial.k.clone(), case.initial.epsilon.clone())
        } else {
            (vec![0.0; n], vec![0.0; n])
        };
        let latest = Profile {
            stamp: Stamp { exchange: 0, time: 0.0 },
            centres: case.grid.centres.clone(),
            faces: case.grid.faces.clone(),
            u: case.initial.u.clone(),
            k,
            epsilon,
            bed_shear: None,
        };
        write_atomically(&solver.dir.join("system/topoSetDict"), &cell_zones(&case.grid)?)?;
        solver.foam.run("topoSet", &[], &solver.dir, timeout)?;
        Ok(FoamFluid {
            solver,
            channel,
            latest,
            solver_seconds: 0.0,
        })
    }

    /// The fvOptions entries of the two-way sources, per cell (each cell its own cellZone,
    /// made by topoSet at the start, the boxes of [`cell_zones`]).
    ///
    /// Where the channel re-reads porosity coefficients (file transport): the explicit part
    /// S_e (`vectorSemiImplicitSource`, specific) and the implicit coefficient S_i
    /// (`explicitPorositySource`, fixedCoeff, solved implicitly). Where it does not (socket
    /// transport, a running solver), the whole source goes into the explicit part at the
    /// velocities the grains saw, S_e − S_i u_seen (minus the drag impulse exactly); explicit
    /// drag is stable only for S_i Δt_fluid < 1, checked here.
    fn sources_text(&self, s: &FluidSources) -> Result<String, CouplingError> {
        let mut text = String::new();
        let implicit = self.channel.implicit_drag();
        for i in 0..self.solver.case.grid.len() {
            let explicit = if implicit {
                s.explicit[i]
            } else {
                let stiffness = s.implicit[i] * self.solver.case.dt;
                if stiffness >= 1.0 {
                    return Err(CouplingError::Fluid(format!(
                        "the grains' drag in fluid cell {i} has S_i Δt = {stiffness:.2} ≥ 1, unstable as the explicit \
                         source the socket transport hands a running pimpleFoam: use coupling.transport = \"file\" \
                         (implicit drag), or more coupling.fluid_steps per exchange"
                    )));
                }
                s.explicit[i] - s.implicit[i] * self.latest.u[i]
            };
            text += &entry("drag", &[("i", i.to_string()), ("Su", num(explicit))])?;
            text.push('\n');
            if s.implicit[i] > 0.0 && implicit {
                text.push_str(&implicit_sink(i, s.implicit[i])?);
            }
        }
        Ok(text)
    }

    /// Ends the solver (socket transport) and checks that it finished cleanly.
    pub fn finish(&mut self) -> Result<(), FoamError> {
        self.channel.finish(&self.solver)
    }
}

impl FluidSolver for FoamFluid {
    fn profile(&self, stamp: Stamp) -> Profile {
        let mut p = self.latest.clone();
        p.stamp = stamp;
        p
    }

    fn advance(&mut self, stamp: Stamp, sources: Option<&FluidSources>) -> Result<Profile, CouplingError> {
        let started = std::time::Instant::now();
        let text = match sources {
            Some(s) => self.sources_text(s)?,
            None => String::new(),
        };
        write_atomically(&self.solver.dir.join("constant/sources"), &text)?;
        let Fields { time, u, k, epsilon } = self.channel.run_to(&self.solver, stamp.time)?;
        let profile = Profile {
            stamp: Stamp {
                exchange: stamp.exchange,
                time,
            },
            centres: self.solver.case.grid.centres.clone(),
            faces: self.solver.case.grid.faces.clone(),
            u,
            k,
            epsilon,
            bed_shear: None,
        };
        if profile
            .u
            .iter()
            .chain(&profile.k)
            .chain(&profile.epsilon)
            .any(|v| !v.is_finite())
        {
            return Err(CouplingError::Fluid(format!(
                "OpenFOAM's profile at t = {} s is not finite",
                profile.stamp.time
            )));
        }
        self.solver_seconds += started.elapsed().as_secs_f64();
        self.latest = profile.clone();
        Ok(profile)
    }
}

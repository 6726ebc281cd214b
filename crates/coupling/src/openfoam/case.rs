//! The column cases OpenFOAM runs: the built-in column's grid, fluid, closure, forcing and
//! initial state written from the templates in the repository's `openfoam/` folder, run with
//! the stock utilities, and read back.
//!
//! - [`ColumnCase`]: pimpleFoam on the oscillatory (or steadily forced) column, k–ε or
//!   laminar; fields written every `write_every` steps, the first cell and the wall's ν_t
//!   every step.
//! - [`ChannelCase`]: boundaryFoam on the steady half channel at a given bulk velocity.

use super::fields::{read_field, read_probes, Values};
use super::{Elapsed, FoamError, Installation};
use column::{Closure, Constants, Forcing, Grid, Wall};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The column's width in x and z, m (one cell; irrelevant to a 1-D solution).
pub(crate) const WIDTH: f64 = 0.01;

/// The templates, compiled into the program so that it runs from any folder.
mod templates {
    macro_rules! template {
        ($path:literal) => {
            ($path, include_str!(concat!("../../../../openfoam/", $path)))
        };
    }
    pub const COLUMN: &[(&str, &str)] = &[
        template!("column/system/blockMeshDict"),
        template!("column/system/controlDict"),
        template!("column/system/fvSchemes"),
        template!("column/system/fvSolution"),
        template!("column/constant/transportProperties"),
        template!("column/constant/turbulenceProperties"),
        template!("column/constant/fvOptions"),
        template!("column/0/U"),
        template!("column/0/p"),
        template!("column/0/k"),
        template!("column/0/epsilon"),
        template!("column/0/nut"),
    ];
    /// The two-way run's topoSetDict, written after the mesh.
    pub const TOPO_SET: (&str, &str) = template!("column/system/topoSetDict");
    /// Dictionary entries the program puts into the files above, by name (`entries/<name>`).
    pub const ENTRIES: &[(&str, &str)] = &[
        template!("entries/firstCell"),
        template!("entries/wallNut"),
        template!("entries/profile"),
        template!("entries/exchange"),
        template!("entries/OptimisationSwitches"),
        template!("entries/nutkWallFunction"),
        template!("entries/nutkRoughWallFunction"),
        template!("entries/drag"),
        template!("entries/implicitDrag"),
        template!("entries/cellZone"),
    ];
    pub const CHANNEL: &[(&str, &str)] = &[
        template!("channel/system/controlDict"),
        template!("channel/system/fvSchemes"),
        template!("channel/system/fvSolution"),
        template!("channel/constant/transportProperties"),
    ];
}

/// The initial state of the column: one value per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Velocity, m/s.
    pub u: Vec<f64>,
    /// Turbulent kinetic energy, m²/s² (empty when laminar).
    pub k: Vec<f64>,
    /// Dissipation, m²/s³ (empty when laminar).
    pub epsilon: Vec<f64>,
}

/// The pimpleFoam column: the same problem as a built-in [`column::Column`].
#[derive(Clone, Debug)]
pub struct ColumnCase {
    /// The cells.
    pub grid: Grid,
    /// Kinematic viscosity, m²/s.
    pub viscosity: f64,
    /// Laminar or k–ε with the bed's wall function.
    pub closure: Closure,
    /// The model constants (C_μ, C₁, C₂, σ_k, σ_ε, κ, E).
    pub constants: Constants,
    /// The pressure gradient.
    pub forcing: Forcing,
    /// Time step, s.
    pub dt: f64,
    /// Steps to run from t = 0.
    pub steps: usize,
    /// Whole fields are written every this many steps.
    pub write_every: usize,
    /// The state at t = 0.
    pub initial: InitialState,
}

/// What a coupled run adds to a column case.
#[derive(Clone, Debug, Default)]
pub struct Extras {
    /// The end time, s, where it is not the case's steps × Δt (a restart run stops at each
    /// exchange).
    pub end_time: Option<f64>,
    /// Fields are written every this many steps, where not the case's `write_every`.
    pub write_every: Option<usize>,
    /// More function objects (dictionary entries of `functions`).
    pub functions: String,
    /// Top-level controlDict entries (e.g. `OptimisationSwitches`).
    pub switches: String,
    /// Whether the solver re-reads changed dictionaries while it runs.
    pub modifiable: bool,
    /// More fvOptions entries (the two-way sources).
    pub sources: String,
    /// Leave out the per-step probes of the first cell and the wall (a coupled run reads
    /// whole profiles instead).
    pub no_wall_probes: bool,
}

/// The boundaryFoam half channel.
#[derive(Clone, Debug)]
pub struct ChannelCase {
    /// The cells (bottom wall to symmetry top).
    pub grid: Grid,
    /// Kinematic viscosity, m²/s.
    pub viscosity: f64,
    /// The bed's wall function.
    pub wall: Wall,
    /// The model constants.
    pub constants: Constants,
    /// The bulk velocity held, m/s.
    pub bulk_velocity: f64,
    /// Iterations.
    pub iterations: usize,
}

/// One written time of the column.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Time, s.
    pub time: f64,
    /// Velocity per cell, m/s.
    pub u: Vec<f64>,
    /// k per cell, m²/s² (empty when laminar).
    pub k: Vec<f64>,
    /// ε per cell, m²/s³ (empty when laminar).
    pub epsilon: Vec<f64>,
    /// ν_t per cell, m²/s (empty when laminar).
    pub nut: Vec<f64>,
}

/// The bed shear of every step.
#[derive(Clone, Debug, PartialEq)]
pub struct WallSeries {
    /// Times, s.
    pub times: Vec<f64>,
    /// τ_b/ρ = (ν + ν_w) u_P / y_P, m²/s², signed with the flow: what OpenFOAM's
    /// `wallShearStress` computes, with the opposite sign.
    pub shear: Vec<f64>,
}

/// What a run of a column case returns.
#[derive(Clone, Debug)]
pub struct ColumnResult {
    /// Cell centres OpenFOAM computed, m.
    pub centres: Vec<f64>,
    /// The written times, in order.
    pub profiles: Vec<Profile>,
    /// The bed shear of every step.
    pub wall: WallSeries,
    /// Wall time of the solver (blockMesh and the centres excluded), s.
    pub solver_seconds: f64,
    /// Wall time of meshing and reading back, s.
    pub other_seconds: f64,
}

/// What a run of the channel returns.
#[derive(Clone, Debug)]
pub struct ChannelResult {
    /// The converged profile.
    pub profile: Profile,
    /// The friction velocity from the wall's ν_t, m/s.
    pub friction_velocity: f64,
    /// Wall time of the solver, s.
    pub solver_seconds: f64,
}

/// Fills `@name@` marks in `template` from `values`; a mark in the template's body (after
/// its header comment) without a value is an error (a template and the program out of
/// step). The marks are found in the template, so a value may hold an `@` (a path).
fn fill(name: &str, template: &str, values: &[(&str, String)]) -> Result<String, FoamError> {
    let header = template.find("*/").map_or(0, |end| end + 2);
    let body = &template[header..];
    let mut rest = body;
    while let Some(start) = rest.find('@') {
        let after = &rest[start + 1..];
        let key = after.split('@').next().filter(|k| after.len() > k.len());
        if !key.is_some_and(|k| values.iter().any(|(v, _)| *v == k)) {
            let at = body.len() - rest.len() + start;
            let mark: String = rest[start..].chars().take(30).collect();
            return Err(FoamError::Malformed {
                path: PathBuf::from(format!("openfoam/{name}")),
                line: body[..at].matches('\n').count() + 1,
                what: format!("template mark {mark:?} has no value (program and template out of step)"),
            });
        }
        rest = &after[key.map_or(0, |k| k.len() + 1)..];
    }
    let mut out = template.to_string();
    for (key, value) in values {
        out = out.replace(&format!("@{key}@"), value);
    }
    Ok(out)
}

/// The dictionary entry `entries/<name>` filled from `values`, without its header comment
/// and its last line break (the caller places it).
pub(crate) fn entry(name: &str, values: &[(&str, String)]) -> Result<String, FoamError> {
    let path = format!("entries/{name}");
    let (_, template) = templates::ENTRIES
        .iter()
        .find(|(p, _)| *p == path)
        .expect("an entry template of that name");
    let body = template.split_once("*/\n").map_or(*template, |(_, b)| b);
    let filled = fill(&path, body, values)?;
    Ok(filled.strip_suffix('\n').unwrap_or(&filled).to_string())
}

fn write(dir: &Path, relative: &str, text: &str) -> Result<(), FoamError> {
    let path = dir.join(relative);
    let io = |source| FoamError::Io {
        path: path.clone(),
        error: source,
    };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    std::fs::write(&path, text).map_err(io)
}

/// A number as OpenFOAM reads it back bit for bit.
pub(crate) fn num(x: f64) -> String {
    format!("{x:e}")
}

fn scalar_list(values: &[f64]) -> String {
    let mut s = format!("nonuniform List<scalar> {}\n(\n", values.len());
    for v in values {
        let _ = writeln!(s, "{}", num(*v));
    }
    s.push(')');
    s
}

fn vector_list(values: &[f64]) -> String {
    let mut s = format!("nonuniform List<vector> {}\n(\n", values.len());
    for v in values {
        let _ = writeln!(s, "({} 0 0)", num(*v));
    }
    s.push(')');
    s
}

/// The values every column template shares: mesh, fluid, constants, bed wall function.
fn common(
    grid: &Grid,
    viscosity: f64,
    constants: &Constants,
    wall: Option<Wall>,
) -> Result<Vec<(&'static str, String)>, FoamError> {
    let n = grid.len();
    let grading = (0..n)
        .map(|i| format!("({} 1 1)", num(grid.width(i) / grid.faces[n])))
        .collect::<Vec<_>>()
        .join(" ");
    let mut law = vec![
        ("Cmu", num(constants.c_mu)),
        ("kappa", num(constants.kappa)),
        ("E", num(constants.e)),
    ];
    let nut_wall = match wall {
        None | Some(Wall::Smooth) => entry("nutkWallFunction", &law),
        Some(Wall::Rough { roughness, constant }) => {
            law.extend([("Ks", num(roughness)), ("Cs", num(constant))]);
            entry("nutkRoughWallFunction", &law)
        }
    }?;
    Ok(vec![
        ("width", num(WIDTH)),
        ("height", num(grid.faces[n])),
        ("cells", n.to_string()),
        ("grading", grading),
        ("nu", num(viscosity)),
        ("Cmu", num(constants.c_mu)),
        ("C1", num(constants.c1)),
        ("C2", num(constants.c2)),
        ("sigmak", num(constants.sigma_k)),
        ("sigmaEps", num(constants.sigma_eps)),
        ("kappa", num(constants.kappa)),
        ("E", num(constants.e)),
        ("nutWall", nut_wall),
    ])
}

/// Writes the fields of folder `0` from the column templates.
fn write_initial(
    dir: &Path,
    values: &[(&str, String)],
    initial: &InitialState,
    turbulent: bool,
) -> Result<(), FoamError> {
    let fields: &[(&str, String)] = &[
        ("U", vector_list(&initial.u)),
        ("p", String::new()),
        ("k", scalar_list(&initial.k)),
        ("epsilon", scalar_list(&initial.epsilon)),
        ("nut", String::new()),
    ];
    for (name, internal) in fields {
        if !turbulent && matches!(*name, "k" | "epsilon" | "nut") {
            continue;
        }
        let relative = format!("column/0/{name}");
        let (_, template) = templates::COLUMN
            .iter()
            .find(|(p, _)| *p == relative)
            .expect("a template");
        let mut v = values.to_vec();
        v.push(("internalField", internal.clone()));
        write(dir, &format!("0/{name}"), &fill(&relative, template, &v)?)?;
    }
    Ok(())
}

impl ColumnCase {
    /// Whether the case has a turbulence model.
    pub fn turbulent(&self) -> bool {
        matches!(self.closure, Closure::KEpsilon(_))
    }

    /// Writes the case into `dir` (created if needed; an existing case there is replaced).
    pub fn write(&self, dir: &Path) -> Result<(), FoamError> {
        self.write_with(dir, &Extras::default())
    }

    /// Writes the case with the additions of a coupled run (see [`Extras`]).
    pub fn write_with(&self, dir: &Path, extras: &Extras) -> Result<(), FoamError> {
        let n = self.grid.len();
        assert!(
            self.initial.u.len() == n
                && (!self.turbulent() || (self.initial.k.len() == n && self.initial.epsilon.len() == n)),
            "one initial value per cell"
        );
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(|e| FoamError::Io {
                path: dir.to_path_buf(),
                error: e,
            })?;
        }
        let values = self.values(extras)?;
        for (path, template) in templates::COLUMN {
            if path.starts_with("column/0/") {
                continue;
            }
            let relative = path.strip_prefix("column/").expect("column template");
            write(dir, relative, &fill(path, template, &values)?)?;
        }
        write_initial(dir, &values, &self.initial, self.turbulent())?;
        write(dir, "constant/acceleration.dat", &self.acceleration_table())
    }

    /// The values of the column templates' marks: the mesh, fluid, constants and wall
    /// function ([`common`]), the run's times and output, its probes, and `extras`.
    fn values(&self, extras: &Extras) -> Result<Vec<(&'static str, String)>, FoamError> {
        let wall = match self.closure {
            Closure::KEpsilon(w) => Some(w),
            Closure::Laminar => None,
        };
        let mut values = common(&self.grid, self.viscosity, &self.constants, wall)?;
        let end = extras.end_time.unwrap_or(self.dt * self.steps as f64);
        let probe_fields = if self.turbulent() { "U k" } else { "U" };
        let first_cell = if extras.no_wall_probes {
            String::new()
        } else {
            entry(
                "firstCell",
                &[
                    ("fields", probe_fields.into()),
                    ("c", num(0.5 * WIDTH)),
                    ("y", num(self.grid.centres[0])),
                ],
            )?
        };
        let wall_probe = if self.turbulent() && !extras.no_wall_probes {
            entry("wallNut", &[("c", num(0.5 * WIDTH))])?
        } else {
            String::new()
        };
        values.extend([
            ("endTime", num(end)),
            ("deltaT", num(self.dt)),
            (
                "writeInterval",
                extras.write_every.unwrap_or(self.write_every).to_string(),
            ),
            ("firstCell", first_cell),
            ("wallProbe", wall_probe),
            ("functions", extras.functions.clone()),
            ("switches", extras.switches.clone()),
            (
                "modifiable",
                if extras.modifiable { "true" } else { "false" }.to_string(),
            ),
            ("sources", extras.sources.clone()),
            (
                "simulationType",
                if self.turbulent() { "RAS" } else { "laminar" }.to_string(),
            ),
        ]);
        Ok(values)
    }

    /// The table of a(t) = −(−(1/ρ) ∂p/∂x) at every step from −Δt to past the end
    /// (constant/acceleration.dat), so that the solver's spline passes through the exact
    /// values at the step times.
    fn acceleration_table(&self) -> String {
        let mut table = String::from("(\n");
        for i in -1..=(self.steps as i64 + 2) {
            let t = i as f64 * self.dt;
            let _ = writeln!(
                table,
                "({} (({} 0 0) (0 0 0) (0 0 0)))",
                num(t),
                num(-self.forcing.acceleration(t))
            );
        }
        table.push_str(")\n");
        table
    }

    /// Meshes and runs the case written in `dir`, and reads it back. `timeout` bounds each
    /// utility.
    pub fn run(&self, foam: &Installation, dir: &Path, timeout: Duration) -> Result<ColumnResult, FoamError> {
        let started = std::time::Instant::now();
        foam.run("blockMesh", &[], dir, timeout)?;
        let centres = mesh_centres(foam, dir, &self.grid, timeout)?;
        if dir.join("system/topoSetDict").exists() {
            foam.run("topoSet", &[], dir, timeout)?;
        }
        let Elapsed {
            seconds: solver_seconds,
        } = foam.run("pimpleFoam", &[], dir, timeout)?;
        let mut result = self.read(dir)?;
        result.centres = centres;
        result.solver_seconds = solver_seconds;
        result.other_seconds = started.elapsed().as_secs_f64() - solver_seconds;
        Ok(result)
    }

    /// Reads back what pimpleFoam wrote in `dir`: every written time and the probes, checked
    /// against the case (a step missing from the probes is an error). The centres are the
    /// grid's, the timings zero.
    pub fn read(&self, dir: &Path) -> Result<ColumnResult, FoamError> {
        let profiles = read_times(dir, self.grid.len(), self.turbulent(), "pimpleFoam")?;
        let wall = self.read_wall_series(dir)?;
        if wall.times.len() < self.steps {
            return Err(FoamError::NoOutput {
                program: "pimpleFoam".into(),
                case: dir.to_path_buf(),
                what: format!("{} of {} steps in the probe file", wall.times.len(), self.steps),
                log: dir.join("log.pimpleFoam"),
            });
        }
        let expected = self.steps / self.write_every;
        if profiles.len() < expected {
            return Err(FoamError::NoOutput {
                program: "pimpleFoam".into(),
                case: dir.to_path_buf(),
                what: format!("{} of {expected} written times", profiles.len()),
                log: dir.join("log.pimpleFoam"),
            });
        }
        Ok(ColumnResult {
            centres: self.grid.centres.clone(),
            profiles,
            wall,
            solver_seconds: 0.0,
            other_seconds: 0.0,
        })
    }

    /// The bed shear of every step from the probes: u_P of the first cell and, for k–ε,
    /// the wall's ν_t.
    fn read_wall_series(&self, dir: &Path) -> Result<WallSeries, FoamError> {
        let probes = dir.join("postProcessing");
        let u = read_probes(&probes.join("firstCell/0/U"))?;
        let nut = if self.turbulent() {
            let nut = read_probes(&probes.join("wallNut/0/nut"))?;
            if nut.times.len() != u.times.len() {
                return Err(FoamError::Malformed {
                    path: probes.join("wallNut/0/nut"),
                    line: nut.times.len(),
                    what: format!("{} samples where firstCell/0/U has {}", nut.times.len(), u.times.len()),
                });
            }
            nut.values.iter().map(|v| v[0]).collect()
        } else {
            vec![0.0; u.times.len()]
        };
        let y = self.grid.centres[0];
        let shear = u
            .values
            .iter()
            .zip(&nut)
            .map(|(v, nu_w)| (self.viscosity + nu_w) * v[0] / y)
            .collect();
        Ok(WallSeries { times: u.times, shear })
    }
}

impl ChannelCase {
    /// Writes the case into `dir` (an existing case there is replaced), starting from the
    /// bulk velocity everywhere with a small k.
    pub fn write(&self, dir: &Path) -> Result<(), FoamError> {
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(|e| FoamError::Io {
                path: dir.to_path_buf(),
                error: e,
            })?;
        }
        let n = self.grid.len();
        let mut values = common(&self.grid, self.viscosity, &self.constants, Some(self.wall))?;
        values.extend([
            ("endTime", self.iterations.to_string()),
            ("Ubar", num(self.bulk_velocity)),
            ("simulationType", "RAS".to_string()),
        ]);
        for (path, template) in templates::COLUMN {
            let relative = path.strip_prefix("column/").expect("column template");
            let own = format!("channel/{relative}");
            if relative.starts_with("0/") || templates::CHANNEL.iter().any(|(p, _)| *p == own) {
                continue;
            }
            if relative == "constant/fvOptions" || relative == "system/controlDict" {
                continue;
            }
            write(dir, relative, &fill(path, template, &values)?)?;
        }
        for (path, template) in templates::CHANNEL {
            let relative = path.strip_prefix("channel/").expect("channel template");
            write(dir, relative, &fill(path, template, &values)?)?;
        }
        let k0 = 1e-4 * self.bulk_velocity * self.bulk_velocity;
        let initial = InitialState {
            u: vec![self.bulk_velocity; n],
            k: vec![k0; n],
            epsilon: self
                .grid
                .centres
                .iter()
                .map(|&y| self.constants.c_mu.powf(0.75) * k0.powf(1.5) / (self.constants.kappa * y))
                .collect(),
        };
        write_initial(dir, &values, &initial, true)
    }

    /// Meshes and runs the case written in `dir`, and reads the last iteration back.
    pub fn run(&self, foam: &Installation, dir: &Path, timeout: Duration) -> Result<ChannelResult, FoamError> {
        foam.run("blockMesh", &[], dir, timeout)?;
        mesh_centres(foam, dir, &self.grid, timeout)?;
        let Elapsed { seconds } = foam.run("boundaryFoam", &[], dir, timeout)?;
        let profile = read_times(dir, self.grid.len(), true, "boundaryFoam")?
            .pop()
            .expect("read_times returns at least one time");
        let nu_w = wall_value(dir, &profile)?;
        let shear = (self.viscosity + nu_w) * profile.u[0] / self.grid.centres[0];
        Ok(ChannelResult {
            friction_velocity: shear.abs().sqrt(),
            profile,
            solver_seconds: seconds,
        })
    }
}

/// The bottom patch's ν_t in the written time of `profile`.
fn wall_value(dir: &Path, profile: &Profile) -> Result<f64, FoamError> {
    let folder = time_folders(dir)?
        .into_iter()
        .find(|(t, _)| *t == profile.time)
        .map(|(_, p)| p)
        .expect("the profile's folder");
    let path = folder.join("nut");
    let nut = read_field(&path, profile.u.len())?;
    match nut.patch("bottom") {
        Some(Values::Scalar(v)) if !v.is_empty() => Ok(v[0]),
        _ => Err(FoamError::Malformed {
            path,
            line: 1,
            what: "no value on the bottom patch".into(),
        }),
    }
}

/// Writes the cell centres with `postProcess -func writeCellCentres` and checks them against
/// the grid (to 1e-9 of the height).
pub(crate) fn mesh_centres(
    foam: &Installation,
    dir: &Path,
    grid: &Grid,
    timeout: Duration,
) -> Result<Vec<f64>, FoamError> {
    foam.run(
        "postProcess",
        &["-func", "writeCellCentres", "-time", "0"],
        dir,
        timeout,
    )?;
    let path = dir.join("0/Cy");
    if !path.exists() {
        return Err(FoamError::NoOutput {
            program: "postProcess".into(),
            case: dir.to_path_buf(),
            what: "0/Cy (cell centres)".into(),
            log: dir.join("log.postProcess"),
        });
    }
    let centres = read_field(&path, grid.len())?.internal.x();
    let height = grid.faces[grid.len()];
    if let Some((i, (a, b))) = centres
        .iter()
        .zip(&grid.centres)
        .enumerate()
        .find(|(_, (a, b))| (*a - *b).abs() > 1e-9 * height)
    {
        return Err(FoamError::MeshMismatch {
            case: dir.to_path_buf(),
            what: format!("cell {i} has its centre at y = {a} m, the column at {b} m"),
        });
    }
    for name in ["C", "Cx", "Cy", "Cz"] {
        let _ = std::fs::remove_file(dir.join("0").join(name));
    }
    Ok(centres)
}

/// The time folders after 0, in order.
pub(crate) fn time_folders(dir: &Path) -> Result<Vec<(f64, PathBuf)>, FoamError> {
    let entries = std::fs::read_dir(dir).map_err(|e| FoamError::Io {
        path: dir.to_path_buf(),
        error: e,
    })?;
    let mut times: Vec<(f64, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            let t: f64 = e.file_name().to_str()?.parse().ok()?;
            (t > 0.0).then(|| (t, e.path()))
        })
        .collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(times)
}

/// Reads U (and k, ε, ν_t) of every time folder after 0.
fn read_times(dir: &Path, cells: usize, turbulent: bool, program: &str) -> Result<Vec<Profile>, FoamError> {
    let folders = time_folders(dir)?;
    if folders.is_empty() {
        return Err(FoamError::NoOutput {
            program: program.into(),
            case: dir.to_path_buf(),
            what: "no time folder after 0".into(),
            log: dir.join(format!("log.{program}")),
        });
    }
    folders
        .into_iter()
        .map(|(time, folder)| {
            let scalar = |name: &str| -> Result<Vec<f64>, FoamError> {
                if turbulent {
                    Ok(read_field(&folder.join(name), cells)?.internal.x())
                } else {
                    Ok(Vec::new())
                }
            };
            Ok(Profile {
                time,
                u: read_field(&folder.join("U"), cells)?.internal.x(),
                k: scalar("k")?,
                epsilon: scalar("epsilon")?,
                nut: scalar("nut")?,
            })
        })
        .collect()
}

/// A topoSetDict that puts each cell of `grid` in its own cellZone `cell<i>` (boxes between
/// the faces, shrunk by a hundredth of the cell so that no face is ambiguous), for per-cell
/// sources.
pub fn cell_zones(grid: &Grid) -> Result<String, FoamError> {
    let mut actions = String::new();
    for i in 0..grid.len() {
        let pad = 0.01 * grid.width(i);
        let (lo, hi) = (grid.faces[i] + pad, grid.faces[i + 1] - pad);
        actions += &entry("cellZone", &[("i", i.to_string()), ("lo", num(lo)), ("hi", num(hi))])?;
        actions.push('\n');
    }
    let (path, template) = templates::TOPO_SET;
    let dict = fill(path, template, &[("actions", actions)])?;
    Ok(dict.split_once("*/\n").map_or(dict.as_str(), |(_, b)| b).to_string())
}

/// The fvOptions entry of an implicit momentum sink −S u in cell `i` (its cellZone of
/// [`cell_zones`]), S in 1/s: `explicitPorositySource` with a fixedCoeff α = S, which
/// pimpleFoam solves implicitly.
pub fn implicit_sink(i: usize, sink: f64) -> Result<String, FoamError> {
    Ok(entry("implicitDrag", &[("i", i.to_string()), ("alpha", num(sink))])? + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_template_mark_is_filled_or_refused() {
        let filled = fill("t", "/* @x@ in the header */ a @x@ b", &[("x", "1".into())]).unwrap();
        assert_eq!(filled, "/* 1 in the header */ a 1 b");
        let e = fill("column/0/U", "/* c */\nx\n@y@", &[]).unwrap_err().to_string();
        assert!(e.contains("openfoam/column/0/U, line 3") && e.contains("@y@"), "{e}");
        let path = fill("t", "/* c */ (\"@hook@\")", &[("hook", "/srv/a@b/hook".into())]).unwrap();
        assert_eq!(path, "/* c */ (\"/srv/a@b/hook\")", "a value may hold an @");
    }

    /// Every entry template is filled by the values the program gives it (no mark left),
    /// without its header comment; the implicit drag of cell 3 reads its S in all three axes.
    #[test]
    fn entries_are_templates_filled_without_their_header() {
        let sink = implicit_sink(3, 2.5).unwrap();
        assert!(sink.starts_with("implicitDrag3\n{"), "{sink}");
        assert!(
            sink.contains("cellZone cell3;") && sink.contains("alpha (2.5e0 2.5e0 2.5e0);"),
            "{sink}"
        );
        assert!(!sink.contains("sheetflow template") && sink.ends_with("}\n"), "{sink}");
        let e = entry("wallNut", &[]).unwrap_err().to_string();
        assert!(e.contains("openfoam/entries/wallNut") && e.contains("@c@"), "{e}");
        let grid = Grid::from_faces(vec![0.0, 0.05, 0.1]);
        let zones = cell_zones(&grid).unwrap();
        assert!(
            zones.starts_with("FoamFile") && zones.contains("set cell1; }\n);\n"),
            "{zones}"
        );
    }
}

//! Case files: the TOML a user copies and edits. Every model constant and every choice that
//! docs/physics.md marks is a named key with a documented default; unknown keys are errors, and
//! every value is checked against its allowed range with a message that names the key, the
//! value and the range. A key's default, unit, range and README sentence are declared once,
//! in [`keys::ROWS`]; the structs here read their defaults from it.

mod engine;
pub mod free_stream;
pub mod keys;
mod ranges;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A case file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("cannot read case file {path}: {error}")]
    Read {
        /// The path given.
        path: String,
        /// Why; in the message, so not also the source (a chain would print it twice).
        error: std::io::Error,
    },
    /// The TOML is malformed or has unknown or mistyped keys.
    #[error("case file {path} is not a valid case: {message}")]
    Parse {
        /// The path given.
        path: String,
        /// The parser's message (it names the line, the key and what was expected).
        message: String,
    },
    /// A value is out of its range.
    #[error("{key} = {value} is out of range: {allowed} ({meaning})")]
    Range {
        /// The dotted key, e.g. "contact.friction".
        key: String,
        /// The value found.
        value: String,
        /// The allowed range, in words.
        allowed: String,
        /// What the key means.
        meaning: String,
    },
    /// Keys that do not fit together.
    #[error("{0}")]
    Inconsistent(String),
    /// The engine refused the set-up (e.g. an unstable time step).
    #[error(transparent)]
    Engine(#[from] dem::SetupError),
}

/// A whole case.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// A name for outputs; default: the case file's stem.
    #[serde(default)]
    pub name: Option<String>,
    /// The flume section.
    #[serde(default)]
    pub domain: DomainSpec,
    /// The grain size classes (none for a column-only run).
    #[serde(default)]
    pub classes: Vec<ClassSpec>,
    /// The oscillatory flow and the fluid column that carries it.
    #[serde(default)]
    pub flow: Option<FlowSpec>,
    /// Grain material.
    #[serde(default)]
    pub grains: GrainSpec,
    /// Wall material.
    #[serde(default)]
    pub walls: WallSpec,
    /// The fluid and the fluid forces of eq. (1).
    #[serde(default)]
    pub fluid: FluidSpec,
    /// The contact law.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Time stepping.
    #[serde(default)]
    pub time: TimeSpec,
    /// Run-time guards.
    #[serde(default)]
    pub stability: StabilitySpec,
    /// The arithmetic of the pair kernel (left out of the serialised case at its default, so
    /// that a case without it keeps its fingerprints).
    #[serde(default, skip_serializing_if = "NumericsSpec::is_default")]
    pub numerics: NumericsSpec,
    /// Which DEM engine integrates the grains (left out of the serialised case at its
    /// default, so that a case without it keeps its fingerprints).
    #[serde(default, skip_serializing_if = "EngineSpec::is_default")]
    pub engine: EngineSpec,
    /// Neighbour search.
    #[serde(default)]
    pub neighbour: NeighbourSpec,
    /// Generation and settling of the initial bed.
    #[serde(default)]
    pub bed: BedSpec,
    /// An optional horizontal shaking of the top of the bed (the reference benchmark).
    #[serde(default)]
    pub shaking: Option<ShakingSpec>,
    /// Sleeping grains in a coupled run (absent: every grain is integrated every step; left
    /// out of the serialised case then, so that a case without it keeps its fingerprints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep: Option<SleepSpec>,
    /// Benchmark lengths.
    #[serde(default)]
    pub bench: BenchSpec,
    /// Tolerances and settings of `sheetflow validate fluid`.
    #[serde(default)]
    pub crosscheck: CrosscheckSpec,
    /// How a bed and a flow are coupled (a case with both [[classes]] and [flow]).
    #[serde(default)]
    pub coupling: CouplingSpec,
    /// The choices of `sheetflow post` where the paper is silent.
    #[serde(default)]
    pub post: PostSpec,
}

/// `[post]`: how `sheetflow post` measures the paper's quantities where the paper does not
/// say (docs/physics.md §7). None of them changes a run: a run folder's case.toml may be
/// edited here and `post` run again.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PostSpec {
    /// The width of the wall layer next to each side wall, in d₃ (default 1: the paper's
    /// "d₃-wide layer" of Fig. 5).
    pub wall_layer: f64,
    /// Half the width of the central region about z = W/2, m (default 0.0075: the paper's
    /// 0.0425 < z < 0.0575 m).
    pub central_half_width: f64,
    /// The thickness of the height bins and layers of Figs. 9–12, in d (default 0.5).
    pub bin: f64,
    /// How far below a snapshot's bed surface its top layers reach, in d (default 1).
    pub top_layers: f64,
    /// The phase window of the phase averages, degrees either side (default 1).
    pub phase_window: f64,
    /// The top-layer speed at which a class starts to move (Fig. 6), in √((s − 1) g d_k)
    /// (default 0.1).
    pub onset_speed: f64,
    /// How far off Egiazaroff's curve the critical Shields numbers may lie, as a factor
    /// (default 1.5).
    pub hiding_factor: f64,
    /// How far a uniform bed's transport rate may lie from the formula the paper's
    /// calibration stands on (Madsen & Grant in oscillatory flow, the unidirectional
    /// bed-load formulas in a steady one), as a factor (default 2: the scatter of bed-load
    /// data about any one of these formulas; docs/physics.md §7).
    pub calibration_factor: f64,
    /// How far the run's own Shields number of d_m may lie from the paper's estimate with
    /// Tanaka & Thu's f_w, as a fraction (default 0.1).
    pub shields_tolerance: f64,
}

impl Default for PostSpec {
    fn default() -> Self {
        PostSpec {
            wall_layer: keys::number("post.wall_layer"),
            central_half_width: keys::number("post.central_half_width"),
            bin: keys::number("post.bin"),
            top_layers: keys::number("post.top_layers"),
            phase_window: keys::number("post.phase_window"),
            onset_speed: keys::number("post.onset_speed"),
            hiding_factor: keys::number("post.hiding_factor"),
            calibration_factor: keys::number("post.calibration_factor"),
            shields_tolerance: keys::number("post.shields_tolerance"),
        }
    }
}

/// One-way or two-way coupling.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CouplingMode {
    /// The paper: the fluid moves the grains, not back.
    OneWay,
    /// The grains' drag and volume act on the fluid.
    TwoWay,
}

/// The fluid solver of a coupled run.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum FluidName {
    /// The built-in column, in process.
    Builtin,
    /// OpenFOAM's pimpleFoam, a separate process.
    Openfoam,
}

/// How the coupler talks to OpenFOAM.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum TransportName {
    /// One pimpleFoam call per exchange (restart mode): exact, slow.
    File,
    /// One running pimpleFoam held in lock-step over a Unix socket (persistent mode).
    Socket,
}

/// `[coupling]`: the coupled run of the bed and the flow.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingSpec {
    /// "one-way" (default, the paper) or "two-way".
    pub mode: CouplingMode,
    /// "builtin" (default) or "openfoam".
    pub fluid: FluidName,
    /// With OpenFOAM: "socket" (default, persistent mode) or "file" (restart mode).
    pub transport: TransportName,
    /// How long OpenFOAM may take for one exchange before the run stops, s (default 120).
    pub timeout: f64,
    /// Time between exchanges, s; a whole number of DEM steps. Default: the whole number of
    /// DEM steps nearest to T/2000.
    pub exchange_interval: Option<f64>,
    /// Fluid steps per exchange interval (default 1).
    pub fluid_steps: u64,
    /// Length of the run in periods T (default 2, the paper's two stages).
    pub periods: f64,
    /// Particle snapshots and fluid profiles every this many seconds (default T/8).
    pub output_interval: Option<f64>,
    /// Per-class statistics every this many seconds (default T/100).
    pub series_interval: Option<f64>,
    /// A checkpoint every this many seconds (default T/4).
    pub checkpoint_interval: Option<f64>,
    /// The paper's Monte Carlo turbulent fluctuation (default on).
    pub fluctuation: bool,
    /// Seed of the fluctuation (default 1).
    pub seed: u64,
    /// How long a grain keeps one draw of the fluctuation, the eddy lifetime, in units of
    /// k/ε at the grain (default 0.3: twice the Lagrangian integral time 0.15 k/ε of the
    /// discrete random walk models, so that a piecewise-constant draw has the fluid's
    /// integral time; docs/physics.md §5).
    pub eddy_lifetime: f64,
    /// The side of the square patches of the bed's plan, in d_m, whose highest grains are the
    /// surface grains that place the column (default 1.0): one grain protruding from the bed
    /// moves their mean by its height over the number of patches, not by a diameter
    /// (docs/physics.md §5).
    pub surface_patch: f64,
    /// How far below the surface grains' mean centre the column's first grid point lies, in
    /// the reference diameter d (`grains.reference_diameter`; default 0.25, the paper's d/4).
    pub bottom_offset: f64,
    /// Which point of the one-way column is the paper's "first grid point of the calculated
    /// flow-velocity region" (§3.3), the one placed `coupling.bottom_offset` d below the
    /// surface grains: "first-centre" (its first cell centre, the first point where a
    /// velocity is computed; still fluid below it) or "wall" (default: the flow region's
    /// bottom, the wall function's wall; the log layer continued down from the first centre to
    /// z₀). docs/physics.md §5 says why: the paper's text and its calibration.
    pub anchor: AnchorName,
    /// The smallest fluid fraction a two-way run hands the fluid (default 0.2).
    pub fluid_fraction_floor: f64,
    /// The thickness of the two-way column's cells inside the bed, in the reference diameter
    /// d (default 1): the column reaches through the bed to the bed wall in cells this thick,
    /// each holding the volume of a layer of grains (docs/physics.md §8).
    pub bed_cell: f64,
    /// How the two-way column's k–ε treats the fluid inside the bed: "damped" (default: the
    /// eddy viscosity damped to zero as the fluid fraction falls to
    /// `coupling.packed_fluid_fraction`) or "free" (k–ε with the fluid fraction in its terms
    /// only); docs/physics.md §8.
    pub bed_mixing: BedMixingName,
    /// How the two-way grains' drag acts on k and ε: "damped" (default: the two-phase k–ε
    /// sink of grains that do not follow the eddies, Cheng et al. 2017) or "ignored" (on the
    /// mean flow only); docs/physics.md §8.
    pub drag_turbulence: DragTurbulenceName,
    /// How the two-way suspension's density gradient acts on k and ε: "damped" (default: the
    /// buoyancy flux of the grains' turbulent suspension, Cheng et al. 2017) or "ignored";
    /// docs/physics.md §8.
    pub stratification: StratificationName,
    /// The fluid fraction of the packed bed, where "damped" mixing stops (default 0.4, the
    /// settled beds' interior, docs/physics.md §8).
    pub packed_fluid_fraction: f64,
    /// Two-way: the fluid's vertical return flow (no net volume through any horizontal plane
    /// of the closed column) and the pressure gradient that carries the grains' vertical drag
    /// (default true: what makes a suspension settle hindered, docs/physics.md §8).
    pub return_flow: bool,
    /// Two-way: how grains and cells exchange: "centre" (default: each grain with the cell of
    /// its centre, both ways) or "volume" (with each cell by its volume in it, both ways);
    /// the fluid fraction comes from the volume either way (docs/physics.md §8).
    pub kernel: KernelName,
}

/// Which point of the one-way column lies `coupling.bottom_offset` d below the surface
/// grains (docs/physics.md §5).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum AnchorName {
    /// The first cell centre; the fluid is still below it.
    FirstCentre,
    /// The wall below the first cell; the log layer reaches down to z₀ above it.
    Wall,
}

/// How a two-way run's grains and cells exchange.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum KernelName {
    /// The cell of the grain's centre.
    Centre,
    /// The grain's volume in each cell.
    Volume,
}

/// How the two-way grains' drag acts on the column's turbulence.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DragTurbulenceName {
    /// The two-phase k–ε sink.
    Damped,
    /// The mean flow only.
    Ignored,
}

/// How the two-way suspension's density gradient acts on the column's turbulence.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum StratificationName {
    /// The buoyancy flux of the turbulent suspension.
    Damped,
    /// Not at all.
    Ignored,
}

/// How the two-way column's k–ε treats the fluid inside the bed.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum BedMixingName {
    /// The eddy viscosity damped as the pores close.
    Damped,
    /// k–ε with the fluid fraction in its terms, nothing else.
    Free,
}

impl Default for CouplingSpec {
    fn default() -> Self {
        CouplingSpec {
            mode: keys::choice("coupling.mode"),
            fluid: keys::choice("coupling.fluid"),
            transport: keys::choice("coupling.transport"),
            timeout: keys::number("coupling.timeout"),
            exchange_interval: None,
            fluid_steps: keys::whole("coupling.fluid_steps"),
            periods: keys::number("coupling.periods"),
            output_interval: None,
            series_interval: None,
            checkpoint_interval: None,
            fluctuation: keys::flag("coupling.fluctuation"),
            seed: keys::whole("coupling.seed"),
            eddy_lifetime: keys::number("coupling.eddy_lifetime"),
            surface_patch: keys::number("coupling.surface_patch"),
            bottom_offset: keys::number("coupling.bottom_offset"),
            anchor: keys::choice("coupling.anchor"),
            fluid_fraction_floor: keys::number("coupling.fluid_fraction_floor"),
            bed_cell: keys::number("coupling.bed_cell"),
            bed_mixing: keys::choice("coupling.bed_mixing"),
            drag_turbulence: keys::choice("coupling.drag_turbulence"),
            stratification: keys::choice("coupling.stratification"),
            packed_fluid_fraction: keys::number("coupling.packed_fluid_fraction"),
            return_flow: keys::flag("coupling.return_flow"),
            kernel: keys::choice("coupling.kernel"),
        }
    }
}

/// `[crosscheck]`: how `sheetflow validate fluid` compares the built-in column with OpenFOAM
/// (and with Stokes' solution, boundaryFoam, or measurements).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CrosscheckSpec {
    /// Largest allowed |Δu| between the models at the compared phases, as a fraction of
    /// U_max (default 0.02).
    pub velocity_tolerance: f64,
    /// Largest allowed relative difference of f_w (default 0.05).
    pub friction_factor_tolerance: f64,
    /// Largest allowed difference of the bed shear's phase lead, degrees (default 2).
    pub phase_lead_tolerance: f64,
    /// Largest allowed |Δk| at the compared phases, as a fraction of the largest k
    /// (default 0.05).
    pub k_tolerance: f64,
    /// Phases of the last period compared (default 8: every 45°).
    pub phases: usize,
    /// Time limit for each OpenFOAM utility, s (default 900).
    pub timeout: f64,
    /// The bulk velocity of the steady channel of `--steady`, m/s; default flow.u_max.
    pub bulk_velocity: Option<f64>,
    /// Iterations of boundaryFoam for `--steady` (default 3000).
    pub steady_iterations: usize,
    /// A folder of Jensen, Sumer & Fredsøe (1989) test 10 data (P10MEANU.DAT, TAUMEAN.DAT),
    /// relative to the case file, drawn on the charts with both models' errors.
    pub measurements: Option<String>,
}

impl Default for CrosscheckSpec {
    fn default() -> Self {
        CrosscheckSpec {
            velocity_tolerance: keys::number("crosscheck.velocity_tolerance"),
            friction_factor_tolerance: keys::number("crosscheck.friction_factor_tolerance"),
            phase_lead_tolerance: keys::number("crosscheck.phase_lead_tolerance"),
            k_tolerance: keys::number("crosscheck.k_tolerance"),
            phases: keys::whole("crosscheck.phases"),
            timeout: keys::number("crosscheck.timeout"),
            bulk_velocity: None,
            steady_iterations: keys::whole("crosscheck.steady_iterations"),
            measurements: None,
        }
    }
}

/// `[domain]`: the flume section of the paper (periodic x, side walls, bed wall).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DomainSpec {
    /// Streamwise periodic length L, m (default 0.5: a choice, docs/physics.md, a 5 cm deep bed of
    /// the paper's grains).
    pub length: f64,
    /// Width W between the side walls, m (the paper: 0.10).
    pub width: f64,
    /// Gravitational acceleration, m/s², acting along −y (default 9.81).
    pub gravity: f64,
}

impl Default for DomainSpec {
    fn default() -> Self {
        DomainSpec {
            length: keys::number("domain.length"),
            width: keys::number("domain.width"),
            gravity: keys::number("domain.gravity"),
        }
    }
}

/// `[[classes]]`: one grain size class.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClassSpec {
    /// Name used in reports.
    pub name: String,
    /// Diameter, m.
    pub diameter: f64,
    /// Number of grains of this class in the bed.
    pub count: usize,
    /// Grain density σ, kg/m³; default `grains.density`.
    #[serde(default)]
    pub density: Option<f64>,
}

/// `[grains]`: grain material (the paper's artificial pearl; constants tuned in §3.2).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GrainSpec {
    /// Grain density σ, kg/m³ (default 1318).
    pub density: f64,
    /// Young's modulus E, Pa (default 5.0e5, the paper's tuned value).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (default 0.3).
    pub poisson_ratio: f64,
    /// Mean diameter d_m, m, for the reference load; default the volume-weighted mean of the
    /// classes (the paper gives 10.20 mm).
    pub mean_diameter: Option<f64>,
    /// The paper's reference diameter d, m: the unit of the column's offset below the bed
    /// surface (and of the paper's heights y/d). Default the smallest class's diameter (the
    /// paper: d = d₁ = 5.15 mm, Table 1; docs/physics.md §1, §5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_diameter: Option<f64>,
}

impl Default for GrainSpec {
    fn default() -> Self {
        GrainSpec {
            density: keys::number("grains.density"),
            youngs_modulus: keys::number("grains.youngs_modulus"),
            poisson_ratio: keys::number("grains.poisson_ratio"),
            mean_diameter: None,
            reference_diameter: None,
        }
    }
}

/// `[walls]`: wall material (the paper: acrylic, E = 5.0e5 Pa, ν = 0.3).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct WallSpec {
    /// Young's modulus, Pa (default 5.0e5; `inf` for a rigid wall).
    pub youngs_modulus: f64,
    /// Poisson's ratio (default 0.3).
    pub poisson_ratio: f64,
}

impl Default for WallSpec {
    fn default() -> Self {
        WallSpec {
            youngs_modulus: keys::number("walls.youngs_modulus"),
            poisson_ratio: keys::number("walls.poisson_ratio"),
        }
    }
}

/// Drag law names in case files.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DragName {
    /// Constant C_D (`fluid.drag_coefficient`).
    Constant,
    /// Schiller–Naumann C_D(Re).
    SchillerNaumann,
    /// Di Felice's hindered drag with the local fluid fraction (docs/physics.md §8).
    DiFelice,
    /// The constant C_D with Richardson & Zaki's hindrance α^(3 − 2n), n =
    /// `fluid.hindrance_exponent` (docs/physics.md §8).
    RichardsonZaki,
    /// No drag.
    Off,
}

/// `[fluid]`: water and the fluid forces of eq. (1).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FluidSpec {
    /// Fluid density ρ, kg/m³ (default 1000; 0 for a dry scene).
    pub density: f64,
    /// Kinematic viscosity ν, m²/s (default 1.0e-6).
    pub kinematic_viscosity: f64,
    /// Added-mass coefficient C_M (default 0.5, eq. 1).
    pub added_mass_coefficient: f64,
    /// Drag law: "constant" (default), "schiller-naumann" or "off".
    pub drag: DragName,
    /// C_D of the constant law (default 0.4, a choice, docs/physics.md).
    pub drag_coefficient: f64,
    /// Richardson & Zaki's exponent n of `drag = "richardson-zaki"` (default 2.39, their value
    /// for terminal Reynolds numbers above 500: the paper's grains settle at 1,000–4,000).
    pub hindrance_exponent: f64,
    /// Fluid inertia force ρ (1 + C_M) A₃ d³ ∂u/∂t (default false: not in eq. 1).
    pub inertia_force: bool,
}

impl Default for FluidSpec {
    fn default() -> Self {
        FluidSpec {
            density: keys::number("fluid.density"),
            kinematic_viscosity: keys::number("fluid.kinematic_viscosity"),
            added_mass_coefficient: keys::number("fluid.added_mass_coefficient"),
            drag: keys::choice("fluid.drag"),
            drag_coefficient: keys::number("fluid.drag_coefficient"),
            hindrance_exponent: keys::number("fluid.hindrance_exponent"),
            inertia_force: keys::flag("fluid.inertia_force"),
        }
    }
}

/// Contact law names.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LawName {
    /// The paper's Voigt model.
    Voigt,
    /// Hertz–Mindlin.
    HertzMindlin,
}

/// How the Voigt constants are found.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessName {
    /// Eqs. 13–15 from E, ν, the reference load and the damping ratio.
    Paper,
    /// Eqs. 13–15 at each contact's own load (eq. 12): Hertz's secant stiffness, critically
    /// damped at its load (docs/physics.md §4).
    OwnLoad,
    /// Given k_n, k_t, γ_n, γ_t (LIGGGHTS' hooke/stiffness convention).
    Explicit,
}

/// `[contact]`: the contact law.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSpec {
    /// "voigt" (default, the paper) or "hertz-mindlin".
    pub law: LawName,
    /// Coulomb friction μ, grain–grain and grain–wall (default 0.4, a choice, docs/physics.md).
    pub friction: f64,
    /// Voigt: "paper" (default: eq. 13 at the reference load), "own-load" (eq. 13 at each
    /// contact's own load) or "explicit".
    pub stiffness: StiffnessName,
    /// Voigt paper: damping ratio ζ of eq. (15) (default 1, critical).
    pub damping_ratio: f64,
    /// Voigt paper: reference load P_n of eq. (13), N; default the submerged weight of a
    /// grain of diameter d_m (a choice, docs/physics.md).
    pub reference_load: Option<f64>,
    /// Voigt: clamp the total normal force at zero (default false: the paper lets the
    /// dashpot pull).
    pub clamp_tension: bool,
    /// Voigt explicit: k_n, N/m.
    pub kn: Option<f64>,
    /// Voigt explicit: k_t, N/m.
    pub kt: Option<f64>,
    /// Voigt explicit: γ_n, 1/s (damping force γ_n m_eff v_n).
    pub gamma_n: Option<f64>,
    /// Voigt explicit: γ_t, 1/s.
    pub gamma_t: Option<f64>,
    /// Hertz–Mindlin: coefficient of restitution (default 0.5).
    pub restitution: f64,
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            law: keys::choice("contact.law"),
            friction: keys::number("contact.friction"),
            stiffness: keys::choice("contact.stiffness"),
            damping_ratio: keys::number("contact.damping_ratio"),
            reference_load: None,
            clamp_tension: keys::flag("contact.clamp_tension"),
            kn: None,
            kt: None,
            gamma_n: None,
            gamma_t: None,
            restitution: keys::number("contact.restitution"),
        }
    }
}

/// `[time]`: time stepping.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TimeSpec {
    /// Time step Δt, s; default the largest the engine allows (safety factor × stable step).
    pub dt: Option<f64>,
    /// Velocity prediction λ of the dashpots and drag, in [0.5, 1] (default 0.5, as LAMMPS;
    /// 1 makes damped contacts second order at a smaller stable step).
    pub velocity_prediction: f64,
}

impl Default for TimeSpec {
    fn default() -> Self {
        TimeSpec {
            dt: None,
            velocity_prediction: keys::number("time.velocity_prediction"),
        }
    }
}

/// `[engine]`: which DEM engine integrates a coupled run's grains.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct EngineSpec {
    /// "builtin" (default: this program's engine, threads in one process) or "lammps"
    /// (LAMMPS's GRANULAR package over MPI).
    pub kind: EngineName,
    /// LAMMPS: the number of processes; default the Slurm allocation's tasks, or 1.
    pub processes: Option<usize>,
}

impl Default for EngineSpec {
    fn default() -> Self {
        EngineSpec {
            kind: keys::choice("engine.kind"),
            processes: None,
        }
    }
}

impl EngineSpec {
    /// Whether every key is at its default.
    pub fn is_default(&self) -> bool {
        *self == EngineSpec::default()
    }
}

/// The DEM engines by their case-file names.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum EngineName {
    /// This program's engine.
    Builtin,
    /// LAMMPS over MPI (`coupling::lammps`).
    Lammps,
}

/// `[numerics]`: the arithmetic of the engine.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct NumericsSpec {
    /// The precision of the contact law in the pair kernel: "double" (default) or "mixed"
    /// (the pair's geometry and law in single precision, everything else double).
    pub precision: PrecisionName,
}

impl Default for NumericsSpec {
    fn default() -> Self {
        NumericsSpec {
            precision: keys::choice("numerics.precision"),
        }
    }
}

impl NumericsSpec {
    /// Whether every key is at its default.
    pub fn is_default(&self) -> bool {
        *self == NumericsSpec::default()
    }
}

/// The precisions of the pair kernel by their case-file names.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PrecisionName {
    /// Everything in `f64`.
    Double,
    /// The pair's geometry and contact law in `f32`, positions, velocities and sums in `f64`.
    Mixed,
}

/// `[stability]`: the guards of the explicit integration.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct StabilitySpec {
    /// The fraction of the single-contact stable step a run may use (default 0.3). A grain in
    /// a dense packing has several contacts, which raises its highest frequency above that of
    /// one contact: the paper's critically damped bed keeps rattling at a few mm/s with 0.5
    /// and settles with 0.3.
    pub safety_factor: f64,
    /// Stop when two grains overlap by more than this fraction of the smaller diameter
    /// (default 0.25).
    pub max_overlap_fraction: f64,
}

impl Default for StabilitySpec {
    fn default() -> Self {
        StabilitySpec {
            safety_factor: keys::number("stability.safety_factor"),
            max_overlap_fraction: keys::number("stability.max_overlap_fraction"),
        }
    }
}

/// `[neighbour]`: the Verlet list.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct NeighbourSpec {
    /// Verlet skin, m; default 0.2 of the smallest diameter.
    pub skin: Option<f64>,
}

/// `[bed]`: the initial bed (docs/physics.md §6).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct BedSpec {
    /// Seed of the class shuffle and the jitter (default 1).
    pub seed: u64,
    /// Clearance between grains at the grid nodes, fraction of the diameter (default 0.05).
    pub gap: f64,
    /// Random offset within each node, fraction of the free space (default 1).
    pub jitter: f64,
    /// The bed counts as settled when the rms translational grain speed falls below this,
    /// m/s (default 1e-3; spin is left out, see `dem::bed::rms_speed`).
    pub settle_rms_speed: f64,
    /// Give up settling after this much simulated time, s (default 20).
    pub settle_max_time: f64,
    /// Test the settling criterion every this much simulated time, s (default 0.02).
    pub settle_check_interval: f64,
    /// Background damping rate during settling only, 1/s (default 0: still water's drag
    /// settles a wet bed; a dry bed needs some).
    pub settle_damping: f64,
}

impl Default for BedSpec {
    fn default() -> Self {
        BedSpec {
            seed: keys::whole("bed.seed"),
            gap: keys::number("bed.gap"),
            jitter: keys::number("bed.jitter"),
            settle_rms_speed: keys::number("bed.settle_rms_speed"),
            settle_max_time: keys::number("bed.settle_max_time"),
            settle_check_interval: keys::number("bed.settle_check_interval"),
            settle_damping: keys::number("bed.settle_damping"),
        }
    }
}

/// `[shaking]`: a horizontal body force a = A sin(2π t / T) on the grains of the top layer.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShakingSpec {
    /// Amplitude A, m/s².
    pub amplitude: f64,
    /// Period T, s.
    pub period: f64,
    /// Thickness of the shaken layer, m, measured down from 2⟨y⟩ (twice the mean centre
    /// height, a robust bed surface).
    pub depth: f64,
}

/// `[sleep]`: grains that have stayed still for `window` deep enough in the bed stop being
/// integrated, and a contact of two of them keeps its force, until the flow or a moving grain
/// reaches them (`dem::sleep`, docs/physics.md). A coupled run's option, not the paper's: the
/// speed–accuracy chart's `sleep` sweep measures its error. The settling of the bed never
/// sleeps.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SleepSpec {
    /// The speed threshold v_s, m/s: a grain is quiet while |v| and |ω| r are below it.
    pub speed: f64,
    /// The window τ, s: how long a grain and the grains it touches must have been quiet to
    /// fall asleep.
    pub window: f64,
    /// Where the flow may never reach, in d_m: a grain may fall asleep only while its top
    /// lies more than this below the settled bed's surface (the mean centre height of the
    /// surface grains, `coupling.surface_patch`).
    pub depth: f64,
}

impl Default for SleepSpec {
    fn default() -> Self {
        SleepSpec {
            speed: keys::number("sleep.speed"),
            window: keys::number("sleep.window"),
            depth: keys::number("sleep.depth"),
        }
    }
}

/// Turbulence closures of the column.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ClosureName {
    /// The standard k–ε model with wall functions.
    KEpsilon,
    /// No turbulence model.
    Laminar,
}

/// The free stream's shape (docs/physics.md §5).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeName {
    /// U_max sin(2πt/T), the paper's.
    Sine,
    /// Abreu et al. (2010): `flow.nonlinearity` r and `flow.skew_phase` φ.
    Skewed,
    /// Second-order Stokes: `flow.second_harmonic` U₂ beside U_max.
    Stokes2,
    /// A record read from the CSV file `flow.series`, repeated as `flow.series_repeat` says.
    Series,
}

/// What holds the column's mean flow under a wave (`flow.mean_flow`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum MeanFlowName {
    /// Nothing but the wave's dU∞/dt (and a current's own gradient): the mean flow is what
    /// the wave's mean bed stress leaves.
    Free,
    /// A mean gradient, period by period, that holds each period's mean of the depth-mean
    /// velocity at the current (0 without): a U-tube tunnel's net flow.
    Held,
}

/// How a recorded free stream goes on past its last row (`flow.series_repeat`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RepeatName {
    /// The rows are one period, the last closing it.
    Periodic,
    /// The rows are run once.
    Once,
}

/// The bed as the column's wall functions see it.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum WallName {
    /// Rough, with equivalent roughness `flow.roughness`.
    Rough,
    /// Hydraulically smooth.
    Smooth,
}

/// `[flow]`: the oscillatory flow and its 1-D column (docs/physics.md §5).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FlowSpec {
    /// Free-stream velocity amplitude U_max, m/s (default 0.85, the paper); 0 for a steady
    /// current alone (`flow.current`).
    pub u_max: f64,
    /// A steady current, m/s (default 0): the column's depth-mean velocity, held by its own
    /// mean pressure gradient as in a channel of half-height `flow.height`. For now without
    /// a wave (`flow.u_max = 0`), one-way, with the built-in column (docs/physics.md §5).
    pub current: f64,
    /// How long the column runs alone before the grains start, s (default 0): a steady
    /// current's boundary layer takes some ten seconds to grow over the column, and a one-way
    /// column does not feel the grains, so it may grow first. A steady current only (a wave
    /// starts from rest with the grains, the paper's developing stage).
    pub spin_up: f64,
    /// The free stream's shape: "sine" (the paper's), "skewed" or "stokes2".
    pub shape: ShapeName,
    /// The skewed wave's non-linearity r of Abreu et al. (2010), 0 ≤ r < 1.
    pub nonlinearity: f64,
    /// The skewed wave's phase φ of Abreu et al. (2010), degrees: −90 velocity-skewed, 0
    /// acceleration-skewed.
    pub skew_phase: f64,
    /// The Stokes wave's second-harmonic amplitude U₂, m/s.
    pub second_harmonic: f64,
    /// What holds the mean flow under a wave: "free" (default) or "held".
    pub mean_flow: MeanFlowName,
    /// The recorded free stream's CSV file (time s, u m/s), relative to the case file's
    /// folder; read when the case is loaded, its path then made absolute.
    pub series: Option<String>,
    /// How the record goes on: "periodic" (default: its rows are one period) or "once".
    pub series_repeat: RepeatName,
    /// The record read from `series` (not a key).
    #[serde(skip)]
    pub record: Option<std::sync::Arc<column::Record>>,
    /// Period T, s (default 5.0, the paper).
    pub period: f64,
    /// Periods to run (default 5).
    pub periods: usize,
    /// Steps per period (default 2000).
    pub steps_per_period: usize,
    /// "k-epsilon" (default, the paper) or "laminar".
    pub closure: ClosureName,
    /// "rough" (default, the paper: k_s = d_m) or "smooth".
    pub wall: WallName,
    /// Equivalent roughness k_s, m; default the mean diameter d_m.
    pub roughness: Option<f64>,
    /// The rough wall function's roughness constant C_s (OpenFOAM's `Cs` of
    /// `nutkRoughWallFunction`); default E/30 ≈ 0.327, which makes the fully rough law
    /// u/u* = ln(30 y/k_s)/κ (Nikuradse's z₀ = k_s/30, as in Tanaka & Thu). docs/physics.md's
    /// choice of wall law; OpenFOAM's tutorials use 0.5 (z₀ = k_s/19.6).
    pub roughness_constant: f64,
    /// Column height above its bottom, m (default 0.10, a choice, docs/physics.md).
    pub height: f64,
    /// Thickness of the cell at the bed, m; default k_s on a rough bed (wall functions need
    /// the first centre in the log layer) and height/100 otherwise.
    pub first_cell: Option<f64>,
    /// Growth ratio of the cells away from the bed (default 1.05).
    pub grading: f64,
    /// The number of cells; given, the grid is this many cells growing by `grading` over the
    /// height and `first_cell` is not used.
    pub cells: Option<usize>,
    /// Profiles are written this many times per period (default 8: every 45°).
    pub outputs_per_period: usize,
}

impl Default for FlowSpec {
    fn default() -> Self {
        FlowSpec {
            u_max: keys::number("flow.u_max"),
            current: keys::number("flow.current"),
            spin_up: keys::number("flow.spin_up"),
            shape: keys::choice("flow.shape"),
            nonlinearity: keys::number("flow.nonlinearity"),
            skew_phase: keys::number("flow.skew_phase"),
            second_harmonic: keys::number("flow.second_harmonic"),
            mean_flow: keys::choice("flow.mean_flow"),
            series: None,
            series_repeat: keys::choice("flow.series_repeat"),
            record: None,
            period: keys::number("flow.period"),
            periods: keys::whole("flow.periods"),
            steps_per_period: keys::whole("flow.steps_per_period"),
            closure: keys::choice("flow.closure"),
            wall: keys::choice("flow.wall"),
            roughness: None,
            roughness_constant: column::Wall::NIKURADSE,
            height: keys::number("flow.height"),
            first_cell: None,
            grading: keys::number("flow.grading"),
            cells: None,
            outputs_per_period: keys::whole("flow.outputs_per_period"),
        }
    }
}

impl FlowSpec {
    /// The column's wave: the shape and its parameters ([`column::Wave`]).
    pub fn wave(&self) -> column::Wave {
        match self.shape {
            ShapeName::Sine => column::Wave::Sine,
            ShapeName::Skewed => column::Wave::Skewed {
                r: self.nonlinearity,
                phi: self.skew_phase.to_radians(),
            },
            ShapeName::Stokes2 => column::Wave::Stokes2 {
                second: self.second_harmonic,
            },
            ShapeName::Series => column::Wave::Series(
                self.record
                    .clone()
                    .expect("a case with flow.shape = \"series\" was loaded with its record"),
            ),
        }
    }

    /// The column's forcing: the wave's dU∞/dt, without a current's gradient (which the column
    /// finds when the current runs alone, [`column::Column::ride_wave_on_current`]).
    pub fn forcing(&self) -> column::Forcing {
        column::Forcing::Oscillatory {
            u_max: self.u_max,
            period: self.period,
            wave: self.wave(),
            mean_gradient: column::MeanGradient::Constant(0.0),
        }
    }

    /// Reads the record of a `"series"` flow from its file, relative to `base`: the path made
    /// absolute, the amplitude and period the record's. `given` says which of `flow.u_max` and
    /// `flow.period` the case file gave (they are the record's own, so refused beside it).
    fn read_record(&mut self, base: &Path, given: &[&str]) -> Result<(), CaseError> {
        let Some(file) = &self.series else {
            if self.shape == ShapeName::Series {
                return Err(CaseError::Inconsistent(
                    "flow.shape = \"series\" needs flow.series, the CSV file of time (s) and u (m/s)".into(),
                ));
            }
            return Ok(());
        };
        if self.shape != ShapeName::Series {
            return Err(CaseError::Inconsistent(
                "flow.series is a recorded free stream: add flow.shape = \"series\" or leave it out".into(),
            ));
        }
        let path = base.join(file);
        let repeat = match self.series_repeat {
            RepeatName::Periodic => column::Repeat::Periodic,
            RepeatName::Once => column::Repeat::Once,
        };
        let record = free_stream::read(&path, repeat)?;
        for (key, own) in [("u_max", record.amplitude()), ("period", record.span())] {
            let value = if key == "u_max" { self.u_max } else { self.period };
            if given.contains(&key) && (value - own).abs() > 1e-9 * own.abs() {
                return Err(CaseError::Inconsistent(format!(
                    "flow.{key} = {value} is not the record's own {own} (with flow.shape = \"series\", U_max is its half \
                     crest-to-trough range and T its length): remove flow.{key} from the case"
                )));
            }
        }
        let path = std::fs::canonicalize(&path).unwrap_or(path);
        self.series = Some(path.display().to_string());
        self.u_max = record.amplitude();
        self.period = record.span();
        self.record = Some(std::sync::Arc::new(record));
        Ok(())
    }
}

/// `[bench]`: benchmark lengths.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct BenchSpec {
    /// Steps of the settled bed (default 20000).
    pub settled_steps: u64,
    /// Steps with the top layer shaken (default 20000).
    pub shaken_steps: u64,
}

impl Default for BenchSpec {
    fn default() -> Self {
        BenchSpec {
            settled_steps: keys::whole("bench.settled_steps"),
            shaken_steps: keys::whole("bench.shaken_steps"),
        }
    }
}

/// Checks that `value` lies in `[lo, hi]` (each bound optional, `open` for strict bounds).
fn check(
    key: &str,
    value: f64,
    lo: Option<f64>,
    hi: Option<f64>,
    strict: bool,
    meaning: &str,
) -> Result<(), CaseError> {
    let ok = value.is_finite() || (hi.is_none() && value == f64::INFINITY && key.ends_with("youngs_modulus"));
    let above = lo.is_none_or(|l| if strict { value > l } else { value >= l });
    let below = hi.is_none_or(|h| value <= h);
    if ok && above && below {
        return Ok(());
    }
    let op = if strict { "<" } else { "≤" };
    let allowed = match (lo, hi) {
        (Some(l), Some(h)) => format!("allowed {l} {op} {key} ≤ {h}"),
        (Some(l), None) => format!("allowed {key} {} {l}", if strict { ">" } else { "≥" }),
        (None, Some(h)) => format!("allowed {key} ≤ {h}"),
        (None, None) => "allowed: a finite number".into(),
    };
    Err(CaseError::Range {
        key: key.into(),
        value: value.to_string(),
        allowed,
        meaning: meaning.into(),
    })
}

impl Case {
    /// Reads and checks a case file.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Read {
            path: path.display().to_string(),
            error: source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let mut case = Self::parse_in(&text, base).map_err(|e| match e {
            CaseError::Parse { message, .. } => CaseError::Parse {
                path: path.display().to_string(),
                message,
            },
            other => other,
        })?;
        if case.name.is_none() {
            case.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        Ok(case)
    }

    /// Parses and checks case text (a recorded free stream's file relative to the current
    /// folder).
    pub fn parse(text: &str) -> Result<Self, CaseError> {
        Self::parse_in(text, Path::new("."))
    }

    /// Parses and checks case text whose files (a recorded free stream's) lie relative to
    /// `base`.
    pub fn parse_in(text: &str, base: &Path) -> Result<Self, CaseError> {
        let parse_error = |e: toml::de::Error| CaseError::Parse {
            path: "<text>".into(),
            message: e.to_string(),
        };
        let mut case: Case = toml::from_str(text).map_err(parse_error)?;
        if let Some(flow) = case.flow.as_mut() {
            let table: toml::Table = toml::from_str(text).map_err(parse_error)?;
            let section = table.get("flow").and_then(|f| f.as_table());
            let given: Vec<&str> = ["u_max", "period"]
                .into_iter()
                .filter(|k| section.is_some_and(|f| f.contains_key(*k)))
                .collect();
            flow.read_record(base, &given)?;
        }
        case.validate()?;
        Ok(case)
    }

    /// The case file's `text` as a run folder keeps it: a recorded free stream's file named
    /// by its absolute path (a copy of the case elsewhere still finds it); other cases as
    /// they are, comments and all.
    pub fn portable_text(&self, text: &str) -> Result<String, CaseError> {
        let Some(series) = self.flow.as_ref().and_then(|f| f.series.as_ref()) else {
            return Ok(text.to_string());
        };
        let message = |e: &dyn std::fmt::Display| CaseError::Parse {
            path: "<text>".into(),
            message: e.to_string(),
        };
        let mut table: toml::Table = toml::from_str(text).map_err(|e| message(&e))?;
        if let Some(flow) = table.get_mut("flow").and_then(|f| f.as_table_mut()) {
            flow.insert("series".into(), toml::Value::String(series.clone()));
        }
        toml::to_string(&table).map_err(|e| message(&e))
    }

    /// The case's name for outputs.
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("case")
    }

    /// Checks every value against its range (declared in [`keys::ROWS`]) and the keys against
    /// each other.
    pub fn validate(&self) -> Result<(), CaseError> {
        let (flow, coupled) = match (&self.flow, self.classes.is_empty()) {
            (None, true) => {
                return Err(CaseError::Inconsistent(
                    "the case has neither [[classes]] (a bed) nor [flow] (a column-only run): give one of them".into(),
                ))
            }
            (flow, no_bed) => (flow.is_some(), flow.is_some() && !no_bed),
        };
        keys::check_all(self, flow, coupled)?;
        self.check_classes()?;
        self.check_contact()?;
        if let Some(f) = &self.flow {
            self.check_flow(f)?;
        }
        if coupled && self.coupling.anchor == AnchorName::Wall {
            self.check_anchor()?;
        }
        if coupled && self.coupling.fluid_steps == 0 {
            return Err(CaseError::Inconsistent(
                "coupling.fluid_steps = 0: the fluid needs at least one step per exchange".into(),
            ));
        }
        Ok(())
    }

    /// `coupling.anchor = "wall"` continues the wall function's log layer below the first
    /// cell: it needs a rough k–ε wall, whose log law has the zero z₀ = C_s k_s/E.
    fn check_anchor(&self) -> Result<(), CaseError> {
        match &self.flow {
            Some(f) if f.closure == ClosureName::KEpsilon && f.wall == WallName::Rough => Ok(()),
            _ => Err(CaseError::Inconsistent(
                "coupling.anchor = \"wall\" continues the rough wall's log layer below the first cell: it needs \
                 flow.closure = \"k-epsilon\" and flow.wall = \"rough\"; set those or coupling.anchor = \"first-centre\""
                    .into(),
            )),
        }
    }

    /// Each class's diameter (below the width) and density.
    fn check_classes(&self) -> Result<(), CaseError> {
        for (k, c) in self.classes.iter().enumerate() {
            check(
                &format!("classes[{k}].diameter"),
                c.diameter,
                Some(0.0),
                Some(self.domain.width),
                true,
                "grain diameter in m, below the width",
            )?;
            if let Some(rho) = c.density {
                check(
                    &format!("classes[{k}].density"),
                    rho,
                    Some(0.0),
                    None,
                    true,
                    "grain density in kg/m³",
                )?;
            }
        }
        Ok(())
    }

    /// The contact keys that only one law or stiffness takes.
    fn check_contact(&self) -> Result<(), CaseError> {
        let c = &self.contact;
        if c.reference_load.is_some() && (c.law != LawName::Voigt || c.stiffness != StiffnessName::Paper) {
            return Err(CaseError::Inconsistent(
                "contact.reference_load is only used with law = \"voigt\" and stiffness = \"paper\" (the own-load \
                 stiffness takes each contact's load): remove it"
                    .into(),
            ));
        }
        let explicit = [
            ("kn", c.kn),
            ("kt", c.kt),
            ("gamma_n", c.gamma_n),
            ("gamma_t", c.gamma_t),
        ];
        let is_explicit = c.law == LawName::Voigt && c.stiffness == StiffnessName::Explicit;
        for (key, value) in explicit {
            match (is_explicit, value) {
                (true, None) => {
                    return Err(CaseError::Inconsistent(format!(
                        "contact.stiffness = \"explicit\" needs contact.{key}: give kn, kt (N/m), gamma_n and gamma_t (1/s)"
                    )))
                }
                (false, Some(_)) => {
                    return Err(CaseError::Inconsistent(format!(
                        "contact.{key} is only used with law = \"voigt\" and stiffness = \"explicit\"; remove it or set contact.stiffness = \"explicit\""
                    )))
                }
                (true, Some(v)) => check(&format!("contact.{key}"), v, Some(0.0), None, false, "explicit Voigt constant")?,
                (false, None) => {}
            }
        }
        Ok(())
    }

    /// A current (`flow.current`): alone, coupled one-way with the built-in column (its
    /// flow-rate control holds it); under a wave, grown alone first (`flow.spin_up`, which
    /// finds its own mean pressure gradient), coupled one-way with either fluid. The spin-up
    /// only with a current.
    fn check_current(&self, f: &FlowSpec) -> Result<(), CaseError> {
        let refuse = |why: &str| Err(CaseError::Inconsistent(why.into()));
        if f.current == 0.0 {
            if f.u_max == 0.0 {
                return refuse(
                    "flow.u_max = 0 and flow.current = 0: the flow has neither a wave nor a current; give one",
                );
            }
            if f.spin_up != 0.0 {
                return refuse(
                    "flow.spin_up runs a current alone before the grains start; a wave alone starts from rest with the \
                     grains (the paper's developing stage): remove flow.spin_up or give flow.current",
                );
            }
            return Ok(());
        }
        if f.u_max != 0.0 && f.spin_up <= 0.0 {
            return refuse(
                "flow.current under a wave needs flow.spin_up > 0: the current grows alone first, which finds the mean \
                 pressure gradient that drives it under the wave (30 s grows it over a 0.10 m column; docs/physics.md §5)",
            );
        }
        let openfoam_ok = f.u_max != 0.0 || self.coupling.fluid == FluidName::Builtin;
        if self.classes.is_empty() || self.coupling.mode != CouplingMode::OneWay || !openfoam_ok {
            return refuse(
                "flow.current runs coupled one-way: give the case a bed ([[classes]]) and coupling.mode = \"one-way\"; \
                 a current alone (flow.u_max = 0) runs with coupling.fluid = \"builtin\", whose flow-rate control holds it",
            );
        }
        Ok(())
    }

    /// The flow's, the post-processing's and the cross-check's keys against each other.
    /// A shape's own keys only with that shape, and the Stokes wave's second harmonic within
    /// a quarter of U_max (beyond it the trough splits in two).
    fn check_shape(&self, f: &FlowSpec) -> Result<(), CaseError> {
        let skewed = f.nonlinearity != 0.0 || f.skew_phase != 0.0;
        if skewed && f.shape != ShapeName::Skewed {
            return Err(CaseError::Inconsistent(
                "flow.nonlinearity and flow.skew_phase shape a skewed wave: add flow.shape = \"skewed\" or leave them out"
                    .into(),
            ));
        }
        if f.second_harmonic != 0.0 && f.shape != ShapeName::Stokes2 {
            return Err(CaseError::Inconsistent(
                "flow.second_harmonic shapes a Stokes wave: add flow.shape = \"stokes2\" or leave it out".into(),
            ));
        }
        if f.shape == ShapeName::Series && f.series_repeat == RepeatName::Once {
            let periods = if self.classes.is_empty() {
                f.periods as f64
            } else {
                self.coupling.periods
            };
            if periods > 1.0 + 1e-9 {
                return Err(CaseError::Inconsistent(format!(
                    "a once-through flow.series lasts {} s, and the run asks for {periods} of it: set {} = 1 (or less), \
                     or give a periodic series (flow.series_repeat = \"periodic\")",
                    f.period,
                    if self.classes.is_empty() { "flow.periods" } else { "coupling.periods" }
                )));
            }
        }
        if f.shape == ShapeName::Stokes2 && f.second_harmonic > 0.25 * f.u_max {
            return Err(CaseError::Inconsistent(format!(
                "flow.second_harmonic = {} m/s is more than a quarter of flow.u_max = {} m/s: the Stokes wave's trough \
                 would split in two; second-order Stokes holds only for U₂ ≤ U_max/4",
                f.second_harmonic, f.u_max
            )));
        }
        Ok(())
    }

    fn check_flow(&self, f: &FlowSpec) -> Result<(), CaseError> {
        self.check_current(f)?;
        if f.mean_flow == MeanFlowName::Held
            && (f.u_max == 0.0 || (!self.classes.is_empty() && self.coupling.mode != CouplingMode::OneWay))
        {
            return Err(CaseError::Inconsistent(
                "flow.mean_flow = \"held\" holds a wave's mean flow in a one-way column: give a wave (flow.u_max > 0) \
                 and coupling.mode = \"one-way\", or flow.mean_flow = \"free\""
                    .into(),
            ));
        }
        self.check_shape(f)?;
        if f.periods == 0 || f.steps_per_period < 8 || f.outputs_per_period == 0 {
            return Err(CaseError::Inconsistent(format!(
                "flow.periods = {}, flow.steps_per_period = {}, flow.outputs_per_period = {}: give at least 1 period, \
                 8 steps and 1 output per period",
                f.periods, f.steps_per_period, f.outputs_per_period
            )));
        }
        if !f.steps_per_period.is_multiple_of(f.outputs_per_period) {
            return Err(CaseError::Inconsistent(format!(
                "flow.steps_per_period = {} is not a multiple of flow.outputs_per_period = {}",
                f.steps_per_period, f.outputs_per_period
            )));
        }
        if f.wall == WallName::Rough && f.roughness.is_none() && self.grains.mean_diameter.is_none() {
            return Err(CaseError::Inconsistent(
                "a rough bed needs flow.roughness or grains.mean_diameter (k_s = d_m)".into(),
            ));
        }
        if f.cells == Some(0) {
            return Err(CaseError::Inconsistent(
                "flow.cells = 0: a column needs at least one cell".into(),
            ));
        }
        if f.cells.is_some() && f.first_cell.is_some() {
            return Err(CaseError::Inconsistent(
                "flow.cells and flow.first_cell both fix the grid: give one of them".into(),
            ));
        }
        if self.post.hiding_factor <= 1.0 {
            return Err(CaseError::Inconsistent(format!(
                "post.hiding_factor = {} must be above 1 (a factor either side of Egiazaroff's curve)",
                self.post.hiding_factor
            )));
        }
        let phases = self.crosscheck.phases;
        if phases == 0 || !f.steps_per_period.is_multiple_of(phases) {
            return Err(CaseError::Inconsistent(format!(
                "crosscheck.phases = {phases} must be at least 1 and divide flow.steps_per_period = {}",
                f.steps_per_period
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "[domain]\nlength = 0.3\n[[classes]]\nname = \"small\"\ndiameter = 5.15e-3\ncount = 100\n";

    /// Regression: cases/jensen.toml named measurements outside the repository, which a
    /// user who clones it does not have. Every shipped case parses and passes its checks,
    /// and every file or folder it names lies inside the repository and exists.
    #[test]
    fn every_shipped_case_loads_and_its_data_are_in_the_repository() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .canonicalize()
            .unwrap();
        let mut cases: Vec<_> = std::fs::read_dir(root.join("cases"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        cases.sort();
        assert!(cases.len() >= 8, "{cases:?}");
        for path in cases {
            let case = Case::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            if let Some(folder) = &case.crosscheck.measurements {
                let data = path
                    .parent()
                    .unwrap()
                    .join(folder)
                    .canonicalize()
                    .unwrap_or_else(|e| panic!("{}: crosscheck.measurements = {folder:?}: {e}", path.display()));
                assert!(
                    data.starts_with(&root),
                    "{} names {} outside the repository",
                    path.display(),
                    data.display()
                );
                for file in ["P10MEANU.DAT", "TAUMEAN.DAT"] {
                    assert!(data.join(file).is_file(), "{}: {file} is missing", data.display());
                }
            }
        }
    }

    /// Regression: the read error quoted the system's reason and also handed it on as its
    /// source, so the program's error chain printed the reason twice.
    #[test]
    fn missing_case_file_says_the_reason_once() {
        let e = anyhow::Error::from(Case::load(Path::new("/nowhere/case.toml")).unwrap_err());
        let text = format!("{e:#}");
        assert!(text.starts_with("cannot read case file /nowhere/case.toml: "), "{text}");
        assert_eq!(text.matches("No such file").count(), 1, "{text}");
    }

    #[test]
    fn minimal_case_gets_documented_defaults() {
        let case = Case::parse(MINIMAL).unwrap();
        assert_eq!(case.domain.width, 0.10);
        assert_eq!(case.contact.friction, 0.4);
        assert_eq!(case.contact.damping_ratio, 1.0);
        assert_eq!(case.fluid.drag_coefficient, 0.4);
        let config = case.engine_config().unwrap();
        assert!(config.dt > 0.0 && config.dt <= 1e-3);
    }

    #[test]
    fn unknown_key_is_named() {
        let err = Case::parse(&format!("{MINIMAL}[contact]\nfriciton = 0.3\n"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("friciton"), "{err}");
    }

    #[test]
    fn out_of_range_value_names_key_value_and_range() {
        let err = Case::parse(&format!("{MINIMAL}[contact]\nfriction = -0.1\n"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("contact.friction") && err.contains("-0.1") && err.contains("≤ 2"),
            "{err}"
        );
    }

    /// The post-processing choices are checked like every key, and the own-load stiffness
    /// refuses a reference load it would not use.
    #[test]
    fn post_choices_and_the_own_load_stiffness_are_checked() {
        let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        assert_eq!(Case::parse(&quick).unwrap().post, PostSpec::default());
        let err = Case::parse(&format!("{quick}\n[post]\nwall_layer = -1.0\n"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("post.wall_layer") && err.contains("-1"), "{err}");
        let err = Case::parse(&format!("{quick}\n[post]\nhiding_factor = 0.9\n"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("post.hiding_factor = 0.9 must be above 1"), "{err}");
        let with_load = quick.replacen("friction = 0.4", "friction = 0.4\nreference_load = 2e-3", 1);
        let err = Case::parse(&with_load).unwrap_err().to_string();
        assert!(err.contains("contact.reference_load is only used with"), "{err}");
    }

    /// A hindered drag law reads the fluid fraction at the grain: one-way (clear fluid) and
    /// two-way (the column's cells through the bed) both take it; a hindrance exponent out
    /// of range is refused by name.
    #[test]
    fn a_hindered_drag_law_runs_one_way_and_two_way() {
        let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        let di_felice = quick.replace("drag = \"constant\"", "drag = \"di-felice\"");
        assert_eq!(Case::parse(&di_felice).unwrap().fluid.drag, DragName::DiFelice);
        let two_way = di_felice.replace("mode = \"one-way\"", "mode = \"two-way\"");
        assert_eq!(Case::parse(&two_way).unwrap().coupling.mode, CouplingMode::TwoWay);
        let low = quick.replace(
            "drag_coefficient = 0.4",
            "drag_coefficient = 0.4\nhindrance_exponent = 1.0",
        );
        let err = Case::parse(&low).unwrap_err().to_string();
        assert!(err.contains("fluid.hindrance_exponent"), "{err}");
    }

    /// The wall anchoring continues a rough wall's log layer, so a smooth or laminar column
    /// is refused with the keys to change; the quick case takes both anchorings.
    #[test]
    fn the_wall_anchoring_needs_a_rough_k_epsilon_wall() {
        let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        assert_eq!(Case::parse(&quick).unwrap().coupling.anchor, AnchorName::Wall);
        let centre = quick.replacen("mode = \"one-way\"", "mode = \"one-way\"\nanchor = \"first-centre\"", 1);
        assert_eq!(Case::parse(&centre).unwrap().coupling.anchor, AnchorName::FirstCentre);
        let wall = quick.replacen("mode = \"one-way\"", "mode = \"one-way\"\nanchor = \"wall\"", 1);
        let smooth = wall.replacen("wall = \"rough\"", "wall = \"smooth\"", 1);
        let err = Case::parse(&smooth).unwrap_err().to_string();
        assert!(
            err.contains("coupling.anchor = \"wall\"") && err.contains("flow.wall = \"rough\""),
            "{err}"
        );
    }

    /// A steady current runs alone, coupled one-way with the built-in column, and a wave on
    /// it after its spin-up with either fluid; a wave on a current without the spin-up, a
    /// current alone with OpenFOAM, a flow with neither, a two-way current and a wave's
    /// spin-up are each refused with the key to change.
    #[test]
    fn a_current_runs_alone_or_under_a_wave_and_the_rest_is_refused_by_name() {
        let steady = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/uniform-dm-steady.toml"
        ))
        .unwrap();
        let case = Case::parse(&steady).unwrap();
        assert_eq!(case.flow.as_ref().map(|f| (f.u_max, f.current)), Some((0.0, 1.115)));
        let refused = |text: String, says: &str| {
            let err = Case::parse(&text).unwrap_err().to_string();
            assert!(err.contains(says), "{err}");
        };
        let on_current = steady.replacen("u_max = 0.0", "u_max = 0.85", 1);
        assert!(Case::parse(&on_current).is_ok());
        assert!(Case::parse(&on_current.replacen("fluid = \"builtin\"", "fluid = \"openfoam\"", 1)).is_ok());
        refused(
            on_current.replacen("spin_up = 30.0", "spin_up = 0.0", 1),
            "flow.current under a wave needs flow.spin_up > 0",
        );
        refused(
            steady.replacen("fluid = \"builtin\"", "fluid = \"openfoam\"", 1),
            "a current alone (flow.u_max = 0) runs with coupling.fluid = \"builtin\"",
        );
        refused(
            steady.replacen("current = 1.115", "current = 0.0", 1),
            "neither a wave nor a current",
        );
        refused(
            steady.replacen("mode = \"one-way\"", "mode = \"two-way\"", 1),
            "flow.current runs coupled one-way",
        );
        let wave = steady
            .replacen("u_max = 0.0", "u_max = 0.85", 1)
            .replacen("current = 1.115", "current = 0.0", 1);
        refused(wave, "flow.spin_up runs a current alone");
    }

    #[test]
    fn explicit_stiffness_needs_all_four_constants() {
        let err = Case::parse(&format!("{MINIMAL}[contact]\nstiffness = \"explicit\"\nkn = 200.0\n"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("contact.kt"), "{err}");
    }

    #[test]
    fn unstable_time_step_is_refused_with_both_numbers() {
        let case = Case::parse(&format!("{MINIMAL}[time]\ndt = 5e-3\n")).unwrap();
        let err = case.engine_config().unwrap_err().to_string();
        assert!(err.contains("5.000e-3") && err.contains("allows at most"), "{err}");
    }
}

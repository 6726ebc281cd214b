//! The allowed range of every numeric case key, as one table ([`RANGES`]): the key, where it
//! applies, how to read it from a case, its bounds and what it means. [`Case::validate`]
//! walks the table; a test holds it against the README's key table (every key documented,
//! every default the README gives the one the schema gives).

use super::{Case, CaseError};

/// Which cases a key's range applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Every case.
    Always,
    /// Cases with a `[flow]` (column-only or coupled).
    Flow,
    /// Coupled cases (`[[classes]]` and `[flow]`).
    Coupled,
}

/// The upper bound of a range.
#[derive(Clone, Copy, Debug)]
pub enum Upper {
    /// None.
    Open,
    /// A number.
    At(f64),
    /// Another value of the case, named.
    Of(&'static str, fn(&Case) -> f64),
}

/// One key's range: lo < value (or lo ≤ value where not `strict`) and value ≤ the upper bound.
#[derive(Clone, Copy, Debug)]
pub struct Range {
    /// The key as the case file writes it.
    pub key: &'static str,
    /// Where it applies.
    pub scope: Scope,
    /// Its value in a case; none where the key is optional and not given.
    pub get: fn(&Case) -> Option<f64>,
    /// The lower bound, if any.
    pub lo: Option<f64>,
    /// The upper bound.
    pub hi: Upper,
    /// Whether the lower bound itself is excluded.
    pub strict: bool,
    /// What the value means, with its unit.
    pub meaning: &'static str,
}

impl Range {
    /// Checks the key's value in `case`, if it has one.
    pub fn check(&self, case: &Case) -> Result<(), CaseError> {
        let Some(value) = (self.get)(case) else {
            return Ok(());
        };
        let (hi, of) = match self.hi {
            Upper::Open => (None, None),
            Upper::At(h) => (Some(h), None),
            Upper::Of(name, of) => (Some(of(case)), Some(name)),
        };
        super::check(self.key, value, self.lo, hi, self.strict, self.meaning).map_err(|e| match (e, of) {
            (
                CaseError::Range {
                    key,
                    value,
                    allowed,
                    meaning,
                },
                Some(name),
            ) => CaseError::Range {
                key,
                value,
                allowed: format!("{allowed} ({name})"),
                meaning,
            },
            (e, _) => e,
        })
    }
}

const fn range(
    key: &'static str,
    scope: Scope,
    get: fn(&Case) -> Option<f64>,
    (lo, hi, strict): (Option<f64>, Upper, bool),
    meaning: &'static str,
) -> Range {
    Range {
        key,
        scope,
        get,
        lo,
        hi,
        strict,
        meaning,
    }
}

/// Positive: 0 < value.
const POSITIVE: (Option<f64>, Upper, bool) = (Some(0.0), Upper::Open, true);
/// Not negative: 0 ≤ value.
const NOT_NEGATIVE: (Option<f64>, Upper, bool) = (Some(0.0), Upper::Open, false);
/// A fraction: 0 < value ≤ 1.
const FRACTION: (Option<f64>, Upper, bool) = (Some(0.0), Upper::At(1.0), true);

/// lo ≤ value ≤ hi.
const fn within(lo: f64, hi: f64) -> (Option<f64>, Upper, bool) {
    (Some(lo), Upper::At(hi), false)
}

/// lo < value ≤ hi.
const fn above_to(lo: f64, hi: f64) -> (Option<f64>, Upper, bool) {
    (Some(lo), Upper::At(hi), true)
}

/// 0 < value ≤ the case's value named `name`.
const fn positive_to(name: &'static str, of: fn(&Case) -> f64) -> (Option<f64>, Upper, bool) {
    (Some(0.0), Upper::Of(name, of), true)
}

use Scope::{Always, Coupled, Flow};

/// Every numeric key's range, in the order of the README's key table.
pub static RANGES: &[Range] = &[
    range(
        "domain.length",
        Always,
        |c| Some(c.domain.length),
        POSITIVE,
        "periodic streamwise length L in m",
    ),
    range(
        "domain.width",
        Always,
        |c| Some(c.domain.width),
        POSITIVE,
        "width W between the side walls in m",
    ),
    range(
        "domain.gravity",
        Always,
        |c| Some(c.domain.gravity),
        within(0.0, 100.0),
        "gravitational acceleration in m/s²",
    ),
    range(
        "grains.density",
        Always,
        |c| Some(c.grains.density),
        POSITIVE,
        "grain density σ in kg/m³",
    ),
    range(
        "grains.youngs_modulus",
        Always,
        |c| Some(c.grains.youngs_modulus),
        POSITIVE,
        "Young's modulus E in Pa",
    ),
    range(
        "grains.poisson_ratio",
        Always,
        |c| Some(c.grains.poisson_ratio),
        within(-1.0, 0.5),
        "Poisson's ratio ν",
    ),
    range(
        "grains.mean_diameter",
        Always,
        |c| c.grains.mean_diameter,
        POSITIVE,
        "mean diameter d_m in m",
    ),
    range(
        "grains.reference_diameter",
        Always,
        |c| c.grains.reference_diameter,
        POSITIVE,
        "the paper's reference diameter d in m",
    ),
    range(
        "walls.youngs_modulus",
        Always,
        |c| Some(c.walls.youngs_modulus),
        POSITIVE,
        "wall Young's modulus in Pa (inf: rigid)",
    ),
    range(
        "walls.poisson_ratio",
        Always,
        |c| Some(c.walls.poisson_ratio),
        within(-1.0, 0.5),
        "wall Poisson's ratio",
    ),
    range(
        "fluid.density",
        Always,
        |c| Some(c.fluid.density),
        NOT_NEGATIVE,
        "fluid density ρ in kg/m³ (0: dry)",
    ),
    range(
        "fluid.kinematic_viscosity",
        Always,
        |c| Some(c.fluid.kinematic_viscosity),
        POSITIVE,
        "kinematic viscosity in m²/s",
    ),
    range(
        "fluid.added_mass_coefficient",
        Always,
        |c| Some(c.fluid.added_mass_coefficient),
        within(0.0, 2.0),
        "added-mass coefficient C_M",
    ),
    range(
        "fluid.drag_coefficient",
        Always,
        |c| Some(c.fluid.drag_coefficient),
        within(0.0, 10.0),
        "constant drag coefficient C_D",
    ),
    range(
        "fluid.hindrance_exponent",
        Always,
        |c| Some(c.fluid.hindrance_exponent),
        within(1.5, 5.0),
        "Richardson & Zaki's exponent n (2.39–4.65 in their correlation)",
    ),
    range(
        "contact.friction",
        Always,
        |c| Some(c.contact.friction),
        within(0.0, 2.0),
        "Coulomb friction coefficient μ",
    ),
    range(
        "contact.damping_ratio",
        Always,
        |c| Some(c.contact.damping_ratio),
        within(0.0, 10.0),
        "damping ratio ζ of eq. 15",
    ),
    range(
        "contact.restitution",
        Always,
        |c| Some(c.contact.restitution),
        FRACTION,
        "coefficient of restitution",
    ),
    range(
        "contact.reference_load",
        Always,
        |c| c.contact.reference_load,
        POSITIVE,
        "reference load P_n of eq. 13 in N",
    ),
    range("time.dt", Always, |c| c.time.dt, above_to(0.0, 1.0), "time step in s"),
    range(
        "time.velocity_prediction",
        Always,
        |c| Some(c.time.velocity_prediction),
        within(0.5, 1.0),
        "velocity prediction λ of the dashpot",
    ),
    range(
        "stability.safety_factor",
        Always,
        |c| Some(c.stability.safety_factor),
        FRACTION,
        "fraction of the stable step",
    ),
    range(
        "stability.max_overlap_fraction",
        Always,
        |c| Some(c.stability.max_overlap_fraction),
        above_to(0.0, 0.9),
        "largest overlap over the smaller diameter",
    ),
    range(
        "neighbour.skin",
        Always,
        |c| c.neighbour.skin,
        positive_to("domain.length / 4", |c| c.domain.length / 4.0),
        "Verlet skin in m",
    ),
    range(
        "bed.gap",
        Always,
        |c| Some(c.bed.gap),
        within(0.0, 2.0),
        "clearance between grains at the nodes, fraction of d",
    ),
    range(
        "bed.jitter",
        Always,
        |c| Some(c.bed.jitter),
        within(0.0, 1.0),
        "random offset, fraction of the free space",
    ),
    range(
        "bed.settle_rms_speed",
        Always,
        |c| Some(c.bed.settle_rms_speed),
        POSITIVE,
        "settled when the rms speed is below this, m/s",
    ),
    range(
        "bed.settle_max_time",
        Always,
        |c| Some(c.bed.settle_max_time),
        POSITIVE,
        "settling time limit in s",
    ),
    range(
        "bed.settle_check_interval",
        Always,
        |c| Some(c.bed.settle_check_interval),
        POSITIVE,
        "interval of the settling test in s",
    ),
    range(
        "bed.settle_damping",
        Always,
        |c| Some(c.bed.settle_damping),
        NOT_NEGATIVE,
        "background damping during settling, 1/s",
    ),
    range(
        "shaking.amplitude",
        Always,
        |c| c.shaking.as_ref().map(|s| s.amplitude),
        (None, Upper::Open, false),
        "shaking acceleration in m/s²",
    ),
    range(
        "shaking.period",
        Always,
        |c| c.shaking.as_ref().map(|s| s.period),
        POSITIVE,
        "shaking period in s",
    ),
    range(
        "shaking.depth",
        Always,
        |c| c.shaking.as_ref().map(|s| s.depth),
        POSITIVE,
        "shaken layer thickness in m",
    ),
    range(
        "sleep.speed",
        Coupled,
        |c| c.sleep.as_ref().map(|s| s.speed),
        POSITIVE,
        "speed below which a grain is quiet, m/s",
    ),
    range(
        "sleep.window",
        Coupled,
        |c| c.sleep.as_ref().map(|s| s.window),
        POSITIVE,
        "time a grain and its contacts stay quiet before it sleeps, s",
    ),
    range(
        "sleep.depth",
        Coupled,
        |c| c.sleep.as_ref().map(|s| s.depth),
        NOT_NEGATIVE,
        "depth below the bed surface where grains may sleep, in d_m",
    ),
    range(
        "flow.u_max",
        Flow,
        |c| c.flow.as_ref().map(|f| f.u_max),
        NOT_NEGATIVE,
        "free-stream velocity amplitude in m/s",
    ),
    range(
        "flow.current",
        Flow,
        |c| c.flow.as_ref().map(|f| f.current),
        within(-10.0, 10.0),
        "steady current in m/s",
    ),
    range(
        "flow.spin_up",
        Flow,
        |c| c.flow.as_ref().map(|f| f.spin_up),
        within(0.0, 1000.0),
        "seconds the column runs alone",
    ),
    range(
        "flow.period",
        Flow,
        |c| c.flow.as_ref().map(|f| f.period),
        POSITIVE,
        "period of the oscillation in s",
    ),
    range(
        "flow.height",
        Flow,
        |c| c.flow.as_ref().map(|f| f.height),
        POSITIVE,
        "column height in m",
    ),
    range(
        "flow.grading",
        Flow,
        |c| c.flow.as_ref().map(|f| f.grading),
        within(1.0, 2.0),
        "growth ratio of the cells",
    ),
    range(
        "flow.roughness",
        Flow,
        |c| c.flow.as_ref().and_then(|f| f.roughness),
        positive_to("flow.height", flow_height),
        "equivalent roughness k_s in m",
    ),
    range(
        "flow.roughness_constant",
        Flow,
        |c| c.flow.as_ref().map(|f| f.roughness_constant),
        above_to(0.0, 10.0),
        "roughness constant C_s of the rough wall function",
    ),
    range(
        "flow.first_cell",
        Flow,
        |c| c.flow.as_ref().and_then(|f| f.first_cell),
        positive_to("flow.height", flow_height),
        "thickness of the cell at the bed in m",
    ),
    range(
        "post.wall_layer",
        Flow,
        |c| Some(c.post.wall_layer),
        POSITIVE,
        "wall layer width in d₃",
    ),
    range(
        "post.central_half_width",
        Flow,
        |c| Some(c.post.central_half_width),
        POSITIVE,
        "half width of the central region, m",
    ),
    range("post.bin", Flow, |c| Some(c.post.bin), POSITIVE, "height bin in d"),
    range(
        "post.top_layers",
        Flow,
        |c| Some(c.post.top_layers),
        POSITIVE,
        "depth of the top layers in d",
    ),
    range(
        "post.phase_window",
        Flow,
        |c| Some(c.post.phase_window),
        above_to(0.0, 45.0),
        "phase window, degrees either side",
    ),
    range(
        "post.onset_speed",
        Flow,
        |c| Some(c.post.onset_speed),
        POSITIVE,
        "onset speed in √((s − 1) g d_k)",
    ),
    range(
        "post.hiding_factor",
        Flow,
        |c| Some(c.post.hiding_factor),
        POSITIVE,
        "factor off Egiazaroff's curve",
    ),
    range(
        "post.calibration_factor",
        Flow,
        |c| Some(c.post.calibration_factor),
        above_to(1.0, 100.0),
        "factor off the transport formula",
    ),
    range(
        "post.shields_tolerance",
        Flow,
        |c| Some(c.post.shields_tolerance),
        above_to(0.0, 1.0),
        "fraction off Tanaka & Thu's Shields number",
    ),
    range(
        "crosscheck.velocity_tolerance",
        Flow,
        |c| Some(c.crosscheck.velocity_tolerance),
        FRACTION,
        "fraction of U_max",
    ),
    range(
        "crosscheck.friction_factor_tolerance",
        Flow,
        |c| Some(c.crosscheck.friction_factor_tolerance),
        FRACTION,
        "relative difference of f_w",
    ),
    range(
        "crosscheck.k_tolerance",
        Flow,
        |c| Some(c.crosscheck.k_tolerance),
        FRACTION,
        "fraction of the largest k",
    ),
    range(
        "crosscheck.phase_lead_tolerance",
        Flow,
        |c| Some(c.crosscheck.phase_lead_tolerance),
        above_to(0.0, 180.0),
        "degrees",
    ),
    range(
        "crosscheck.timeout",
        Flow,
        |c| Some(c.crosscheck.timeout),
        POSITIVE,
        "seconds per OpenFOAM utility",
    ),
    range(
        "crosscheck.bulk_velocity",
        Flow,
        |c| c.crosscheck.bulk_velocity,
        above_to(0.0, 100.0),
        "bulk velocity in m/s",
    ),
    range(
        "coupling.periods",
        Coupled,
        |c| Some(c.coupling.periods),
        above_to(0.0, 1e4),
        "length of the run in periods T",
    ),
    range(
        "coupling.exchange_interval",
        Coupled,
        |c| c.coupling.exchange_interval,
        POSITIVE,
        "seconds",
    ),
    range(
        "coupling.output_interval",
        Coupled,
        |c| c.coupling.output_interval,
        POSITIVE,
        "seconds",
    ),
    range(
        "coupling.series_interval",
        Coupled,
        |c| c.coupling.series_interval,
        POSITIVE,
        "seconds",
    ),
    range(
        "coupling.checkpoint_interval",
        Coupled,
        |c| c.coupling.checkpoint_interval,
        POSITIVE,
        "seconds",
    ),
    range(
        "coupling.eddy_lifetime",
        Coupled,
        |c| Some(c.coupling.eddy_lifetime),
        above_to(0.0, 100.0),
        "the fluctuation's eddy lifetime in units of k/ε",
    ),
    range(
        "coupling.surface_patch",
        Coupled,
        |c| Some(c.coupling.surface_patch),
        above_to(0.0, 20.0),
        "side of the surface patches in d_m",
    ),
    range(
        "coupling.bottom_offset",
        Coupled,
        |c| Some(c.coupling.bottom_offset),
        within(-10.0, 10.0),
        "in the reference diameter d",
    ),
    range(
        "coupling.fluid_fraction_floor",
        Coupled,
        |c| Some(c.coupling.fluid_fraction_floor),
        FRACTION,
        "smallest fluid fraction",
    ),
    range(
        "coupling.bed_cell",
        Coupled,
        |c| Some(c.coupling.bed_cell),
        within(0.05, 5.0),
        "cell thickness in the bed, in the reference diameter d",
    ),
    range(
        "coupling.packed_fluid_fraction",
        Coupled,
        |c| Some(c.coupling.packed_fluid_fraction),
        FRACTION,
        "fluid fraction of the packed bed",
    ),
];

/// The column height of a case with a `[flow]` (the table reads it only there).
fn flow_height(case: &Case) -> f64 {
    case.flow.as_ref().map_or(f64::INFINITY, |f| f.height)
}

#[cfg(test)]
mod tests {
    //! The range table against the README's key table: a key the table checks but the README
    //! does not document, or a default the README states differently from the schema's, is
    //! the documentation drifting from the program. Defaults compare to 1e-12 relative (the
    //! README writes them as decimals).

    use super::*;

    /// The README's key table: each row's keys (in backticks) and default cell.
    fn readme_rows() -> Vec<(Vec<String>, String)> {
        let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
        readme
            .lines()
            .filter(|l| l.starts_with("| `"))
            .map(|l| {
                let cells: Vec<&str> = l.split(" | ").collect();
                let keys = cells[0].split('`').skip(1).step_by(2).map(str::to_string).collect();
                (keys, cells.get(1).unwrap_or(&"").trim().to_string())
            })
            .collect()
    }

    /// A coupled case with every optional key at its default.
    fn defaults() -> Case {
        Case::parse(
            "[domain]\nlength = 0.5\n[[classes]]\nname = \"a\"\ndiameter = 5e-3\ncount = 10\n[grains]\nmean_diameter = 5e-3\n\
             [flow]\nu_max = 0.85\nperiod = 5.0\n[coupling]\n",
        )
        .unwrap()
    }

    #[test]
    fn every_checked_key_is_in_the_readme_with_the_schemas_default() {
        let rows = readme_rows();
        assert!(rows.len() > 40, "the README's key table has {} rows", rows.len());
        let case = defaults();
        let (mut compared, mut drift) = (0, Vec::new());
        for r in RANGES {
            let Some((keys, default)) = rows.iter().find(|(keys, _)| keys.iter().any(|k| k == r.key)) else {
                drift.push(format!("{} is checked but not in the README's key table", r.key));
                continue;
            };
            let given: Vec<&str> = default.split(", ").collect();
            if given.len() != keys.len() {
                continue;
            }
            let at = keys.iter().position(|k| k == r.key).unwrap();
            let (Ok(readme), Some(schema)) = (given[at].parse::<f64>(), (r.get)(&case)) else {
                continue;
            };
            if (readme - schema).abs() > 1e-12 * schema.abs() {
                drift.push(format!(
                    "{}: the README gives {readme} as its default, the schema {schema}",
                    r.key
                ));
            }
            compared += 1;
        }
        assert!(drift.is_empty(), "{}", drift.join("\n"));
        assert!(compared > 30, "only {compared} defaults compared");
    }

    /// A bound that is another key's value names that key in the refusal.
    #[test]
    fn a_bound_given_by_another_key_is_named_in_the_refusal() {
        let mut case = defaults();
        case.flow.as_mut().unwrap().roughness = Some(1.0);
        let e = case.validate().unwrap_err().to_string();
        assert!(e.contains("flow.roughness = 1") && e.contains("(flow.height)"), "{e}");
    }
}

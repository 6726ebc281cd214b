//! The one place a case key is declared. Each row of [`ROWS`] is a row of the README's key
//! table: its keys, each with its unit, its default and, for a numeric key, its allowed range,
//! and the sentence that says what they do. From it come
//!
//! - the defaults of the schema in `case.rs` ([`number`], [`whole`], [`choice`], [`flag`]),
//!   except those worked out from other values, which the code computes and the row describes;
//! - the range checks of [`Case::validate`](super::Case::validate) (`case/ranges.rs` walks
//!   the table);
//! - the README's key table ([`markdown`]), which a test holds byte for byte.
//!
//! To add a key: add its field to the section's struct in `case.rs` (its default, if a
//! literal, read from here, e.g. `keys::number("flow.grading")`), add its row (or its key to
//! a row) here in the README's order, and regenerate the README's table with
//! `SHEETFLOW_WRITE_README=1 cargo test -p sheetflow --lib readme`. The tests of
//! `case/keys/tests.rs` fail until the field, the row and the README agree.

use super::ranges::{
    above_to, flow_height, positive_to, within, Bounds, Range,
    Scope::{self, Always, Coupled, Flow},
    Upper, FINITE, FRACTION, NOT_NEGATIVE, POSITIVE,
};
use super::{Case, CaseError};
use std::fmt::Write;
use KeyDefault::{Choice, Computed, Flag, Number, Required, Unset};

/// Checks every key whose range applies to the case (`flow`: it has a `[flow]`; `coupled`:
/// and a bed), in the table's order; a range bounded by another key's value comes after every
/// fixed one, so that the bounding key has been checked before it bounds another.
pub fn check_all(case: &Case, flow: bool, coupled: bool) -> Result<(), CaseError> {
    let applies = |r: &Range| match r.scope {
        Scope::Always => true,
        Scope::Flow => flow,
        Scope::Coupled => coupled,
    };
    for relative in [false, true] {
        for key in keys() {
            if let Some(r) = key.range.as_ref().filter(|r| applies(r)) {
                if matches!(r.hi, Upper::Of(..)) == relative {
                    r.check(key.name, case)?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;

/// A key's default, as the README's key table shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyDefault {
    /// A number. The text starts with the number the schema takes and may go on with its
    /// unit, as the README shows it ("0.10", "2°", "1.0 (in d_m)").
    Number(&'static str),
    /// One of the key's choices, as the case file writes it, without the quotes ("voigt").
    Choice(&'static str),
    /// A flag.
    Flag(bool),
    /// Worked out in code from other values; the text says how ("volume-weighted mean").
    Computed(&'static str),
    /// None: a case gives the key where it is used (shown "—").
    Required,
    /// None: the key, or its section, does nothing unless given (shown "none").
    Unset,
}

impl KeyDefault {
    /// The default as the README's default cell shows it.
    fn cell(&self) -> String {
        match *self {
            Number(text) | Computed(text) => text.into(),
            Choice(name) => format!("`\"{name}\"`"),
            Flag(on) => on.to_string(),
            Required => "—".into(),
            Unset => "none".into(),
        }
    }
}

/// One case key.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The dotted key as a case file writes it ("flow.u_max"; "classes[].density" for a key of
    /// each `[[classes]]`).
    pub name: &'static str,
    /// The unit of its value: an SI symbol, a scale of the case ("d", "d_m", "T"), or empty
    /// for a pure number, a count, a choice or a flag.
    pub unit: &'static str,
    /// Its default.
    pub default: KeyDefault,
    /// Its allowed range, for a numeric key that has one.
    pub range: Option<Range>,
}

/// A key without a range.
const fn key(name: &'static str, unit: &'static str, default: KeyDefault) -> Key {
    Key {
        name,
        unit,
        default,
        range: None,
    }
}

impl Key {
    /// The key with the range of the value `get` reads, applying in `scope` and refused with
    /// `meaning`.
    const fn range(self, scope: Scope, get: fn(&Case) -> Option<f64>, bounds: Bounds, meaning: &'static str) -> Key {
        Key {
            range: Some(Range::new(scope, get, bounds, meaning)),
            ..self
        }
    }
}

/// One row of the README's key table.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// The key cell, where it is not the keys in backticks, comma-separated.
    pub label: Option<&'static str>,
    /// The keys, in the order the row names them.
    pub keys: &'static [Key],
    /// The meaning cell, as markdown.
    pub sentence: &'static str,
}

/// A row whose key cell lists its keys.
const fn row(keys: &'static [Key], sentence: &'static str) -> Row {
    Row {
        label: None,
        keys,
        sentence,
    }
}

/// A row whose key cell is `label`.
const fn labelled(label: &'static str, keys: &'static [Key], sentence: &'static str) -> Row {
    Row {
        label: Some(label),
        keys,
        sentence,
    }
}

impl Row {
    /// The key cell: the label, or the keys in backticks.
    pub fn key_cell(&self) -> String {
        match self.label {
            Some(label) => label.into(),
            None => {
                let names: Vec<String> = self.keys.iter().map(|k| format!("`{}`", k.name)).collect();
                names.join(", ")
            }
        }
    }

    /// The default cell: each key's default, comma-separated, or one "—" or "none" for a row
    /// of keys that all have none.
    pub fn default_cell(&self) -> String {
        let first = self.keys[0].default;
        if matches!(first, Required | Unset) && self.keys.iter().all(|k| k.default == first) {
            return first.cell();
        }
        let cells: Vec<String> = self.keys.iter().map(|k| k.default.cell()).collect();
        cells.join(", ")
    }
}

/// Every key in the table's order.
pub fn keys() -> impl Iterator<Item = &'static Key> {
    ROWS.iter().flat_map(|r| r.keys)
}

/// The key named `name`; a name the table lacks is a mistake in `case.rs`.
fn find(name: &str) -> &'static Key {
    keys()
        .find(|k| k.name == name)
        .unwrap_or_else(|| panic!("{name} is not declared in case/keys.rs"))
}

/// The number that starts the default text of the key named `name`.
fn leading_number(name: &str) -> &'static str {
    let Number(text) = find(name).default else {
        panic!("{name}'s default in case/keys.rs is not a number");
    };
    let end = text
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(text.len());
    &text[..end]
}

/// The numeric default of the key named `name`.
pub fn number(name: &str) -> f64 {
    leading_number(name)
        .parse()
        .unwrap_or_else(|e| panic!("{name}'s default in case/keys.rs: {e}"))
}

/// The whole-number default of the key named `name` (a count or a seed).
pub fn whole<T: std::str::FromStr<Err = std::num::ParseIntError>>(name: &str) -> T {
    leading_number(name)
        .parse()
        .unwrap_or_else(|e| panic!("{name}'s default in case/keys.rs: {e}"))
}

/// The default choice of the key named `name`, as the schema's enum.
pub fn choice<T: serde::de::DeserializeOwned>(name: &str) -> T {
    use serde::de::IntoDeserializer;
    let Choice(text) = find(name).default else {
        panic!("{name}'s default in case/keys.rs is not a choice");
    };
    T::deserialize(IntoDeserializer::<serde::de::value::Error>::into_deserializer(text))
        .unwrap_or_else(|e| panic!("{name}'s default in case/keys.rs: {e}"))
}

/// The default of the flag named `name`.
pub fn flag(name: &str) -> bool {
    let Flag(on) = find(name).default else {
        panic!("{name}'s default in case/keys.rs is not a flag");
    };
    on
}

/// The README's key table, header included, exactly as README.md shows it.
pub fn markdown() -> String {
    let mut table = String::from("| key | default | meaning |\n| --- | --- | --- |\n");
    for row in ROWS {
        writeln!(
            table,
            "| {} | {} | {} |",
            row.key_cell(),
            row.default_cell(),
            row.sentence
        )
        .expect("writing to a String cannot fail");
    }
    table
}

/// Every case key, one row per row of the README's key table, in its order.
pub static ROWS: &[Row] = &[
    row(&[key("name", "", Computed("file stem"))], "name of the output folder"),
    row(
        &[key("domain.length", "m", Number("0.5")).range(
            Always,
            |c| Some(c.domain.length),
            POSITIVE,
            "periodic streamwise length L in m",
        )],
        "periodic streamwise length L, m (a choice, docs/physics.md §1: 1.0 m in the paper cases)",
    ),
    row(
        &[key("domain.width", "m", Number("0.10")).range(
            Always,
            |c| Some(c.domain.width),
            POSITIVE,
            "width W between the side walls in m",
        )],
        "width W between the side walls, m",
    ),
    row(
        &[key("domain.gravity", "m/s²", Number("9.81")).range(
            Always,
            |c| Some(c.domain.gravity),
            within(0.0, 100.0),
            "gravitational acceleration in m/s²",
        )],
        "gravity, m/s², along −y",
    ),
    labelled(
        "`[[classes]] name, diameter, count`",
        &[
            key("classes[].name", "", Required),
            key("classes[].diameter", "m", Required),
            key("classes[].count", "", Required),
        ],
        "a grain class: name, diameter (m), number of grains",
    ),
    row(
        &[key("classes[].density", "kg/m³", Computed("`grains.density`"))],
        "grain density of this class, kg/m³",
    ),
    row(
        &[key("grains.density", "kg/m³", Number("1318")).range(
            Always,
            |c| Some(c.grains.density),
            POSITIVE,
            "grain density σ in kg/m³",
        )],
        "grain density σ, kg/m³",
    ),
    row(
        &[key("grains.youngs_modulus", "Pa", Number("5.0e5")).range(
            Always,
            |c| Some(c.grains.youngs_modulus),
            POSITIVE,
            "Young's modulus E in Pa",
        )],
        "E, Pa (the paper's tuned constant)",
    ),
    row(
        &[key("grains.poisson_ratio", "", Number("0.3")).range(
            Always,
            |c| Some(c.grains.poisson_ratio),
            within(-1.0, 0.5),
            "Poisson's ratio ν",
        )],
        "ν",
    ),
    row(
        &[
            key("grains.mean_diameter", "m", Computed("volume-weighted mean")).range(
                Always,
                |c| c.grains.mean_diameter,
                POSITIVE,
                "mean diameter d_m in m",
            ),
        ],
        "d_m, m (the paper: 10.20 mm)",
    ),
    row(
        &[
            key("grains.reference_diameter", "m", Computed("smallest class's")).range(
                Always,
                |c| c.grains.reference_diameter,
                POSITIVE,
                "the paper's reference diameter d in m",
            ),
        ],
        "the paper's reference diameter d, m (d₁ = 5.15 mm), the unit of `coupling.bottom_offset`",
    ),
    row(
        &[
            key("walls.youngs_modulus", "Pa", Number("5.0e5")).range(
                Always,
                |c| Some(c.walls.youngs_modulus),
                POSITIVE,
                "wall Young's modulus in Pa (inf: rigid)",
            ),
            key("walls.poisson_ratio", "", Number("0.3")).range(
                Always,
                |c| Some(c.walls.poisson_ratio),
                within(-1.0, 0.5),
                "wall Poisson's ratio",
            ),
        ],
        "wall material (`inf` for rigid)",
    ),
    row(
        &[key("fluid.density", "kg/m³", Number("1000")).range(
            Always,
            |c| Some(c.fluid.density),
            NOT_NEGATIVE,
            "fluid density ρ in kg/m³ (0: dry)",
        )],
        "ρ, kg/m³; 0 makes the scene dry",
    ),
    row(
        &[key("fluid.kinematic_viscosity", "m²/s", Number("1.0e-6")).range(
            Always,
            |c| Some(c.fluid.kinematic_viscosity),
            POSITIVE,
            "kinematic viscosity in m²/s",
        )],
        "ν, m²/s",
    ),
    row(
        &[key("fluid.added_mass_coefficient", "", Number("0.5")).range(
            Always,
            |c| Some(c.fluid.added_mass_coefficient),
            within(0.0, 2.0),
            "added-mass coefficient C_M",
        )],
        "C_M of eq. 1",
    ),
    row(
        &[key("fluid.drag", "", Choice("constant"))],
        r#"`"constant"`, `"schiller-naumann"`, `"di-felice"` (hindered by the local fluid fraction), `"richardson-zaki"` (the constant law hindered by α^(3 − 2n)) or `"off"`; the hindered laws run one-way (α = 1) until the two-way column reaches through the bed"#,
    ),
    row(
        &[key("fluid.drag_coefficient", "", Number("0.4")).range(
            Always,
            |c| Some(c.fluid.drag_coefficient),
            within(0.0, 10.0),
            "constant drag coefficient C_D",
        )],
        "C_D of the constant law (a choice, docs/physics.md)",
    ),
    row(
        &[key("fluid.hindrance_exponent", "", Number("2.39")).range(
            Always,
            |c| Some(c.fluid.hindrance_exponent),
            within(1.5, 5.0),
            "Richardson & Zaki's exponent n (2.39–4.65 in their correlation)",
        )],
        r#"Richardson & Zaki's n of `"richardson-zaki"`"#,
    ),
    row(
        &[key("fluid.inertia_force", "", Flag(false))],
        "fluid-acceleration force ρ(1 + C_M)A₃d³ ∂u/∂t (not in eq. 1)",
    ),
    row(
        &[key("contact.law", "", Choice("voigt"))],
        r#"`"voigt"` (the paper) or `"hertz-mindlin"`"#,
    ),
    row(
        &[key("contact.friction", "", Number("0.4")).range(
            Always,
            |c| Some(c.contact.friction),
            within(0.0, 2.0),
            "Coulomb friction coefficient μ",
        )],
        "Coulomb μ (a choice, docs/physics.md)",
    ),
    row(
        &[key("contact.stiffness", "", Choice("paper"))],
        r#"Voigt: `"paper"` (eqs. 13–15 at the reference load), `"own-load"` (at each contact's own load, eq. 12: Hertz's spring; the coupled cases) or `"explicit"`"#,
    ),
    row(
        &[key("contact.damping_ratio", "", Number("1.0")).range(
            Always,
            |c| Some(c.contact.damping_ratio),
            within(0.0, 10.0),
            "damping ratio ζ of eq. 15",
        )],
        "Voigt paper and own-load: ζ of eq. 15",
    ),
    row(
        &[key(
            "contact.reference_load",
            "N",
            Computed("submerged weight of a d_m grain"),
        )
        .range(
            Always,
            |c| c.contact.reference_load,
            POSITIVE,
            "reference load P_n of eq. 13 in N",
        )],
        "Voigt paper: P_n of eq. 13, N",
    ),
    row(
        &[key("contact.clamp_tension", "", Flag(false))],
        "Voigt: forbid a pulling dashpot too",
    ),
    labelled(
        "`contact.kn`, `kt`, `gamma_n`, `gamma_t`",
        &[
            key("contact.kn", "N/m", Required),
            key("contact.kt", "N/m", Required),
            key("contact.gamma_n", "1/s", Required),
            key("contact.gamma_t", "1/s", Required),
        ],
        "Voigt explicit: N/m and 1/s (damping γ m_eff v)",
    ),
    row(
        &[key("contact.restitution", "", Number("0.5")).range(
            Always,
            |c| Some(c.contact.restitution),
            FRACTION,
            "coefficient of restitution",
        )],
        "Hertz–Mindlin: coefficient of restitution",
    ),
    row(
        &[key("time.dt", "s", Computed("largest allowed")).range(
            Always,
            |c| c.time.dt,
            above_to(0.0, 1.0),
            "time step in s",
        )],
        "time step, s; checked against the stable step",
    ),
    row(
        &[key("time.velocity_prediction", "", Number("0.5")).range(
            Always,
            |c| Some(c.time.velocity_prediction),
            within(0.5, 1.0),
            "velocity prediction λ of the dashpot",
        )],
        "λ of the velocity the dashpots and drag see, in [0.5, 1]",
    ),
    row(
        &[key("stability.safety_factor", "", Number("0.3")).range(
            Always,
            |c| Some(c.stability.safety_factor),
            FRACTION,
            "fraction of the stable step",
        )],
        "fraction of the single-contact stable step a run may use",
    ),
    row(
        &[key("stability.max_overlap_fraction", "", Number("0.25")).range(
            Always,
            |c| Some(c.stability.max_overlap_fraction),
            above_to(0.0, 0.9),
            "largest overlap over the smaller diameter",
        )],
        "stop when an overlap exceeds this fraction of the smaller diameter",
    ),
    row(
        &[key("neighbour.skin", "m", Computed("0.2 × smallest diameter")).range(
            Always,
            |c| c.neighbour.skin,
            positive_to("domain.length / 4", |c| c.domain.length / 4.0),
            "Verlet skin in m",
        )],
        "Verlet skin, m",
    ),
    row(
        &[key("bed.seed", "", Number("1"))],
        "seed of the class shuffle and the jitter",
    ),
    row(
        &[
            key("bed.gap", "d", Number("0.05")).range(
                Always,
                |c| Some(c.bed.gap),
                within(0.0, 2.0),
                "clearance between grains at the nodes, fraction of d",
            ),
            key("bed.jitter", "", Number("1.0")).range(
                Always,
                |c| Some(c.bed.jitter),
                within(0.0, 1.0),
                "random offset, fraction of the free space",
            ),
        ],
        "clearance at the grid nodes (fraction of d); random offset (fraction of the free space)",
    ),
    row(
        &[key("bed.settle_rms_speed", "m/s", Number("1e-3")).range(
            Always,
            |c| Some(c.bed.settle_rms_speed),
            POSITIVE,
            "settled when the rms speed is below this, m/s",
        )],
        "settled when the rms translational grain speed is below this, m/s (spin is left out: nothing damps a grain spinning in place)",
    ),
    row(
        &[key("bed.settle_max_time", "s", Number("20")).range(
            Always,
            |c| Some(c.bed.settle_max_time),
            POSITIVE,
            "settling time limit in s",
        )],
        "settling time limit, s",
    ),
    row(
        &[key("bed.settle_check_interval", "s", Number("0.02")).range(
            Always,
            |c| Some(c.bed.settle_check_interval),
            POSITIVE,
            "interval of the settling test in s",
        )],
        "how often the criterion is tested, s",
    ),
    row(
        &[key("bed.settle_damping", "1/s", Number("0")).range(
            Always,
            |c| Some(c.bed.settle_damping),
            NOT_NEGATIVE,
            "background damping during settling, 1/s",
        )],
        "background damping during settling only, 1/s (a packing aid for dry beds)",
    ),
    row(
        &[
            key("shaking.amplitude", "m/s²", Unset).range(
                Always,
                |c| c.shaking.as_ref().map(|s| s.amplitude),
                FINITE,
                "shaking acceleration in m/s²",
            ),
            key("shaking.period", "s", Unset).range(
                Always,
                |c| c.shaking.as_ref().map(|s| s.period),
                POSITIVE,
                "shaking period in s",
            ),
            key("shaking.depth", "m", Unset).range(
                Always,
                |c| c.shaking.as_ref().map(|s| s.depth),
                POSITIVE,
                "shaken layer thickness in m",
            ),
        ],
        "horizontal body force A sin(2πt/T) on the top `depth` of the bed (benchmark)",
    ),
    row(
        &[key("numerics.precision", "", Choice("double"))],
        r#"the pair kernel's contact law in `"double"` precision or `"mixed"`: the pair's geometry and law in single precision from the separation on, positions, velocities, springs and sums in double (docs/physics.md, "Mixed precision")"#,
    ),
    row(
        &[
            key("engine.kind", "", Choice("builtin")),
            key("engine.processes", "", Unset).range(
                Always,
                |c| c.engine.processes.map(|p| p as f64),
                POSITIVE,
                "number of LAMMPS processes",
            ),
        ],
        r#"the DEM engine of a coupled run: `"builtin"` (this program's, threads in one process) or `"lammps"` (LAMMPS's GRANULAR package over MPI in `processes` processes, default the Slurm allocation's tasks or 1; one-way; installed by scripts/install-lammps.sh; docs/physics.md, "The LAMMPS engine")"#,
    ),
    row(
        &[
            key("sleep.speed", "m/s", Number("1e-3")).range(
                Coupled,
                |c| c.sleep.as_ref().map(|s| s.speed),
                POSITIVE,
                "speed below which a grain is quiet, m/s",
            ),
            key("sleep.window", "s", Number("0.1")).range(
                Coupled,
                |c| c.sleep.as_ref().map(|s| s.window),
                POSITIVE,
                "time a grain and its contacts stay quiet before it sleeps, s",
            ),
            key("sleep.depth", "d_m", Number("1")).range(
                Coupled,
                |c| c.sleep.as_ref().map(|s| s.depth),
                NOT_NEGATIVE,
                "depth below the bed surface where grains may sleep, in d_m",
            ),
        ],
        r#"with a `[sleep]` section (absent: off), sleeping grains in a coupled run: a grain quiet (\|v\| and \|ω\| r below `speed`, m/s) for `window` (s) with the grains it touches, its top more than `depth` d_m below the settled bed surface, stops being integrated and its contacts with sleepers keep their forces, until the flow or a moving grain reaches it (docs/physics.md, "Sleeping grains")"#,
    ),
    row(
        &[
            key("bench.settled_steps", "", Number("20000")),
            key("bench.shaken_steps", "", Number("20000")),
        ],
        "benchmark lengths",
    ),
    row(
        &[
            key("flow.u_max", "m/s", Number("0.85")).range(
                Flow,
                |c| c.flow.as_ref().map(|f| f.u_max),
                NOT_NEGATIVE,
                "free-stream velocity amplitude in m/s",
            ),
            key("flow.period", "s", Number("5.0")).range(
                Flow,
                |c| c.flow.as_ref().map(|f| f.period),
                POSITIVE,
                "period of the oscillation in s",
            ),
        ],
        "free stream U∞ = U_max sin(2πt/T), m/s and s; U_max = 0 for a steady current alone",
    ),
    row(
        &[key("flow.shape", "", Choice("sine"))],
        "the free stream's shape: `\"sine\"` (the paper's), `\"skewed\"` (Abreu et al. 2010: U∞ = U_max f [sin θ + r sin φ/(1 + f)]/[1 − r cos(θ + φ)], f = √(1 − r²), (U_max − U_min)/2 = U_max) `\"stokes2\"` (U_max sin ωt − U₂ cos 2ωt) or `\"series\"` (a record, `flow.series`); docs/physics.md §5",
    ),
    row(
        &[
            key("flow.nonlinearity", "", Number("0.0")).range(
                Flow,
                |c| c.flow.as_ref().map(|f| f.nonlinearity),
                within(0.0, 0.9),
                "the skewed wave's non-linearity r",
            ),
            key("flow.skew_phase", "°", Number("0.0")).range(
                Flow,
                |c| c.flow.as_ref().map(|f| f.skew_phase),
                within(-90.0, 0.0),
                "the skewed wave's phase φ in degrees",
            ),
        ],
        "`\"skewed\"`: r (0 the sine) and φ in degrees (−90 velocity-skewed: high crests, shallow troughs; 0 acceleration-skewed: steep fronts)",
    ),
    row(
        &[key("flow.second_harmonic", "m/s", Number("0.0")).range(
            Flow,
            |c| c.flow.as_ref().map(|f| f.second_harmonic),
            NOT_NEGATIVE,
            "the Stokes wave's second harmonic in m/s",
        )],
        "`\"stokes2\"`: the second harmonic's amplitude U₂, m/s, at most U_max/4 (crest U_max + U₂, trough U_max − U₂)",
    ),
    row(
        &[key("flow.mean_flow", "", Choice("free"))],
        "the mean flow under a wave: `\"free\"` (the wave's dU∞/dt and a current's own gradient only; a skewed wave's mean bed stress drives a growing offshore mean flow) or `\"held\"` (a mean gradient found period by period before the run holds each period's mean of the depth-mean velocity at `flow.current`: a U-tube tunnel's net flow); one-way; docs/physics.md §5",
    ),
    row(
        &[
            key("flow.series", "", Unset),
            key("flow.series_repeat", "", Choice("periodic")),
        ],
        "`\"series\"`: the CSV file of the free stream (time s, u m/s; a header line and `#` lines skipped), relative to the case file, and `\"periodic\"` (its rows one period, the last closing it) or `\"once\"`; it starts at rest, a periodic one has no mean (give that as `flow.current`); `flow.u_max` and `flow.period` are the record's (cases/series-example.csv)",
    ),
    row(
        &[key("flow.current", "m/s", Number("0.0")).range(
            Flow,
            |c| c.flow.as_ref().map(|f| f.current),
            within(-10.0, 10.0),
            "steady current in m/s",
        )],
        "a steady current, m/s: the column's depth-mean velocity held by its own mean pressure gradient (a channel of half-height `flow.height`), coupled one-way; alone (`flow.u_max = 0`, cases/uniform-dm-steady.toml) with the built-in column; under a wave (cases/wave-current.toml) grown alone first (`flow.spin_up`), its gradient then kept",
    ),
    row(
        &[key("flow.spin_up", "s", Number("0.0")).range(
            Flow,
            |c| c.flow.as_ref().map(|f| f.spin_up),
            within(0.0, 1000.0),
            "seconds the column runs alone",
        )],
        "seconds the one-way column runs alone before the grains start, its clock then set to zero: a current's boundary layer grown first (with a current only; needed under a wave)",
    ),
    row(
        &[
            key("flow.periods", "", Number("5")),
            key("flow.steps_per_period", "", Number("2000")),
            key("flow.outputs_per_period", "", Number("8")),
        ],
        "length, time step and profile outputs of a column run",
    ),
    row(
        &[key("flow.closure", "", Choice("k-epsilon"))],
        r#"`"k-epsilon"` (standard constants) or `"laminar"`"#,
    ),
    row(
        &[
            key("flow.wall", "", Choice("rough")),
            key("flow.roughness", "m", Computed("d_m")).range(
                Flow,
                |c| c.flow.as_ref().and_then(|f| f.roughness),
                positive_to("flow.height", flow_height),
                "equivalent roughness k_s in m",
            ),
        ],
        r#"bed for the wall functions: rough with k_s (default the mean diameter) or `"smooth"`"#,
    ),
    row(
        &[key("flow.height", "m", Number("0.10")).range(
            Flow,
            |c| c.flow.as_ref().map(|f| f.height),
            POSITIVE,
            "column height in m",
        )],
        "column height, m (a choice, docs/physics.md)",
    ),
    row(
        &[
            key("flow.first_cell", "m", Computed("k_s (rough) or height/100")).range(
                Flow,
                |c| c.flow.as_ref().and_then(|f| f.first_cell),
                positive_to("flow.height", flow_height),
                "thickness of the cell at the bed in m",
            ),
            key("flow.grading", "", Number("1.05")).range(
                Flow,
                |c| c.flow.as_ref().map(|f| f.grading),
                within(1.0, 2.0),
                "growth ratio of the cells",
            ),
        ],
        "the cell at the bed (wall functions need its centre in the log layer) and the growth ratio",
    ),
    row(
        &[key("flow.cells", "", Unset)],
        "a number of cells instead of `first_cell`: `cells` cells growing by `grading` over the height",
    ),
    row(
        &[key("flow.roughness_constant", "", Computed("E/30 ≈ 0.327")).range(
            Flow,
            |c| c.flow.as_ref().map(|f| f.roughness_constant),
            above_to(0.0, 10.0),
            "roughness constant C_s of the rough wall function",
        )],
        "C_s of the rough wall function (OpenFOAM's `nutkRoughWallFunction`): fully rough law u/u* = ln(E y/(C_s k_s))/κ; E/30 gives Nikuradse's z₀ = k_s/30, a choice, docs/physics.md (OpenFOAM's tutorials use 0.5)",
    ),
    row(
        &[
            key("crosscheck.velocity_tolerance", "", Number("0.02")).range(
                Flow,
                |c| Some(c.crosscheck.velocity_tolerance),
                FRACTION,
                "fraction of U_max",
            ),
            key("crosscheck.friction_factor_tolerance", "", Number("0.05")).range(
                Flow,
                |c| Some(c.crosscheck.friction_factor_tolerance),
                FRACTION,
                "relative difference of f_w",
            ),
        ],
        r#"`validate fluid` fails beyond max \|Δu\|/U_max and \|f_w ratio − 1\|"#,
    ),
    row(
        &[
            key("crosscheck.phase_lead_tolerance", "°", Number("2°")).range(
                Flow,
                |c| Some(c.crosscheck.phase_lead_tolerance),
                above_to(0.0, 180.0),
                "degrees",
            ),
            key("crosscheck.k_tolerance", "", Number("0.05")).range(
                Flow,
                |c| Some(c.crosscheck.k_tolerance),
                FRACTION,
                "fraction of the largest k",
            ),
        ],
        r#"and beyond these (phase lead of τ_b in degrees; max \|Δk\|/max k)"#,
    ),
    row(
        &[key("crosscheck.phases", "", Number("8"))],
        "phases of the last period compared (must divide `flow.steps_per_period`)",
    ),
    row(
        &[key("crosscheck.timeout", "s", Number("900")).range(
            Flow,
            |c| Some(c.crosscheck.timeout),
            POSITIVE,
            "seconds per OpenFOAM utility",
        )],
        "time limit of each OpenFOAM utility, s",
    ),
    row(
        &[
            key("crosscheck.bulk_velocity", "m/s", Computed("U_max")).range(
                Flow,
                |c| c.crosscheck.bulk_velocity,
                above_to(0.0, 100.0),
                "bulk velocity in m/s",
            ),
            key("crosscheck.steady_iterations", "", Number("3000")),
        ],
        "the steady channel of `--steady`",
    ),
    row(
        &[key("crosscheck.measurements", "", Unset)],
        "folder with Jensen et al.'s test 10 (P10MEANU.DAT, TAUMEAN.DAT), relative to the case file",
    ),
    row(
        &[key("post.wall_layer", "d₃", Number("1")).range(
            Flow,
            |c| Some(c.post.wall_layer),
            POSITIVE,
            "wall layer width in d₃",
        )],
        "`sheetflow post`: width of the wall layer next to each side wall, in d₃",
    ),
    row(
        &[key("post.central_half_width", "m", Number("0.0075")).range(
            Flow,
            |c| Some(c.post.central_half_width),
            POSITIVE,
            "half width of the central region, m",
        )],
        "half width of the central region about z = W/2, m",
    ),
    row(
        &[key("post.bin", "d", Number("0.5")).range(Flow, |c| Some(c.post.bin), POSITIVE, "height bin in d")],
        "thickness of the height bins and layers of Figs. 9–12, in d",
    ),
    row(
        &[key("post.top_layers", "d", Number("1")).range(
            Flow,
            |c| Some(c.post.top_layers),
            POSITIVE,
            "depth of the top layers in d",
        )],
        "depth of the top layers below a snapshot's bed surface, in d",
    ),
    row(
        &[key("post.phase_window", "°", Number("1")).range(
            Flow,
            |c| Some(c.post.phase_window),
            above_to(0.0, 45.0),
            "phase window, degrees either side",
        )],
        "phase window of the phase averages, degrees either side",
    ),
    row(
        &[key("post.onset_speed", "√((s − 1) g d_k)", Number("0.1")).range(
            Flow,
            |c| Some(c.post.onset_speed),
            POSITIVE,
            "onset speed in √((s − 1) g d_k)",
        )],
        "top-layer speed at the onset of motion (Fig. 6), in √((s − 1) g d_k)",
    ),
    row(
        &[key("post.hiding_factor", "", Number("1.5")).range(
            Flow,
            |c| Some(c.post.hiding_factor),
            POSITIVE,
            "factor off Egiazaroff's curve",
        )],
        "factor off Egiazaroff's curve that still follows it",
    ),
    row(
        &[key("post.calibration_factor", "", Number("2.0")).range(
            Flow,
            |c| Some(c.post.calibration_factor),
            above_to(1.0, 100.0),
            "factor off the transport formula",
        )],
        "factor off the transport formula within which a uniform bed matches the paper's calibration (Madsen & Grant oscillatory; Meyer-Peter & Müller, Einstein–Brown, Ashida & Michiue steady)",
    ),
    row(
        &[key("post.shields_tolerance", "", Number("0.1")).range(
            Flow,
            |c| Some(c.post.shields_tolerance),
            above_to(0.0, 1.0),
            "fraction off Tanaka & Thu's Shields number",
        )],
        "fraction off Tanaka & Thu's Shields number within which the run's own Ψ of d_m matches the paper's",
    ),
    labelled(
        "`[coupling] mode`",
        &[key("coupling.mode", "", Choice("one-way"))],
        r#"`"one-way"` (the paper) or `"two-way"` (drag and solid volume act on the fluid); a case with `[[classes]]` and `[flow]` is a coupled run"#,
    ),
    row(
        &[
            key("coupling.fluid", "", Choice("builtin")),
            key("coupling.transport", "", Choice("socket")),
        ],
        r#"the fluid: the built-in column or `"openfoam"`; OpenFOAM's transport: `"socket"` (one running pimpleFoam) or `"file"` (one call per exchange)"#,
    ),
    row(
        &[
            key(
                "coupling.exchange_interval",
                "s",
                Computed("nearest whole number of DEM steps to T/2000"),
            )
            .range(Coupled, |c| c.coupling.exchange_interval, POSITIVE, "seconds"),
            key("coupling.fluid_steps", "", Number("1")),
        ],
        "time between exchanges (a whole number of DEM steps, at most T/20) and fluid steps per exchange",
    ),
    row(
        &[key("coupling.periods", "T", Number("2")).range(
            Coupled,
            |c| Some(c.coupling.periods),
            above_to(0.0, 1e4),
            "length of the run in periods T",
        )],
        "length of the run in periods",
    ),
    row(
        &[
            key("coupling.output_interval", "s", Computed("T/8")).range(
                Coupled,
                |c| c.coupling.output_interval,
                POSITIVE,
                "seconds",
            ),
            key("coupling.series_interval", "s", Computed("T/100")).range(
                Coupled,
                |c| c.coupling.series_interval,
                POSITIVE,
                "seconds",
            ),
            key("coupling.checkpoint_interval", "s", Computed("T/4")).range(
                Coupled,
                |c| c.coupling.checkpoint_interval,
                POSITIVE,
                "seconds",
            ),
        ],
        "snapshots and profiles, statistics, checkpoints (rounded to whole exchanges)",
    ),
    row(
        &[
            key("coupling.fluctuation", "", Flag(true)),
            key("coupling.seed", "", Number("1")),
        ],
        "the paper's Monte Carlo fluctuation √(2k/3) per component, one draw per grain and eddy, counter-based per (grain, eddy number)",
    ),
    row(
        &[key("coupling.eddy_lifetime", "k/ε", Number("0.3")).range(
            Coupled,
            |c| Some(c.coupling.eddy_lifetime),
            above_to(0.0, 100.0),
            "the fluctuation's eddy lifetime in units of k/ε",
        )],
        "how long a grain keeps one draw, in units of k/ε at its height (twice the random-walk models' Lagrangian time 0.15 k/ε; docs/physics.md §5)",
    ),
    row(
        &[
            key("coupling.surface_patch", "d_m", Number("1.0 (in d_m)")).range(
                Coupled,
                |c| Some(c.coupling.surface_patch),
                above_to(0.0, 20.0),
                "side of the surface patches in d_m",
            ),
            key("coupling.bottom_offset", "d", Number("0.25 (in d)")).range(
                Coupled,
                |c| Some(c.coupling.bottom_offset),
                within(-10.0, 10.0),
                "in the reference diameter d",
            ),
        ],
        "the column's first grid point: `bottom_offset` × d below the bed surface, the mean centre of the highest grain of each `surface_patch` × d_m square of the bed's plan (the paper: d/4 below the surface grains; docs/physics.md §5)",
    ),
    row(
        &[key("coupling.anchor", "", Choice("wall"))],
        r#"which point of the one-way column is the paper's first grid point, placed `bottom_offset` × d below the bed surface: `"wall"` (the flow region's bottom, the wall function's wall; the log layer u_P ln(y/z₀)/ln(y_P/z₀), k_P and ε_P y_P/y from the first centre down to z₀ = C_s k_s/E, a rough k–ε wall only) or `"first-centre"` (its first cell centre, still fluid below it; the reading before this version); docs/physics.md §5 says why the default"#,
    ),
    row(
        &[key("coupling.fluid_fraction_floor", "", Number("0.2")).range(
            Coupled,
            |c| Some(c.coupling.fluid_fraction_floor),
            FRACTION,
            "smallest fluid fraction",
        )],
        "the smallest fluid fraction a two-way run hands the column",
    ),
    row(
        &[key("coupling.bed_cell", "d", Number("1.0 (in d)")).range(
            Coupled,
            |c| Some(c.coupling.bed_cell),
            within(0.05, 5.0),
            "cell thickness in the bed, in the reference diameter d",
        )],
        "two-way: the column reaches through the bed to the bed wall in cells this thick up to d_m above the surface (docs/physics.md §8)",
    ),
    row(
        &[key("coupling.kernel", "", Choice("centre"))],
        r#"two-way: a grain exchanges with the cell of its centre (`"centre"`), or with each cell by its volume in it (`"volume"`), both ways; the fluid fraction comes from the volume either way (docs/physics.md §8)"#,
    ),
    row(
        &[key("coupling.return_flow", "", Flag(true))],
        "two-way: the fluid's vertical return flow (no net volume through any horizontal plane) and the pressure gradient that carries the grains' vertical drag: what makes a suspension settle hindered (docs/physics.md §8)",
    ),
    row(
        &[
            key("coupling.bed_mixing", "", Choice("damped")),
            key("coupling.packed_fluid_fraction", "", Number("0.4")).range(
                Coupled,
                |c| Some(c.coupling.packed_fluid_fraction),
                FRACTION,
                "fluid fraction of the packed bed",
            ),
        ],
        r#"two-way: k–ε inside the bed, with the eddy viscosity damped to zero as α falls to `packed_fluid_fraction` (`"damped"`) or as k–ε computes it (`"free"`); both keep α in the k and ε equations"#,
    ),
    row(
        &[key("coupling.drag_turbulence", "", Choice("damped"))],
        r#"two-way: the grains' drag as a sink of k and ε (the two-phase k–ε of sheet-flow models, with how far the grains follow the eddies) or `"ignored"` (on the mean flow only); docs/physics.md §8"#,
    ),
    row(
        &[key("coupling.stratification", "", Choice("damped"))],
        r#"two-way: the buoyancy flux of the grains' turbulent suspension as a sink of k and ε where the grains thin out upwards (the two-phase k–ε of sheet-flow models) or `"ignored"`; docs/physics.md §8"#,
    ),
    row(
        &[key("coupling.timeout", "s", Number("120"))],
        "seconds OpenFOAM may take for one exchange before the run stops",
    ),
];

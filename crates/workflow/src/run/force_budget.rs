//! The force budget of a coupled run as it is stored and reported: per class, the mean
//! magnitude of each force term (see [`dem::Term`]), its ratio to the class's buoyant weight,
//! and whether the case has the term switched on, so that a user sees which terms the scene
//! needs (and which it would gain from switching one on).

use dem::{ClassBudget, ForceBudget, Term};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The sums of a budget as a checkpoint keeps them (so that a resumed run reports the same
/// budget as one that ran straight through).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct StoredBudget {
    samples: u64,
    active: Vec<bool>,
    counts: Vec<u64>,
    sums: Vec<Vec<f64>>,
}

impl From<&ForceBudget> for StoredBudget {
    fn from(b: &ForceBudget) -> Self {
        StoredBudget {
            samples: b.samples,
            active: b.active.to_vec(),
            counts: b.classes.iter().map(|c| c.count).collect(),
            sums: b.classes.iter().map(|c| c.sum.to_vec()).collect(),
        }
    }
}

impl StoredBudget {
    /// The budget back, or an error naming what does not fit.
    pub fn restore(&self) -> Result<ForceBudget, String> {
        let terms = Term::ALL.len();
        if self.active.len() != terms
            || self.sums.iter().any(|s| s.len() != terms)
            || self.sums.len() != self.counts.len()
        {
            return Err(format!("the stored force budget does not have {terms} terms per class"));
        }
        let mut active = [false; 9];
        active.copy_from_slice(&self.active);
        Ok(ForceBudget {
            classes: self
                .counts
                .iter()
                .zip(&self.sums)
                .map(|(&count, s)| {
                    let mut sum = [0.0; 9];
                    sum.copy_from_slice(s);
                    ClassBudget { count, sum }
                })
                .collect(),
            active,
            samples: self.samples,
        })
    }
}

/// One term of one class in the summary.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TermRow {
    /// The term's name.
    pub term: String,
    /// Mean magnitude per grain, N (N·m for the torque).
    pub mean: f64,
    /// Its unit.
    pub unit: String,
    /// The mean over the class's mean buoyant weight (for forces), or over the buoyant weight
    /// times the radius (for the torque).
    pub of_weight: f64,
    /// Whether the term acts in the run (false: estimated only; switching it on would add it).
    pub active: bool,
}

/// The budget of one class in the summary.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ClassRow {
    /// The class.
    pub class: String,
    /// Grain-samples averaged over.
    pub grain_samples: u64,
    /// Per term.
    pub terms: Vec<TermRow>,
}

/// The summary's budget: one row per class, `radii` the classes' radii (m) that scale the
/// torque.
pub fn table(budget: &ForceBudget, names: &[String], radii: &[f64]) -> Vec<ClassRow> {
    names
        .iter()
        .enumerate()
        .filter(|(c, _)| *c < budget.classes.len())
        .map(|(c, name)| {
            let weight = budget.mean(c, Term::BuoyantWeight);
            ClassRow {
                class: name.clone(),
                grain_samples: budget.classes[c].count,
                terms: Term::ALL
                    .iter()
                    .map(|&t| {
                        let scale = if t == Term::ContactTorque {
                            weight * radii[c]
                        } else {
                            weight
                        };
                        TermRow {
                            term: t.name().into(),
                            mean: budget.mean(c, t),
                            unit: t.unit().into(),
                            of_weight: budget.mean(c, t) / scale.max(f64::MIN_POSITIVE),
                            active: budget.is_active(t),
                        }
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The budget as a text table: one line per term, one column per class, each entry the mean
/// over the buoyant weight; terms the case has off are marked "(off)".
pub fn text(rows: &[ClassRow]) -> String {
    let mut s = format!("{:<28}", "force budget (÷ buoyant weight)");
    for r in rows {
        let _ = write!(s, " {:>10}", r.class);
    }
    s.push('\n');
    let Some(first) = rows.first() else {
        return s;
    };
    for (i, t) in first.terms.iter().enumerate() {
        let label = if t.active {
            t.term.clone()
        } else {
            format!("{} (off)", t.term)
        };
        let _ = write!(s, "  {label:<26}");
        for r in rows {
            let _ = write!(s, " {:>10.3e}", r.terms[i].of_weight);
        }
        s.push('\n');
    }
    s
}

//! How the report's rows are judged: each of the paper's observations is a set of stated
//! inequalities computed per member ([`Test`]), judged over the members ([`Rule`]) into an
//! [`Observation`] of one of three [`Group`]s. Each row's function lives with the figure it
//! judges and takes what that figure measured; [`super::observe`] lists them.

use super::load::Run;
use super::stats::mean_se;

/// The report's groups of rows (docs/physics.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// The paper's claims: sorting, velocities, densities, transport.
    Claims,
    /// The calibration: transport against the formulas the paper's tuning stands on, and the
    /// flow's Shields number against Tanaka & Thu's.
    Calibration,
    /// Sanity bounds: they bound the scene and the numerics and are no evidence of sorting.
    Sanity,
}

impl Group {
    /// The heading of the group's table in report.md.
    pub fn title(self) -> &'static str {
        match self {
            Group::Claims => "The paper's claims",
            Group::Calibration => "The calibration",
            Group::Sanity => "Sanity bounds",
        }
    }
}

/// One of the paper's observations against the run or the ensemble.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Which group of the report it belongs to.
    pub group: Group,
    /// What the paper observes.
    pub paper: String,
    /// What the run shows, with its numbers (mean ± standard error over an ensemble).
    pub shown: String,
    /// Whether the run matches the paper's statement.
    pub matches: bool,
    /// The chart that shows it, relative to the post folder.
    pub chart: &'static str,
}

/// How a stated inequality is judged over the members.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Rule {
    /// The members' mean is positive by more than two standard errors (with one member, the
    /// value is positive).
    Mean,
    /// Every member's value is positive (a bound, like the excursion check).
    Every,
}

/// One stated inequality of an observation: `values` (one per member) must be positive.
#[derive(Clone, Debug)]
pub(super) struct Test {
    /// The inequality's value in each member.
    pub(super) values: Vec<f64>,
    /// How it is judged over the members.
    pub(super) rule: Rule,
}

impl Test {
    /// The inequality `values` > 0, judged on the members' mean ([`Rule::Mean`]).
    pub(super) fn mean(values: Vec<f64>) -> Self {
        Test {
            values,
            rule: Rule::Mean,
        }
    }

    /// Whether the inequality holds by its rule.
    pub(super) fn holds(&self) -> bool {
        let finite: Vec<f64> = self.values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            return false;
        }
        match self.rule {
            Rule::Every => finite.iter().all(|&v| v > 0.0),
            Rule::Mean => {
                let (m, se) = mean_se(&finite);
                if se.is_finite() {
                    m > 2.0 * se
                } else {
                    m > 0.0
                }
            }
        }
    }
}

/// An observation from its tests: it matches when every test holds.
pub(super) fn judged(group: Group, paper: &str, shown: String, tests: &[Test], chart: &'static str) -> Observation {
    Observation {
        group,
        paper: paper.into(),
        shown,
        matches: tests.iter().all(Test::holds),
        chart,
    }
}

/// The members a claim is judged over, and what every claim asks of them.
pub(super) struct Runs<'a>(pub(super) &'a [Run]);

impl Runs<'_> {
    /// The class names, and the smallest and largest class.
    pub(super) fn classes(&self) -> (&[String], usize, usize) {
        let names = &self.0[0].names;
        (names, 0, names.len() - 1)
    }

    /// `f` of each member.
    pub(super) fn every(&self, f: &dyn Fn(usize) -> f64) -> Vec<f64> {
        (0..self.0.len()).map(f).collect()
    }

    /// Whether every member ran into the fully developed stage (t/T ≥ 1.5).
    pub(super) fn developed(&self) -> bool {
        self.0.iter().all(|r| r.reached() > 1.5)
    }
}

#[cfg(test)]
mod tests {
    //! The verdict rule on members whose mean and standard error are known; each case lies far
    //! from its threshold (a factor 1.5 or more), so no tolerance is at stake.

    use super::*;

    /// The verdict rule can fail: members that scatter about zero do not show the stated
    /// sign, members that agree do, one member is judged by its sign, and a bound must hold
    /// in every member.
    #[test]
    fn an_observation_holds_only_beyond_two_standard_errors() {
        assert!(!Test::mean(vec![0.1, -0.1, 0.05, -0.04]).holds());
        assert!(Test::mean(vec![1.0, 1.1, 0.9, 1.0]).holds());
        assert!(
            !Test::mean(vec![0.3, 0.01, 0.02, 0.01]).holds(),
            "mean 0.085, 2 SE 0.143"
        );
        assert!(Test::mean(vec![0.2]).holds() && !Test::mean(vec![-0.2]).holds());
        assert!(!Test::mean(vec![f64::NAN]).holds());
        let bound = |values| Test {
            values,
            rule: Rule::Every,
        };
        assert!(bound(vec![0.1, 0.2]).holds() && !bound(vec![0.5, -0.01]).holds());
    }
}

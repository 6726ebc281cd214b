//! The range checker of the numeric case keys: each key's range is declared with the key in
//! [`super::keys::ROWS`]; this module says what a range is and how one is checked, for
//! [`Case::validate`].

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

/// A lower bound, an upper bound and whether the lower bound itself is excluded.
pub type Bounds = (Option<f64>, Upper, bool);

/// One key's range: lo < value (or lo ≤ value where not `strict`) and value ≤ the upper bound.
#[derive(Clone, Copy, Debug)]
pub struct Range {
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
    /// What the value means, with its unit, as a refusal names it.
    pub meaning: &'static str,
}

impl Range {
    /// A range of the key read by `get`, applying in `scope`, refused with `meaning`.
    pub const fn new(
        scope: Scope,
        get: fn(&Case) -> Option<f64>,
        (lo, hi, strict): Bounds,
        meaning: &'static str,
    ) -> Self {
        Range {
            scope,
            get,
            lo,
            hi,
            strict,
            meaning,
        }
    }

    /// Checks the value of the key named `key` in `case`, if it has one.
    pub fn check(&self, key: &str, case: &Case) -> Result<(), CaseError> {
        let Some(value) = (self.get)(case) else {
            return Ok(());
        };
        let (hi, of) = match self.hi {
            Upper::Open => (None, None),
            Upper::At(h) => (Some(h), None),
            Upper::Of(name, of) => (Some(of(case)), Some(name)),
        };
        super::check(key, value, self.lo, hi, self.strict, self.meaning).map_err(|e| match (e, of) {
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

/// Positive: 0 < value.
pub const POSITIVE: Bounds = (Some(0.0), Upper::Open, true);
/// Not negative: 0 ≤ value.
pub const NOT_NEGATIVE: Bounds = (Some(0.0), Upper::Open, false);
/// A fraction: 0 < value ≤ 1.
pub const FRACTION: Bounds = (Some(0.0), Upper::At(1.0), true);
/// Any finite number.
pub const FINITE: Bounds = (None, Upper::Open, false);

/// lo ≤ value ≤ hi.
pub const fn within(lo: f64, hi: f64) -> Bounds {
    (Some(lo), Upper::At(hi), false)
}

/// lo < value ≤ hi.
pub const fn above_to(lo: f64, hi: f64) -> Bounds {
    (Some(lo), Upper::At(hi), true)
}

/// 0 < value ≤ the case's value named `name`.
pub const fn positive_to(name: &'static str, of: fn(&Case) -> f64) -> Bounds {
    (Some(0.0), Upper::Of(name, of), true)
}

/// The column height of a case with a `[flow]` (the table reads it only there).
pub fn flow_height(case: &Case) -> f64 {
    case.flow.as_ref().map_or(f64::INFINITY, |f| f.height)
}

#[cfg(test)]
mod tests {
    //! Refusals of ranges bounded by another key: the refusal names that key, and the key is
    //! checked first, so an out-of-range bound is refused as itself rather than as a range that
    //! no value can meet. Exact messages: a refusal is text a user reads.

    use super::*;

    /// A coupled case with every optional key at its default.
    fn defaults() -> Case {
        Case::parse(
            "[domain]\nlength = 0.5\n[[classes]]\nname = \"a\"\ndiameter = 5e-3\ncount = 10\n[grains]\nmean_diameter = 5e-3\n\
             [flow]\nu_max = 0.85\nperiod = 5.0\n[coupling]\n",
        )
        .unwrap()
    }

    /// A bound that is another key's value names that key in the refusal.
    #[test]
    fn a_bound_given_by_another_key_is_named_in_the_refusal() {
        let mut case = defaults();
        case.flow.as_mut().unwrap().roughness = Some(1.0);
        let e = case.validate().unwrap_err().to_string();
        assert!(e.contains("flow.roughness = 1") && e.contains("(flow.height)"), "{e}");
    }

    /// The README's table lists `flow.roughness` before `flow.height`; a bad height is still
    /// refused as the height.
    #[test]
    fn a_bounding_key_is_checked_before_the_key_it_bounds() {
        let mut case = defaults();
        let flow = case.flow.as_mut().unwrap();
        flow.roughness = Some(0.01);
        flow.height = -1.0;
        let e = case.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "flow.height = -1 is out of range: allowed flow.height > 0 (column height in m)"
        );
    }
}

//! The shapes of Fig. 9's phase-averaged velocity profiles that the paper describes in words
//! (§4.3): how high a class's profile reaches, whether a profile is "upward convex" or has an
//! inflection point, whether the classes "move almost in the same velocity range", and how
//! deep the moving layer reaches (§4.2). Each is a pure function of a profile: a list of
//! (y/d, mean u m/s, samples) points in ascending height, one list per class.
//!
//! "Upward convex" is read as the paper draws its profiles, height up and velocity across:
//! the curve bulges upward, so between any two heights it lies above its chord in y, that is
//! u(y) lies below its chord in u (u convex in y, the velocity rising faster towards the top
//! of the sheet). The chord gap measures it: the mean over the interior points of
//! (chord − u)/(u_top − u_bottom), positive for an upward-convex profile, negative for a
//! profile bulging the other way, near zero for a straight one.

/// A class's profile: (y/d, mean u m/s, samples) in ascending height.
pub type Points = [(f64, f64, usize)];

/// The profile of all classes together: in each height bin any class has, the sample-
/// weighted mean u and the samples summed.
pub fn pooled(profile: &[Vec<(f64, f64, usize)>]) -> Vec<(f64, f64, usize)> {
    let mut bins: Vec<(f64, f64, usize)> = Vec::new();
    for &(y, u, n) in profile.iter().flatten() {
        match bins.iter_mut().find(|b| (b.0 - y).abs() < 1e-9) {
            Some(b) => {
                b.1 += u * n as f64;
                b.2 += n;
            }
            None => bins.push((y, u * n as f64, n)),
        }
    }
    bins.sort_by(|a, b| a.0.total_cmp(&b.0));
    bins.into_iter().map(|(y, s, n)| (y, s / n.max(1) as f64, n)).collect()
}

/// The points of `points` that hold at least `min_samples` samples.
fn sampled(points: &Points, min_samples: usize) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter(|p| p.2 >= min_samples)
        .map(|p| (p.0, p.1))
        .collect()
}

/// The chord gap of `points` (at least three with `min_samples` samples): the mean of
/// (chord − u)/(u_last − u_first) over the interior points, the chord the straight line from
/// the first point to the last. Positive: upward convex (see the module). NaN with fewer than
/// three points or a flat chord.
pub fn chord_gap(points: &Points, min_samples: usize) -> f64 {
    gap_of(&sampled(points, min_samples))
}

fn gap_of(p: &[(f64, f64)]) -> f64 {
    if p.len() < 3 {
        return f64::NAN;
    }
    let (first, last) = (p[0], p[p.len() - 1]);
    let rise = last.1 - first.1;
    if rise.abs() < 1e-12 || last.0 <= first.0 {
        return f64::NAN;
    }
    let interior = &p[1..p.len() - 1];
    interior
        .iter()
        .map(|&(y, u)| (first.1 + rise * (y - first.0) / (last.0 - first.0) - u) / rise)
        .sum::<f64>()
        / interior.len() as f64
}

/// The chord gaps of the lower and the upper half of `points` (split at the middle point,
/// which both halves share): a profile with an inflection point bends one way below it and
/// the other way above, so the two gaps have opposite signs. NaN where a half has fewer than
/// three points.
pub fn half_gaps(points: &Points, min_samples: usize) -> (f64, f64) {
    let p = sampled(points, min_samples);
    if p.len() < 5 {
        return (f64::NAN, f64::NAN);
    }
    let mid = p.len() / 2;
    (gap_of(&p[..=mid]), gap_of(&p[mid..]))
}

/// The height (y/d) below which the fraction `share` (0–1) of a class's samples lie, linear
/// within a bin `bin` d thick (samples spread evenly over it); NaN without samples.
pub fn reach(points: &Points, share: f64, bin: f64) -> f64 {
    let total: usize = points.iter().map(|p| p.2).sum();
    if total == 0 {
        return f64::NAN;
    }
    let target = share.clamp(0.0, 1.0) * total as f64;
    let mut below = 0.0;
    for &(y, _, n) in points {
        if below + n as f64 >= target && n > 0 {
            return y - 0.5 * bin + bin * (target - below) / n as f64;
        }
        below += n as f64;
    }
    points.last().map_or(f64::NAN, |p| p.0 + 0.5 * bin)
}

/// How far the classes "move almost in the same velocity range": the span their velocity
/// ranges share over the span of all of them, from 0 (disjoint ranges) to 1 (the same), each
/// class's range the lowest to the highest u of its points with `min_samples` samples. NaN
/// where a class has none.
pub fn range_overlap(profile: &[Vec<(f64, f64, usize)>], min_samples: usize) -> f64 {
    let ranges: Option<Vec<(f64, f64)>> = profile
        .iter()
        .map(|points| {
            let u: Vec<f64> = sampled(points, min_samples).iter().map(|p| p.1).collect();
            (!u.is_empty()).then(|| {
                (
                    u.iter().copied().fold(f64::INFINITY, f64::min),
                    u.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            })
        })
        .collect();
    let Some(ranges) = ranges else {
        return f64::NAN;
    };
    let shared = ranges.iter().map(|r| r.1).fold(f64::INFINITY, f64::min)
        - ranges.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max);
    let all = ranges.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max)
        - ranges.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    if all <= 0.0 {
        return 1.0;
    }
    shared.max(0.0) / all
}

/// The bottom of the moving layer (y/d): the lowest point of `points` with `min_samples`
/// samples from which every point above moves faster than `speed` (m/s, in magnitude); NaN
/// where the top point does not.
pub fn moving_bottom(points: &Points, speed: f64, min_samples: usize, bin: f64) -> f64 {
    let p = sampled(points, min_samples);
    let mut bottom = f64::NAN;
    for &(y, u) in p.iter().rev() {
        if u.abs() > speed {
            bottom = y - 0.5 * bin;
        } else {
            break;
        }
    }
    bottom
}

#[cfg(test)]
mod tests {
    //! On constructed profiles whose shape is known exactly (values of order 1, 1e-12): an
    //! exponential profile is upward convex and a square-root one is not; a profile with a
    //! bend each way has half gaps of opposite signs and a straight one none; a class's reach
    //! and the classes' shared range on layered and mixed beds.

    use super::*;

    fn profile(f: impl Fn(f64) -> f64, n: usize) -> Vec<(f64, f64, usize)> {
        (0..n)
            .map(|k| (0.5 * k as f64 + 0.25, f(0.5 * k as f64 + 0.25), 10))
            .collect()
    }

    /// An exponential rise is upward convex (positive gap); a square-root rise bulges the
    /// other way; a straight line has none; fewer than three points say nothing.
    #[test]
    fn an_exponential_profile_is_upward_convex_and_a_root_one_is_not() {
        assert!(chord_gap(&profile(|y| (y / 2.0).exp(), 8), 1) > 0.1);
        assert!(chord_gap(&profile(f64::sqrt, 8), 1) < -0.1);
        assert!(chord_gap(&profile(|y| 0.1 * y, 8), 1).abs() < 1e-12);
        assert!(chord_gap(&profile(|y| y, 2), 1).is_nan());
        assert!(chord_gap(&profile(|y| y, 8), 11).is_nan(), "too few samples");
    }

    /// A tanh step (convex below its middle, concave above) has half gaps of opposite signs;
    /// an exponential has gaps of one sign.
    #[test]
    fn an_s_shaped_profile_has_an_inflection_and_an_exponential_has_none() {
        let (lo, hi) = half_gaps(&profile(|y| (y - 2.0).tanh(), 9), 1);
        assert!(lo > 0.0 && hi < 0.0, "{lo} {hi}");
        let (lo, hi) = half_gaps(&profile(|y| (y / 2.0).exp(), 9), 1);
        assert!(lo > 0.0 && hi > 0.0, "{lo} {hi}");
    }

    /// A layered bed's small grains (all below y/d = 2) reach 2 at most; a mixed bed's, spread
    /// evenly up to 6, reach 95 % of the way.
    #[test]
    fn a_class_reaches_the_height_below_which_its_samples_lie() {
        let layered = [(0.25, 0.1, 10), (0.75, 0.1, 10), (1.25, 0.1, 10), (1.75, 0.1, 10)];
        assert!((reach(&layered, 1.0, 0.5) - 2.0).abs() < 1e-12);
        let mixed: Vec<(f64, f64, usize)> = (0..12).map(|k| (0.5 * k as f64 + 0.25, 0.1, 10)).collect();
        assert!((reach(&mixed, 0.95, 0.5) - 5.7).abs() < 1e-12);
        assert!(reach(&[], 0.95, 0.5).is_nan());
    }

    /// Classes moving over the same velocities overlap fully; classes in disjoint ranges not
    /// at all; half-overlapping ranges by a third of the whole span.
    #[test]
    fn the_classes_shared_velocity_range() {
        let a = vec![(0.25, 0.1, 5), (0.75, 0.4, 5)];
        let b = vec![(0.25, 0.4, 5), (0.75, 0.7, 5)];
        let c = vec![(0.25, 0.5, 5), (0.75, 0.9, 5)];
        assert!((range_overlap(&[a.clone(), a.clone()], 1) - 1.0).abs() < 1e-12);
        assert_eq!(range_overlap(&[a.clone(), c], 1), 0.0);
        assert!((range_overlap(&[a, b], 1) - 0.0).abs() < 1e-12);
        let d = vec![(0.25, 0.2, 5), (0.75, 0.5, 5)];
        let e = vec![(0.25, 0.35, 5), (0.75, 0.65, 5)];
        assert!((range_overlap(&[d, e], 1) - 0.15 / 0.45).abs() < 1e-12);
    }

    /// The moving layer's bottom is the lowest bin's lower edge from which all bins above move
    /// faster than the threshold; a still bin in the middle stops it there.
    #[test]
    fn the_moving_layer_ends_at_the_first_still_bin_from_the_top() {
        let p = [(-4.25, 0.001, 9), (-3.75, 0.05, 9), (-3.25, 0.1, 9), (-2.75, -0.3, 9)];
        assert!((moving_bottom(&p, 0.01, 1, 0.5) + 4.0).abs() < 1e-12);
        assert!((moving_bottom(&p, 0.2, 1, 0.5) + 3.0).abs() < 1e-12);
        assert!(moving_bottom(&p, 1.0, 1, 0.5).is_nan());
    }

    /// Pooling weighs each class's bin by its samples.
    #[test]
    fn pooling_weighs_by_samples() {
        let p = pooled(&[vec![(0.25, 1.0, 1), (0.75, 2.0, 2)], vec![(0.25, 4.0, 3)]]);
        assert_eq!(p.len(), 2);
        assert!((p[0].1 - 13.0 / 4.0).abs() < 1e-12 && p[0].2 == 4 && p[1] == (0.75, 2.0, 2));
    }
}

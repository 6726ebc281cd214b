//! The speed–accuracy measures every sweep shares (`chart speed-accuracy`, `validate fluid
//! --sweep`): which settings lie on the Pareto front of cost against error, and which is the
//! cheapest within a tolerance. Pure functions of (cost, error) points.

/// For each point (cost, error), whether it lies on the Pareto front: no other point is both
/// cheaper and more accurate (ties keep both).
pub fn front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(cost, error)| !points.iter().any(|&(c, e)| c < cost && e < error))
        .collect()
}

/// The index of the cheapest point whose error is at most `threshold` (the first of equal
/// costs), or none.
pub fn cheapest_within(points: &[(f64, f64)], threshold: f64) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1 <= threshold)
        .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four settings: (1, 0.5) and (2, 0.1) are on the front, (3, 0.2) is beaten by (2, 0.1);
    /// (4, 0.1) only ties (2, 0.1) on error, and a tie keeps both. The cheapest within 0.2
    /// is (2, 0.1), within 0.5 (1, 0.5); nothing is within 0.05.
    #[test]
    fn the_front_keeps_what_nothing_beats_and_the_cheapest_is_within_the_tolerance() {
        let points = [(1.0, 0.5), (2.0, 0.1), (3.0, 0.2), (4.0, 0.1)];
        assert_eq!(front(&points), vec![true, true, false, true]);
        assert_eq!(cheapest_within(&points, 0.2), Some(1));
        assert_eq!(cheapest_within(&points, 0.5), Some(0));
        assert_eq!(cheapest_within(&points, 0.05), None);
    }
}

//! The Thomas algorithm for tridiagonal systems.

/// Solves a_i x_{i−1} + b_i x_i + c_i x_{i+1} = d_i for i = 0…n−1 (a_0 and c_{n−1} unused),
/// overwriting `d` with x. `scratch` holds n values. The systems of the column are
/// diagonally dominant (implicit diffusion), for which the algorithm is stable without
/// pivoting.
pub fn solve(a: &[f64], b: &[f64], c: &[f64], d: &mut [f64], scratch: &mut [f64]) {
    let n = d.len();
    assert!(
        a.len() == n && b.len() == n && c.len() == n && scratch.len() >= n,
        "tridiagonal sizes differ"
    );
    if n == 0 {
        return;
    }
    scratch[0] = c[0] / b[0];
    d[0] /= b[0];
    for i in 1..n {
        let m = b[i] - a[i] * scratch[i - 1];
        scratch[i] = c[i] / m;
        d[i] = (d[i] - a[i] * d[i - 1]) / m;
    }
    for i in (0..n - 1).rev() {
        d[i] -= scratch[i] * d[i + 1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random diagonally dominant system is solved to round-off: the residual is below
    /// 1e-13 of the right-hand side.
    #[test]
    fn solves_a_diagonally_dominant_system() {
        let n = 50;
        let a: Vec<f64> = (0..n).map(|i| -1.0 - 0.01 * i as f64).collect();
        let c: Vec<f64> = (0..n).map(|i| -0.5 + 0.003 * i as f64).collect();
        let b: Vec<f64> = (0..n).map(|i| 3.0 + (i as f64).sin()).collect();
        let x: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).cos()).collect();
        let mut d: Vec<f64> = (0..n)
            .map(|i| {
                let left = if i > 0 { a[i] * x[i - 1] } else { 0.0 };
                let right = if i + 1 < n { c[i] * x[i + 1] } else { 0.0 };
                left + b[i] * x[i] + right
            })
            .collect();
        let mut scratch = vec![0.0; n];
        solve(&a, &b, &c, &mut d, &mut scratch);
        for i in 0..n {
            assert!((d[i] - x[i]).abs() < 1e-13, "row {i}: {} vs {}", d[i], x[i]);
        }
    }
}

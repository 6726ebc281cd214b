//! The laminar column against Stokes' second problem: an oscillating free stream
//! U∞ = U_max sin ωt over a still wall, whose exact solution is
//! u = U_max [sin ωt − e^(−y/δ) sin(ωt − y/δ)], δ = √(2ν/ω). Started from the exact profile,
//! the column must stay within 0.1 % of U_max over two periods (the tolerance; 120
//! cells with ratio 1.055 put the first cell at δ/140, and T/2000 steps give 1.1e-4), and
//! halving every cell and the step must cut the error by the factor 4 of a second-order
//! scheme (observed order within 1.8–2.2; measured 2.01).

use column::{Closure, Column, Drive, Forcing, Grid};
use std::f64::consts::PI;

const NU: f64 = 1.0e-6;
const U_MAX: f64 = 0.85;
const PERIOD: f64 = 5.0;
const HEIGHT: f64 = 0.10;

fn exact(y: f64, t: f64) -> f64 {
    column::analytic::stokes_second_problem(U_MAX, PERIOD, NU)(y, t)
}

/// The largest |u − u_exact| / U_max over two periods, checked every step.
fn max_error(cells: usize, ratio: f64, steps_per_period: usize) -> f64 {
    let grid = Grid::stretched(HEIGHT, cells, ratio);
    let drive = Drive::Pressure(Forcing::Oscillatory {
        u_max: U_MAX,
        period: PERIOD,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    });
    let mut column = Column::new(grid, NU, Closure::Laminar, drive);
    column.set_state(0.0, |y| exact(y, 0.0));
    let dt = PERIOD / steps_per_period as f64;
    let mut worst = 0.0f64;
    for _ in 0..2 * steps_per_period {
        column.step(dt);
        let t = column.time();
        for (u, &y) in column.velocity().iter().zip(&column.grid().centres) {
            worst = worst.max((u - exact(y, t)).abs() / U_MAX);
        }
    }
    worst
}

/// The verification grid: 120 cells over 0.1 m with ratio 1.055, first cell about δ/140.
fn stokes_grid() -> (usize, f64) {
    (120, 1.055)
}

#[test]
fn laminar_column_follows_stokes_second_problem_within_a_tenth_of_a_percent() {
    let (cells, ratio) = stokes_grid();
    let delta = (2.0 * NU / (2.0 * PI / PERIOD)).sqrt();
    let first = Grid::stretched(HEIGHT, cells, ratio).first_width();
    assert!(first < delta / 20.0, "first cell {first} m against δ = {delta} m");
    let error = max_error(cells, ratio, 2000);
    eprintln!("max error {error:.3e} of U_max");
    assert!(error < 1e-3, "max error {error:.3e} of U_max");
}

#[test]
fn halving_cells_and_step_quarters_the_error() {
    let (cells, ratio) = (60, 1.055f64 * 1.055);
    let coarse = max_error(cells, ratio, 250);
    let fine = max_error(2 * cells, ratio.sqrt(), 500);
    let order = (coarse / fine).log2();
    eprintln!("observed order {order:.3} (errors {coarse:.3e}, {fine:.3e})");
    assert!(
        (1.8..=2.2).contains(&order),
        "observed order {order:.3} (errors {coarse:.3e}, {fine:.3e})"
    );
}

//! The column driven by each free-stream shape follows it: the paper's k–ε column (0.10 m,
//! k_s = d_m, 2000 steps a period) under the paper's U_w = 0.85 m/s and T = 5 s, after two
//! periods from rest, has its top cell's velocity within 2 % of U_w of U∞(t) at every step of
//! the third (the boundary layer, some centimetres, stays well below the column's top; 2 %
//! holds the top cell's small lag and the far field's weak shear). A record (`Wave::Series`)
//! of the velocity-skewed wave, 120 rows of one period, is followed as closely.
//!
//! The top's mean over that period is printed, not held: under a velocity-skewed wave the
//! bed's stress has a mean, which the forcing dU∞/dt alone (`flow.mean_flow = "free"`) leaves
//! unbalanced (−0.8 % of U_w at r = 0.5 here). The second test holds what that drift does over
//! ten periods: the sine's mean flow dies away (1e-3 of U_w), the skewed wave's grows beyond
//! −3 % of U_w, the margin of a drift measured at −6 % (docs/physics.md §5; the held mean flow
//! that removes it is workflow's, tested there).

use column::{Closure, Column, Drive, Forcing, Grid, Record, Repeat, Wall, Wave};
use std::f64::consts::PI;
use std::sync::Arc;

const NU: f64 = 1.0e-6;

/// The paper's U_w (m/s), T (s), k_s = d_m (m) and steps a period.
const U_W: f64 = 0.85;
const PERIOD: f64 = 5.0;
const KS: f64 = 0.0102;
const STEPS: usize = 2000;

/// The paper's k–ε column (0.10 m, k_s = d_m) at rest, driven by `wave` alone, and its forcing.
fn paper_column(wave: Wave) -> (Column, Forcing) {
    let forcing = Forcing::Oscillatory {
        u_max: U_W,
        period: PERIOD,
        wave,
        mean_gradient: column::MeanGradient::Constant(0.0),
    };
    let column = Column::new(
        Grid::from_first_cell(0.10, KS, 1.05),
        NU,
        Closure::KEpsilon(Wall::nikuradse(KS)),
        Drive::Pressure(forcing.clone()),
    );
    (column, forcing)
}

/// The largest |u_top − U∞| over the third period, over U_w, and the period's mean of the
/// top's velocity over U_w.
fn follows(wave: Wave) -> (f64, f64) {
    let (u_w, period, steps) = (U_W, PERIOD, STEPS);
    let (mut c, forcing) = paper_column(wave);
    let dt = period / steps as f64;
    for _ in 0..2 * steps {
        c.step(dt);
    }
    let (mut worst, mut mean) = (0.0f64, 0.0);
    for _ in 0..steps {
        c.step(dt);
        let (u, _, _) = c.fields();
        let top = *u.last().unwrap();
        worst = worst.max((top - forcing.free_stream(c.time()).unwrap()).abs() / u_w);
        mean += top / steps as f64;
    }
    (worst, mean / u_w)
}

#[test]
fn the_column_top_follows_each_wave_shape() {
    for wave in [
        Wave::Sine,
        Wave::Skewed { r: 0.5, phi: -PI / 2.0 },
        Wave::Skewed { r: 0.5, phi: 0.0 },
        Wave::Stokes2 { second: 0.15 },
        recorded(),
    ] {
        let name = match &wave {
            Wave::Series(_) => "a record of the velocity-skewed wave".to_string(),
            other => format!("{other:?}"),
        };
        let (worst, drift) = follows(wave);
        eprintln!("{name}: top off U∞ by {worst:.4} U_w, its mean {drift:.5} U_w");
        assert!(worst < 0.02, "{name}: the top is {worst:.4} U_w off U∞");
    }
}

/// A record of the velocity-skewed wave: 120 rows of one period, as a measured series would
/// list it (its spline is within 1e-4 U_w of the closed form).
fn recorded() -> Wave {
    let skewed = Wave::Skewed { r: 0.5, phi: -PI / 2.0 };
    let t: Vec<f64> = (0..=120).map(|i| PERIOD * i as f64 / 120.0).collect();
    let u: Vec<f64> = t.iter().map(|&t| skewed.velocity(U_W, PERIOD, t)).collect();
    Wave::Series(Arc::new(Record::new(&t, &u, Repeat::Periodic).unwrap()))
}

/// Each period's mean of the depth-mean velocity and of the top's, over U_w, for ten periods
/// from rest.
fn period_means(wave: Wave) -> Vec<(f64, f64)> {
    let (u_w, period, steps) = (U_W, PERIOD, STEPS);
    let (mut c, _) = paper_column(wave);
    let dt = period / steps as f64;
    (0..10)
        .map(|_| {
            let (mut depth, mut top) = (0.0, 0.0);
            for _ in 0..steps {
                c.step(dt);
                depth += c.mean_velocity() / (steps as f64 * u_w);
                top += c.fields().0.last().unwrap() / (steps as f64 * u_w);
            }
            (depth, top)
        })
        .collect()
}

/// Under the forcing dU∞/dt alone the sine's mean flow dies away (its depth-mean over the
/// tenth period within 1e-3 of U_w), while a velocity-skewed wave's mean bed stress drives an
/// offshore mean flow that keeps growing (the top's mean beyond −3 % of U_w by the tenth
/// period, from within 0.1 % over the first two): what `flow.mean_flow` would hold, a choice
/// still open (docs/physics.md §5). The means are printed period by period.
#[test]
fn a_velocity_skewed_wave_alone_drives_a_growing_offshore_mean_flow() {
    let sine = period_means(Wave::Sine);
    let skewed = period_means(Wave::Skewed { r: 0.5, phi: -PI / 2.0 });
    for (name, means) in [("sine", &sine), ("velocity-skewed", &skewed)] {
        let line: Vec<String> = means.iter().map(|(d, t)| format!("{d:.4}/{t:.4}")).collect();
        eprintln!("{name}: depth-mean/top per period, over U_w: {}", line.join(" "));
    }
    assert!(sine[9].0.abs() < 1e-3, "sine: {:?}", sine[9]);
    assert!(
        skewed[0].1.abs() < 1e-3 && skewed[1].1.abs() < 1e-3,
        "{:?}",
        &skewed[..2]
    );
    assert!(skewed[9].1 < -0.03 && skewed[9].1 < skewed[5].1, "{:?}", skewed);
}

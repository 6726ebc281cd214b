//! The k–ε column against measurements: Jensen, Sumer & Fredsøe (1989) test 10, a
//! smooth-bed turbulent oscillatory boundary layer (T = 9.72 s, U_1m = 2.0 m/s, half-depth
//! 0.145 m with a symmetry top), read from the repository's data/jensen1989/ (its README gives
//! the format and the phase convention). Over the last of five periods the velocity error
//! |u − u_meas|/U_1m at the 13 measured phases, over the points with y/a > 0.001, must have an
//! RMS of at most 4.5 %, and the peak bed shear stress must be within 10 % of the hot-film
//! record's 6.16 Pa, its phase within 10° of the record's 77°. The yardstick is OpenFOAM's kEpsilon with wall functions on the same
//! column (RMS 4.1 %, max 9.8 %, peak +4.7 % at 81°): the tolerances are the issue's, a little
//! wider than what that model reaches.

use column::{Closure, Column, Drive, Forcing, Grid, Wall};
use std::f64::consts::PI;
use std::path::PathBuf;

const U1M: f64 = 2.0;
const PERIOD: f64 = 9.72;

fn data(file: &str) -> Vec<Vec<f64>> {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "../../data/jensen1989", file]
        .iter()
        .collect();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|v| v.parse().expect("a number")).collect())
        .collect()
}

#[test]
fn k_epsilon_column_reproduces_jensen_test_10() {
    let profiles = data("P10MEANU.DAT");
    let shear = data("TAUMEAN.DAT");
    // 50 cells graded 5:1 towards the bed, as the OpenFOAM yardstick.
    let grid = Grid::stretched(0.145, 50, 5f64.powf(1.0 / 49.0));
    let drive = Drive::Pressure(Forcing::Oscillatory {
        u_max: U1M,
        period: PERIOD,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    });
    let mut column = Column::new(grid, 1.0e-6, Closure::KEpsilon(Wall::Smooth), drive);
    let steps = 2400;
    let dt = PERIOD / steps as f64;
    for _ in 0..4 * steps {
        column.step(dt);
    }
    let a = U1M / (2.0 * PI / PERIOD);
    let (mut sum2, mut count, mut worst, mut peak, mut peak_phase) = (0.0, 0, 0.0f64, 0.0f64, 0.0);
    let mut compare = |column: &Column, phase: usize| {
        for row in &profiles {
            let y = row[0] / 1000.0;
            if y / a <= 0.001 {
                continue;
            }
            let error = (column.at(y).0 - row[1 + phase] / 1000.0).abs() / U1M;
            sum2 += error * error;
            count += 1;
            worst = worst.max(error);
        }
    };
    // The last period starts at phase 0° (t = 4T); phases 15°, …, 180° fall on whole steps
    // (2400 / 24 = 100 steps apart).
    compare(&column, 0);
    for s in 1..=steps {
        column.step(dt);
        let tau = column.wall_shear().abs() * 1000.0;
        if tau > peak {
            // |τ_b| peaks once per half period; the record's peak is in the first half.
            (peak, peak_phase) = (tau, (360.0 * s as f64 / steps as f64) % 180.0);
        }
        if s % (steps / 24) == 0 && s <= steps / 2 {
            compare(&column, s / (steps / 24));
        }
    }
    let rms = (sum2 / count as f64).sqrt();
    let (measured_peak, measured_phase) =
        shear
            .iter()
            .map(|r| (r[9] / 1000.0, r[0]))
            .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m });
    eprintln!(
        "Jensen test 10: velocity RMS {:.2} %, max {:.2} % of U_1m over {count} points; peak bed shear {peak:.2} Pa at {peak_phase:.0}° against {measured_peak:.2} Pa at {measured_phase:.0}°",
        100.0 * rms,
        100.0 * worst
    );
    assert!(rms <= 0.045, "velocity RMS error {:.2} % of U_1m", 100.0 * rms);
    assert!(
        (peak / measured_peak - 1.0).abs() < 0.10,
        "peak bed shear {peak:.2} Pa against {measured_peak:.2} Pa"
    );
    assert!(
        (peak_phase - measured_phase).abs() < 10.0,
        "peak at {peak_phase:.0}° against {measured_phase:.0}°"
    );
}

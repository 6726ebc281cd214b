//! Runs the coupling's verification suite (`coupling::verification`, also
//! `sheetflow validate coupling`): the two-way column through a packed bed against Ergun's
//! equation (tolerance 0.2: two fits to packed-bed data that differ by up to 16 % at the bed's
//! fluid fraction) and a grain settling through the two-way column against the drag law's
//! closed form (2e-3: the half-step velocity and the grain's own volume), and a uniform
//! suspension settling with the column's return flow against Richardson & Zaki (0.05: Di
//! Felice's fit in form A lies 1–3 % below their w_t α^2.39), each stated where the check is
//! built. Regression guards for a column whose grains saw the wrong fluid fraction or velocity
//! inside the bed, and for one without its return flow (a suspension then settles at more
//! than twice the Richardson–Zaki speed).

use coupling::verification;
use dem::verification::{failures, Check};

fn assert_all(checks: Vec<Check>) {
    assert!(!checks.is_empty());
    let failed = failures(&checks);
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
}

/// Five gradients spanning particle Reynolds numbers of about 1 to 560.
#[test]
fn flow_through_a_packed_bed_follows_ergun() {
    let checks = verification::ergun();
    assert_eq!(checks.len(), 5);
    assert_all(checks);
}

#[test]
fn a_grain_settling_through_the_two_way_column_reaches_the_closed_form_speed() {
    assert_all(verification::settling_in_column());
}

/// Four fluid fractions, 0.6 to 0.9.
#[test]
fn a_uniform_suspension_settles_at_the_richardson_zaki_speed() {
    let checks = verification::hindered_settling();
    assert_eq!(checks.len(), 4);
    assert_all(checks);
}

/// Regression guard for a two-way column without its vertical motion: the grains of a
/// suspension then see still fluid and no pressure gradient, and at α = 0.6 settle at more
/// than twice Richardson & Zaki's speed (Di Felice's hindrance alone gives about w_t α^0.65).
#[test]
fn a_suspension_without_the_return_flow_settles_far_too_fast() {
    let w_t = 0.1865;
    let speed = verification::suspension_speed(0.6, false);
    assert!(speed > 2.0 * w_t * 0.6f64.powf(2.39), "settles at {speed} m/s");
}

//! Runs the engine's verification suite (`dem::verification`): every check compares the
//! engine against a closed form or a published result with the tolerance stated where the
//! check is built (see the doc comment of each scene), and each must pass.

use dem::verification::{self, Check};

fn assert_all(checks: Vec<Check>) {
    assert!(!checks.is_empty());
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.passed())
        .map(|c| {
            format!(
                "{} / {}: expected {:.6e}, got {:.6e}, error {:.2e} > {:.1e}",
                c.test,
                c.quantity,
                c.expected,
                c.got,
                c.relative_error(),
                c.tolerance
            )
        })
        .collect();
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
}

#[test]
fn voigt_normal_impacts_match_the_damped_oscillator() {
    assert_all(verification::voigt_normal_impacts());
}

#[test]
fn hertz_impacts_match_chung_and_ooi() {
    assert_all(verification::hertz_chung_ooi());
}

#[test]
fn oblique_impacts_match_gross_sliding() {
    assert_all(verification::oblique_impacts());
}

#[test]
fn sphere_ends_rolling_at_five_sevenths() {
    assert_all(verification::rolling_without_slip());
}

#[test]
fn block_slides_only_above_atan_mu() {
    assert_all(verification::block_on_incline());
}

#[test]
fn free_fall_is_exact() {
    assert_all(verification::free_fall());
}

#[test]
fn settling_reaches_terminal_velocity() {
    assert_all(verification::settling_velocity());
}

#[test]
fn contact_across_periodic_boundary() {
    assert_all(verification::periodic_contact());
}

#[test]
fn momentum_and_energy_are_conserved() {
    assert_all(verification::conservation());
}

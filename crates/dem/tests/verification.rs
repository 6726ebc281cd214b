//! Runs the engine's verification suite (`dem::verification`): every check compares the
//! engine against a closed form or a published result with the tolerance stated where the
//! check is built (see the doc comment of each scene), and each must pass.

use dem::verification::{self, failures, Check};
use dem::Precision;

fn assert_all(checks: Vec<Check>) {
    assert!(!checks.is_empty());
    let failed = failures(&checks);
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
}

#[test]
fn voigt_normal_impacts_match_the_damped_oscillator() {
    assert_all(verification::voigt_normal_impacts(Precision::Double));
}

#[test]
fn hertz_impacts_match_chung_and_ooi() {
    assert_all(verification::hertz_chung_ooi(Precision::Double));
}

#[test]
fn oblique_impacts_match_gross_sliding() {
    assert_all(verification::oblique_impacts(Precision::Double));
}

#[test]
fn sphere_ends_rolling_at_five_sevenths() {
    assert_all(verification::rolling_without_slip(Precision::Double));
}

#[test]
fn block_slides_only_above_atan_mu() {
    assert_all(verification::block_on_incline(Precision::Double));
}

#[test]
fn free_fall_is_exact() {
    assert_all(verification::free_fall(Precision::Double));
}

#[test]
fn settling_reaches_terminal_velocity() {
    assert_all(verification::settling_velocity(Precision::Double));
}

#[test]
fn contact_across_periodic_boundary() {
    assert_all(verification::periodic_contact(Precision::Double));
}

#[test]
fn momentum_and_energy_are_conserved() {
    assert_all(verification::conservation(Precision::Double));
}

/// The head-on impact the speed–accuracy sweep measures converges on the linear closed forms
/// for an under-damped, a critically damped and an over-damped Voigt contact at a step of
/// π/(1000 ω₀): the peak overlap, restitution and contact time within 0.5 %. The contact
/// begins between two steps and the dashpot's force jumps there, an O(Δt) error: 0.3 % in
/// the peak overlap at critical damping, the worst of the three.
#[test]
fn head_on_impact_matches_the_linear_closed_forms() {
    use dem::verification::{head_on_impact, linear_impact};
    use dem::{Config, ContactModel, Domain, FluidProperties, Material, ParticleClass, Vec3, VoigtStiffness, World};
    let material = Material {
        youngs_modulus: 5.0e5,
        poisson_ratio: 0.3,
    };
    let classes = vec![ParticleClass {
        name: "small".into(),
        diameter: 5.15e-3,
        density: 1318.0,
        material,
        rotates: true,
    }];
    for zeta in [0.3, 1.0, 1.5] {
        let mut config = Config {
            dt: 1.0,
            gravity: Vec3::zeros(),
            domain: Domain {
                periodic_length: None,
                walls: vec![],
            },
            fluid: FluidProperties::water(),
            contact: ContactModel::Voigt {
                stiffness: VoigtStiffness::Hertz {
                    reference_load: 1.7e-3,
                    damping_ratio: zeta,
                },
                friction: 0.4,
                clamp_tension: false,
            },
            wall_material: material,
            skin: 1e-3,
            safety_factor: 1.0,
            max_overlap_fraction: 0.5,
            velocity_prediction: 1.0,
            background_damping: 0.0,
            precision: dem::Precision::Double,
        };
        let probe = World::new_unchecked(config.clone(), classes.clone(), Default::default()).unwrap();
        let mode = probe
            .stability()
            .modes
            .iter()
            .find(|m| m.label == "small–small normal")
            .unwrap()
            .clone();
        config.dt = std::f64::consts::PI / mode.omega / 1000.0;
        let got = head_on_impact(&config, &classes, 0, 0.1);
        let want = linear_impact(mode.omega, mode.zeta, 0.1);
        assert!(
            (got.peak_overlap / want.peak_overlap - 1.0).abs() < 5e-3,
            "ζ = {zeta}: peak overlap {} against {}",
            got.peak_overlap,
            want.peak_overlap
        );
        match (want.restitution, want.contact_time) {
            (Some(e), Some(tc)) => {
                let (ge, gt) = (got.restitution.unwrap(), got.contact_time.unwrap());
                assert!((ge / e - 1.0).abs() < 5e-3, "ζ = {zeta}: e {ge} against {e}");
                assert!((gt / tc - 1.0).abs() < 5e-3, "ζ = {zeta}: t_c {gt} against {tc}");
            }
            // The closed form never parts them; the discrete overlap may creep across zero
            // long after the peak, at a speed that is a round-off of the approach.
            _ => assert!(
                got.restitution.is_none_or(|e| e.abs() < 1e-3),
                "ζ = {zeta}: the grains rebound with e = {:?}",
                got.restitution
            ),
        }
    }
}

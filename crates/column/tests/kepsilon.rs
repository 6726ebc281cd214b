//! The k–ε column against turbulent references.
//!
//! - A steady channel of half-height 0.05 m at mean velocity 0.5 m/s on a smooth wall: the
//!   friction velocity within 5 % of Dean's (1978) correlation C_f = 0.073 Re_m^(−1/4)
//!   (u_τ = 0.0247 m/s; OpenFOAM's boundaryFoam gives 0.0237 on the same case), and a log-law
//!   region where u⁺ follows ln(E y⁺)/κ within 5 % (the wall function's own law, so the
//!   check is that the outer solution carries it on).
//! - The paper's oscillatory flow (T = 5 s, U_max = 0.85 m/s, rough bed k_s = d_m =
//!   10.2 mm): a periodic state (the peak bed shear of the last two periods within 1 %), and
//!   the wave friction factor within 15 % of Tanaka & Thu (1994),
//!   f_w = exp(−7.53 + 8.07 (a_m/z₀)^−0.1), and the Shields number of d_m within 15 % of the
//!   paper's 0.27: the tolerances, which cover the empirical formula's own scatter.
//!   Its bed shear leads the free stream by 5°–45° (a rough turbulent wave boundary layer
//!   leads by a few tens of degrees; the band only guards the sign and the order).
//! - k and ε positive after every period, by construction of the scheme.
//! - The coupling's implicit drag source balances a steady pressure gradient exactly, scaled
//!   by the fluid fraction α where one is set; a uniform α alone changes nothing.

use column::{Closure, Column, Drive, Forcing, Grid, Wall};

const NU: f64 = 1.0e-6;

fn channel() -> Column {
    // Uniform 2.5 mm cells put the first centre at y⁺ ≈ 30, in the log layer.
    let closure = Closure::KEpsilon(Wall::Smooth);
    let mut c = Column::new(Grid::stretched(0.05, 20, 1.0), NU, closure, Drive::MeanVelocity(0.5));
    for _ in 0..40_000 {
        c.step(1e-3);
    }
    c
}

#[test]
fn steady_channel_friction_velocity_matches_dean_within_five_percent() {
    let c = channel();
    let re_m = 2.0 * 0.05 * 0.5 / NU;
    let dean = column::analytic::dean_friction_velocity(0.5, re_m);
    let u_tau = c.friction_velocity();
    eprintln!(
        "channel: u_tau {u_tau:.5} m/s, Dean {dean:.5} m/s, error {:+.1} %",
        100.0 * (u_tau / dean - 1.0)
    );
    assert!(
        (u_tau / dean - 1.0).abs() < 0.05,
        "u_tau {u_tau:.5} m/s against Dean's {dean:.5} m/s"
    );
    assert!((c.mean_velocity() - 0.5).abs() < 1e-9);
}

#[test]
fn steady_channel_has_a_log_law_region() {
    let c = channel();
    let u_tau = c.friction_velocity();
    let (u, _, _) = c.fields();
    let mut checked = 0;
    for (&y, &ui) in c.grid().centres.iter().zip(u) {
        let y_plus = y * u_tau / NU;
        if (30.0..0.2 * 0.05 * u_tau / NU).contains(&y_plus) {
            let law = (9.8 * y_plus).ln() / 0.41;
            assert!(
                ((ui / u_tau) / law - 1.0).abs() < 0.05,
                "y+ {y_plus:.0}: u+ {:.2} against {law:.2}",
                ui / u_tau
            );
            checked += 1;
        }
    }
    assert!(checked >= 2, "only {checked} cells in the log region");
}

#[test]
fn paper_flow_reaches_periodic_state_with_tanaka_thu_friction_and_paper_shields() {
    let (u_max, period, ks) = (0.85, 5.0, 0.0102);
    let grid = Grid::from_first_cell(0.10, ks, 1.05);
    let drive = Drive::Pressure(Forcing::Oscillatory {
        u_max,
        period,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    });
    let mut c = Column::new(grid, NU, Closure::KEpsilon(Wall::nikuradse(ks)), drive);
    let mut stats = Vec::new();
    for _ in 0..6 {
        stats.push(c.run_period(2000).expect("oscillatory forcing"));
        let (_, k, e) = c.fields();
        assert!(k.iter().chain(e).all(|&q| q > 0.0), "k or ε not positive");
    }
    let (last, before) = (stats[5], stats[4]);
    assert!(
        (last.peak_shear / before.peak_shear - 1.0).abs() < 0.01,
        "not periodic: {stats:?}"
    );
    let tanaka_thu = column::analytic::tanaka_thu(u_max, period, ks);
    let f_w = last.friction_factor;
    assert!(
        (f_w / tanaka_thu - 1.0).abs() < 0.15,
        "f_w {f_w:.4} against Tanaka & Thu {tanaka_thu:.4}"
    );
    let shields = last.shields(1.318, 9.81, ks);
    assert!(
        (shields / 0.27 - 1.0).abs() < 0.15,
        "Shields number {shields:.3} against the paper's 0.27"
    );
    // A rough turbulent wave boundary layer leads the free stream by a few tens of degrees.
    let lead = last.phase_lead.to_degrees();
    eprintln!("f_w {f_w:.4} (Tanaka & Thu {tanaka_thu:.4}), Shields {shields:.3}, phase lead {lead:.1}°");
    assert!((5.0..45.0).contains(&lead), "phase lead {lead:.1}°");
}

/// A laminar column with a uniform implicit sink S = −S_i u (particle drag, as the coupling
/// hands it) and a steady pressure gradient G reaches u = G / S_i away from the wall: checked
/// at the top cell to 1e-9 relative after 40 relaxation times.
#[test]
fn implicit_drag_source_balances_the_pressure_gradient() {
    let (gradient, sink) = (0.02, 5.0);
    let grid = Grid::stretched(0.1, 40, 1.05);
    let n = grid.len();
    let mut c = Column::new(
        grid,
        NU,
        Closure::Laminar,
        Drive::Pressure(Forcing::Steady { gradient }),
    );
    c.set_sources(&vec![0.0; n], &vec![sink; n]);
    for _ in 0..800 {
        c.step(0.01);
    }
    let top = c.velocity()[n - 1];
    assert!(
        (top / (gradient / sink) - 1.0).abs() < 1e-9,
        "top velocity {top} against {}",
        gradient / sink
    );
}

/// With a fluid fraction α the implicit drag balances α G: a laminar column with α = 0.6, a
/// uniform sink S_i and a steady gradient G reaches u = α G / S_i away from the wall (to 1e-9);
/// and a uniform α without sources changes nothing (it cancels, to round-off).
#[test]
fn fluid_fraction_scales_the_drag_balance_and_cancels_when_uniform() {
    let (gradient, sink, alpha) = (0.02, 5.0, 0.6);
    let forcing = Drive::Pressure(Forcing::Steady { gradient });
    let mut c = Column::new(Grid::stretched(0.1, 40, 1.05), NU, Closure::Laminar, forcing);
    let n = c.grid().len();
    c.set_sources(&vec![0.0; n], &vec![sink; n]);
    c.set_fluid_fraction(&vec![alpha; n]);
    for _ in 0..800 {
        c.step(0.01);
    }
    let top = c.velocity()[n - 1];
    assert!(
        (top / (alpha * gradient / sink) - 1.0).abs() < 1e-9,
        "top velocity {top}"
    );

    let oscillatory = Drive::Pressure(Forcing::Oscillatory {
        u_max: 0.85,
        period: 5.0,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    });
    let closure = Closure::KEpsilon(Wall::nikuradse(0.0102));
    let mut plain = Column::new(Grid::from_first_cell(0.1, 0.0102, 1.05), NU, closure, oscillatory);
    let mut scaled = plain.clone();
    scaled.set_fluid_fraction(&vec![alpha; plain.grid().len()]);
    for _ in 0..2000 {
        plain.step(2.5e-3);
        scaled.step(2.5e-3);
    }
    for (a, b) in plain.velocity().iter().zip(scaled.velocity()) {
        assert!((a - b).abs() < 1e-12, "{a} against {b}");
    }
}

//! Sleeping grains: a grain that has stayed still for a while, deep enough in the bed that the
//! flow never reaches it, stops being integrated, and a contact between two sleepers is not
//! recomputed (its force is kept), until something moves it again.
//!
//! The idea is rapier's and Box2D's (bodies at rest leave the solver until touched), here
//! with the rules a granular bed needs, and with its error measured by the speed–accuracy
//! chart's `sleep` sweep instead of assumed small:
//!
//! - **Falling asleep.** A grain is *quiet* in a step when its speed |v| and its rim speed
//!   |ω| r are both below the threshold v_s and its top lies below the ceiling, the
//!   elevation above which the flow may reach. It falls asleep once it has been quiet for
//!   the window τ (in steps, ⌈τ/Δt⌉) and so has every grain it touches (or that grain
//!   sleeps already). Its velocity and spin are then set to zero.
//! - **Asleep.** A sleeper is not moved: its force and torque are zero in the kick, so its
//!   position stays the same bits. A pair of two sleepers keeps the force and spring it had
//!   when the second fell asleep; a pair with one awake grain is computed as always, so an
//!   awake grain feels a sleeper as a grain at rest. Only the fluid force on a sleeper is
//!   evaluated, for the wake test.
//! - **Waking.** A sleeper wakes when the flow reaches it, that is when the fluid force on it
//!   would give it more than v_s within the window (|F_fluid| τ / m > v_s), or when a grain
//!   it touches is awake and moves faster than v_s (|v| or |ω| r). The sleepers it touches
//!   wake with it in the same step, so a disturbance spreads through a sleeping region
//!   contact by contact. (Waking the whole connected island at once, as rapier does, would
//!   wake the entire bed at any disturbance: in a bed every sleeper touches every other
//!   through a chain of contacts.) A woken grain moves from the next step on.
//!
//! All decisions of a step are made per grain from the velocities and forces of that step's
//! force stage and every grain's sleep before it, so they do not depend on the thread count;
//! the state ([`SleepState`]) and the kept forces are part of a snapshot, so a run resumes
//! bit for bit.

/// When grains may sleep ([`crate::World::set_sleep`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sleep {
    /// The speed threshold v_s, m/s: a grain is quiet below it (both |v| and |ω| r).
    pub speed: f64,
    /// The window τ, s: how long a grain and its contacts must have been quiet to fall
    /// asleep, and the time over which the fluid force's effect is judged.
    pub window: f64,
    /// The ceiling, m (an elevation, the engine's y): a grain may fall asleep only while its
    /// top lies below it, where the flow may never reach.
    pub ceiling: f64,
}

impl Sleep {
    /// The window in whole steps of `dt` (s), at least one.
    pub fn window_steps(&self, dt: f64) -> u32 {
        ((self.window / dt).ceil() as u32).max(1)
    }

    /// Whether a grain moving at `speed` and `rim_speed` (m/s) with its top at `top` (m)
    /// is quiet in this step.
    pub fn quiet(&self, speed: f64, rim_speed: f64, top: f64) -> bool {
        speed < self.speed && rim_speed < self.speed && top < self.ceiling
    }

    /// Whether a fluid force of magnitude `force` (N) on a sleeper of mass `mass` (kg) wakes
    /// it: the speed it would give the grain within the window exceeds the threshold.
    pub fn reached_by_flow(&self, force: f64, mass: f64) -> bool {
        force * self.window > self.speed * mass
    }

    /// Whether a grain moving at `speed` and `rim_speed` (m/s) wakes the sleepers it
    /// touches.
    pub fn moving(&self, speed: f64, rim_speed: f64) -> bool {
        speed >= self.speed || rim_speed >= self.speed
    }
}

/// Each grain's sleep: whether it sleeps, and for how many steps in a row it has been quiet.
/// Empty where sleeping is off.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SleepState {
    /// Whether grain p sleeps.
    pub asleep: Vec<bool>,
    /// The steps in a row grain p has been quiet (0 for a sleeper).
    pub quiet_steps: Vec<u32>,
}

impl SleepState {
    /// Every one of `n` grains awake and not yet quiet.
    pub fn awake(n: usize) -> Self {
        SleepState {
            asleep: vec![false; n],
            quiet_steps: vec![0; n],
        }
    }

    /// The number of sleepers.
    pub fn sleepers(&self) -> usize {
        self.asleep.iter().filter(|&&a| a).count()
    }
}

/// What the sleep stage decides for one grain in one step, from the state at the step's start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// Stays as it is (awake or asleep), with its quiet count updated.
    Stay,
    /// Falls asleep now.
    FallAsleep,
    /// Wakes now, and wakes the sleepers it touches.
    Wake,
}

/// The first pass of the sleep stage for one grain: its new quiet count and whether it wakes
/// by itself (a sleeper reached by the flow or touched by a moving grain).
///
/// `asleep` is whether it sleeps, `quiet_now` whether it is quiet in this step ([`Sleep::quiet`]),
/// `count` its quiet count so far, `flow_wakes` whether the flow reaches it
/// ([`Sleep::reached_by_flow`], asked of sleepers only), `touched_by_moving` whether a grain
/// it touches is awake and moving ([`Sleep::moving`]).
pub fn first_pass(asleep: bool, quiet_now: bool, count: u32, flow_wakes: bool, touched_by_moving: bool) -> (u32, bool) {
    if asleep {
        (0, flow_wakes || touched_by_moving)
    } else if quiet_now {
        (count.saturating_add(1), false)
    } else {
        (0, false)
    }
}

/// The second pass for one grain, from every grain's first pass: an awake grain quiet for
/// the window, whose touching grains all sleep or are quiet for the window too, falls
/// asleep; a sleeper woken by itself, or touching one that was, wakes.
///
/// `settled` is whether its quiet count has reached the window, `partners_settled` whether
/// every grain it touches sleeps (and was not woken) or has reached the window,
/// `woken` its own first pass, `partner_woken` whether a sleeper it touches woke in the
/// first pass.
pub fn second_pass(asleep: bool, settled: bool, partners_settled: bool, woken: bool, partner_woken: bool) -> Turn {
    match asleep {
        true if woken || partner_woken => Turn::Wake,
        true => Turn::Stay,
        false if settled && partners_settled => Turn::FallAsleep,
        false => Turn::Stay,
    }
}

#[cfg(test)]
mod tests {
    //! The rules of falling asleep and waking on single grains, exact (they are
    //! comparisons and counts).

    use super::*;

    const SLEEP: Sleep = Sleep {
        speed: 1e-3,
        window: 0.01,
        ceiling: 0.02,
    };

    #[test]
    fn a_grain_is_quiet_only_slow_in_both_speeds_and_below_the_ceiling() {
        assert!(SLEEP.quiet(5e-4, 5e-4, 0.01));
        assert!(!SLEEP.quiet(2e-3, 5e-4, 0.01), "moving");
        assert!(!SLEEP.quiet(5e-4, 2e-3, 0.01), "spinning");
        assert!(!SLEEP.quiet(5e-4, 5e-4, 0.03), "where the flow may reach");
        assert_eq!(SLEEP.window_steps(1e-4), 100);
        assert_eq!(SLEEP.window_steps(1.0), 1, "at least one step");
    }

    #[test]
    fn the_flow_wakes_a_sleeper_when_it_would_move_it_past_the_threshold_within_the_window() {
        // m = 1e-4 kg: the force that gives 1e-3 m/s in 0.01 s is 1e-5 N.
        assert!(!SLEEP.reached_by_flow(0.9e-5, 1e-4));
        assert!(SLEEP.reached_by_flow(1.1e-5, 1e-4));
        assert!(SLEEP.moving(1e-3, 0.0) && SLEEP.moving(0.0, 2e-3) && !SLEEP.moving(9e-4, 9e-4));
    }

    #[test]
    fn the_quiet_count_grows_while_quiet_and_restarts_otherwise() {
        assert_eq!(first_pass(false, true, 7, false, false), (8, false));
        assert_eq!(first_pass(false, false, 7, false, false), (0, false));
        assert_eq!(first_pass(false, true, u32::MAX, false, false), (u32::MAX, false));
        assert_eq!(first_pass(true, true, 0, false, false), (0, false), "a sleeper stays");
        assert_eq!(first_pass(true, true, 0, true, false), (0, true), "the flow wakes it");
        assert_eq!(
            first_pass(true, true, 0, false, true),
            (0, true),
            "a moving grain wakes it"
        );
    }

    #[test]
    fn a_grain_falls_asleep_only_with_its_partners_and_wakes_with_a_woken_partner() {
        assert_eq!(second_pass(false, true, true, false, false), Turn::FallAsleep);
        assert_eq!(
            second_pass(false, true, false, false, false),
            Turn::Stay,
            "a partner moves"
        );
        assert_eq!(
            second_pass(false, false, true, false, false),
            Turn::Stay,
            "not long enough"
        );
        assert_eq!(
            second_pass(true, false, false, false, true),
            Turn::Wake,
            "its partner woke"
        );
        assert_eq!(second_pass(true, false, false, true, false), Turn::Wake);
        assert_eq!(second_pass(true, false, false, false, false), Turn::Stay);
    }
}

//! The sleep stage of a step and the kept forces of sleeping pairs: the world's side of
//! [`crate::sleep`], whose rules it applies to every grain.

use super::PairForce;
use crate::neighbour::NeighbourList;
use crate::particles::{ClassConstants, ParticleState};
use crate::sleep::{first_pass, second_pass, Sleep, SleepState, Turn};
use crate::world::SetupError;
use crate::Vec3;
use rayon::prelude::*;

/// What the sleep stage reads: the state at the step's start, the step's forces (a
/// sleeper's is the fluid force alone) and pair forces (a touching pair's is not zero), the
/// neighbour list and each grain's sleep.
pub(super) struct SleepScene<'a> {
    pub state: &'a ParticleState,
    pub radius: &'a [f64],
    pub constants: &'a [ClassConstants],
    pub force: &'a [Vec3],
    pub pairs: &'a [PairForce],
    pub neighbours: &'a NeighbourList,
    pub sleep: &'a SleepState,
}

impl SleepScene<'_> {
    /// Calls `each(q)` for every grain q that touches grain `p`.
    #[inline]
    fn touching(&self, p: usize, mut each: impl FnMut(usize)) {
        self.neighbours.each_pair_of(p, |k, q| {
            if self.pairs[k].numbers != [0.0; 6] {
                each(q);
            }
        });
    }

    /// Grain `p`'s speed and rim speed, m/s.
    fn speeds(&self, p: usize) -> (f64, f64) {
        let r = self.radius[self.state.class[p] as usize];
        (self.state.velocity[p].norm(), self.state.angular_velocity[p].norm() * r)
    }
}

/// Each grain's turn and new quiet count in this step, by the two passes of
/// [`crate::sleep`]: first each grain alone (its count, and a sleeper's waking by the flow or
/// by a moving grain it touches), then with its touching grains' first passes (falling
/// asleep with them, waking with them). Each grain's result depends only on the state at the
/// step's start, so the thread count changes nothing. Both passes go over blocks of `block`
/// grains in parallel, and a grain's contacts are looked at only where they can change its
/// turn: a sleeper's (a moving grain, a woken one), and an awake grain's once it has been
/// quiet for the window.
pub(super) fn sleep_turns(sleep: &Sleep, scene: &SleepScene, window: u32, block: usize) -> Vec<(Turn, u32)> {
    let n = scene.state.len();
    let asleep = &scene.sleep.asleep;
    let mut first = vec![(0u32, false); n];
    let any_woken = first
        .par_chunks_mut(block)
        .enumerate()
        .with_max_len(1)
        .map(|(b, out)| {
            let mut woke = false;
            for (q, slot) in out.iter_mut().enumerate() {
                *slot = first_pass_of(sleep, scene, b * block + q);
                woke |= slot.1;
            }
            woke
        })
        .reduce(|| false, |a, b| a || b);
    let mut turns = vec![(Turn::Stay, 0u32); n];
    turns
        .par_chunks_mut(block)
        .enumerate()
        .with_max_len(1)
        .for_each(|(b, out)| {
            for (q, slot) in out.iter_mut().enumerate() {
                let p = b * block + q;
                let (count, woken) = first[p];
                let settled = !asleep[p] && count >= window;
                let (mut partners_settled, mut partner_woken) = (true, false);
                if settled || (asleep[p] && any_woken && !woken) {
                    scene.touching(p, |q| {
                        let (q_count, q_woken) = first[q];
                        partners_settled &= (asleep[q] && !q_woken) || (!asleep[q] && q_count >= window);
                        partner_woken |= asleep[q] && q_woken;
                    });
                }
                *slot = (
                    second_pass(asleep[p], settled, partners_settled, woken, partner_woken),
                    count,
                );
            }
        });
    turns
}

/// The first pass of grain `p` ([`first_pass`]): its new quiet count and whether it wakes by
/// itself.
#[inline]
fn first_pass_of(sleep: &Sleep, scene: &SleepScene, p: usize) -> (u32, bool) {
    let asleep = &scene.sleep.asleep;
    let (speed, rim) = scene.speeds(p);
    let c = scene.state.class[p] as usize;
    let top = scene.state.position[p].y + scene.radius[c];
    let flow_wakes = asleep[p] && sleep.reached_by_flow(scene.force[p].norm(), scene.constants[c].mass);
    let mut touched_by_moving = false;
    if asleep[p] && !flow_wakes {
        scene.touching(p, |q| {
            if !asleep[q] {
                let (v, w) = scene.speeds(q);
                touched_by_moving |= sleep.moving(v, w);
            }
        });
    }
    first_pass(
        asleep[p],
        sleep.quiet(speed, rim, top),
        scene.sleep.quiet_steps[p],
        flow_wakes,
        touched_by_moving,
    )
}

/// Writes the `kept` forces of sleeping pairs ((i, j, numbers), [`super::Snapshot::kept_pairs`])
/// into their slots of `pairs`, as the neighbour list `nl` lists them.
pub(super) fn restore_kept(
    nl: &NeighbourList,
    pairs: &mut [PairForce],
    kept: &[(u32, u32, [f64; 6])],
) -> Result<(), SetupError> {
    for &(i, j, numbers) in kept {
        let k = nl.slot(i, j).ok_or_else(|| {
            SetupError::Invalid(format!(
                "snapshot keeps a force between sleeping particles {i} and {j}, which are not neighbours"
            ))
        })?;
        pairs[k] = PairForce { numbers };
    }
    Ok(())
}

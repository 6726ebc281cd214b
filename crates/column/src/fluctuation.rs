//! The Monte Carlo turbulent fluctuation of the paper (§3.3, docs/physics.md §5): the velocity a
//! grain feels is the mean profile plus a Gaussian fluctuation with standard deviation
//! √(2k/3) per component, k the column's turbulent kinetic energy at the grain's height.
//!
//! A draw is a property of the flow, not of the time step: each grain meets a sequence of
//! eddies ([`Eddies`]), keeps one eddy's draw for the eddy's lifetime and draws again when
//! it has elapsed, as discrete random walk models of particle dispersion do (Gosman &
//! Ioannides 1983; OpenFOAM's `stochasticDispersionRAS`). Renewed at every step instead,
//! the fluctuation would be white noise whose effect on a grain vanishes as Δt → 0.
//!
//! The sampler is counter-based: the draw for (particle, eddy number) comes from its own
//! position of a ChaCha stream, so it is the same whichever thread asks and in whatever
//! order, and a run resumed from its eddy numbers and end times draws the same numbers.

use rand::RngCore;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A seeded source of fluctuations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fluctuation {
    seed: u64,
}

impl Fluctuation {
    /// A sampler with seed `seed`.
    pub fn new(seed: u64) -> Self {
        Fluctuation { seed }
    }

    /// The seed: what another process needs to draw the same fluctuations.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Three independent standard normal numbers for (`particle`, `draw`), `draw` the
    /// particle's eddy number, by Box–Muller from exactly four 64-bit draws at a fixed
    /// position of the particle's stream.
    pub fn standard_normals(&self, particle: u64, draw: u64) -> [f64; 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(particle);
        rng.set_word_pos(u128::from(draw) * 8);
        let mut uniform = || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let (u1, u2, u3, u4) = (uniform(), uniform(), uniform(), uniform());
        let r1 = (-2.0 * u1.ln()).sqrt();
        let r2 = (-2.0 * u3.ln()).sqrt();
        let tau = 2.0 * std::f64::consts::PI;
        [r1 * (tau * u2).cos(), r1 * (tau * u2).sin(), r2 * (tau * u4).cos()]
    }

    /// The fluctuation in m/s for a grain with turbulent kinetic energy `k` (m²/s²) at its
    /// height: each component Gaussian with standard deviation √(2k/3).
    pub fn sample(&self, particle: u64, draw: u64, k: f64) -> [f64; 3] {
        let sigma = (2.0 * k.max(0.0) / 3.0).sqrt();
        self.standard_normals(particle, draw).map(|z| sigma * z)
    }
}

/// The eddies the grains are in: for each grain, the number of its current eddy (0 before
/// the first), the time its eddy ends (s) and the eddy's three standard normal numbers, the
/// draw of (grain, eddy number). The fluctuation a grain feels is √(2k/3) times those
/// numbers, k at its height now: the eddy keeps its direction and its standardised
/// strength while the grain moves through the column.
#[derive(Clone, Debug, PartialEq)]
pub struct Eddies {
    number: Vec<u64>,
    ends: Vec<f64>,
    normals: Vec<[f64; 3]>,
}

impl Eddies {
    /// `grains` grains, none in an eddy yet (each draws its first at the first renewal).
    pub fn new(grains: usize) -> Self {
        Eddies {
            number: vec![0; grains],
            ends: vec![f64::MIN; grains],
            normals: vec![[0.0; 3]; grains],
        }
    }

    /// The eddies of a stored state: each grain's eddy number and end time (s), as
    /// [`Eddies::numbers`] and [`Eddies::ends`] gave them; the draws are recomputed from
    /// `fluctuation`. `None` when the two lists differ in length.
    pub fn restore(fluctuation: &Fluctuation, number: Vec<u64>, ends: Vec<f64>) -> Option<Self> {
        if number.len() != ends.len() {
            return None;
        }
        let normals = number
            .iter()
            .enumerate()
            .map(|(p, &n)| {
                if n == 0 {
                    [0.0; 3]
                } else {
                    fluctuation.standard_normals(p as u64, n)
                }
            })
            .collect();
        Some(Eddies { number, ends, normals })
    }

    /// At time `time` (s), moves every grain whose eddy has ended into its next one, drawn
    /// from `fluctuation`, which lasts `lifetime(grain)` seconds from now. `lifetime` gives
    /// `None` where the grain feels no turbulence (k = 0, as below the column's first grid
    /// point): such a grain draws nothing and is asked again at the next renewal. Only the
    /// grains whose eddy has ended are asked, so a step where none has costs one comparison
    /// per grain. Grains are renewed in parallel; each grain's outcome depends on its own
    /// state alone, so the result does not depend on the thread count.
    pub fn renew(&mut self, fluctuation: &Fluctuation, time: f64, lifetime: impl Fn(usize) -> Option<f64> + Sync) {
        self.number
            .par_iter_mut()
            .zip(self.ends.par_iter_mut())
            .zip(self.normals.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(p, ((number, end), normals))| {
                if time < *end {
                    return;
                }
                match lifetime(p) {
                    Some(life) => {
                        *number += 1;
                        *normals = fluctuation.standard_normals(p as u64, *number);
                        *end = time + life;
                    }
                    None => *end = time,
                }
            });
    }

    /// As [`Eddies::renew`], for the grains `grains` only (the grains one process of a
    /// domain-decomposed engine owns), each listed with what `lifetime` reads of it: each
    /// listed grain's outcome is the one `renew` gives it, and the others are left as they are.
    pub fn renew_listed<A>(
        &mut self,
        fluctuation: &Fluctuation,
        time: f64,
        grains: impl Iterator<Item = (usize, A)>,
        lifetime: impl Fn(A) -> Option<f64>,
    ) {
        for (p, a) in grains {
            if time < self.ends[p] {
                continue;
            }
            match lifetime(a) {
                Some(life) => {
                    self.number[p] += 1;
                    self.normals[p] = fluctuation.standard_normals(p as u64, self.number[p]);
                    self.ends[p] = time + life;
                }
                None => self.ends[p] = time,
            }
        }
    }

    /// Puts grain `grain` in its eddy number `number` ending at `end` (s), as another process
    /// drew it (a grain that moved between the processes of a domain-decomposed engine); its
    /// draw is recomputed only where the number differs from the one held.
    pub fn adopt(&mut self, fluctuation: &Fluctuation, grain: usize, number: u64, end: f64) {
        if self.number[grain] != number {
            self.number[grain] = number;
            self.normals[grain] = if number == 0 {
                [0.0; 3]
            } else {
                fluctuation.standard_normals(grain as u64, number)
            };
        }
        self.ends[grain] = end;
    }

    /// The standard normal numbers of grain `grain`'s current eddy (zeros before its first).
    pub fn normals(&self, grain: usize) -> [f64; 3] {
        self.normals[grain]
    }

    /// Each grain's current eddy number, for a checkpoint.
    pub fn numbers(&self) -> &[u64] {
        &self.number
    }

    /// When each grain's current eddy ends, s, for a checkpoint.
    pub fn ends(&self) -> &[f64] {
        &self.ends
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Over 100,000 seeded draws each component has mean 0 (within 0.02 σ, four standard
    /// errors) and variance 2k/3 (within 2 %, four standard errors of a variance).
    #[test]
    fn fluctuation_has_the_k_epsilon_intensity() {
        let f = Fluctuation::new(42);
        let k = 0.003;
        let n = 100_000u64;
        let (mut sum, mut sum2) = ([0.0f64; 3], [0.0f64; 3]);
        for p in 0..n {
            let s = f.sample(p % 97, p / 97, k);
            for c in 0..3 {
                sum[c] += s[c];
                sum2[c] += s[c] * s[c];
            }
        }
        let sigma = (2.0 * k / 3.0).sqrt();
        for c in 0..3 {
            let mean = sum[c] / n as f64;
            let var = sum2[c] / n as f64 - mean * mean;
            assert!(mean.abs() < 0.02 * sigma, "component {c}: mean {mean}");
            assert!(
                (var / (sigma * sigma) - 1.0).abs() < 0.02,
                "component {c}: variance {var}"
            );
        }
    }

    /// A grain keeps its eddy's draw until the lifetime has elapsed, then draws the next
    /// eddy's; a grain without turbulence draws nothing; a stored state restores the same
    /// draws.
    #[test]
    fn a_grain_keeps_its_draw_for_the_eddy_lifetime() {
        let f = Fluctuation::new(3);
        let mut e = Eddies::new(2);
        let life = |p: usize| (p == 0).then_some(0.1);
        e.renew(&f, 0.0, life);
        let first = e.normals(0);
        assert_eq!(first, f.standard_normals(0, 1));
        assert_eq!(e.normals(1), [0.0; 3]);
        for t in [0.02, 0.05, 0.0999] {
            e.renew(&f, t, life);
            assert_eq!(e.normals(0), first, "t = {t}");
        }
        e.renew(&f, 0.1, life);
        assert_eq!(e.normals(0), f.standard_normals(0, 2));
        assert_eq!(e.numbers(), &[2, 0]);
        assert_eq!(e.ends(), &[0.2, 0.1]);
        let back = Eddies::restore(&f, e.numbers().to_vec(), e.ends().to_vec()).unwrap();
        assert_eq!(back, e);
    }

    /// The draw depends only on (seed, particle, draw number): asking twice, or in another
    /// order, gives the same numbers; another particle or draw gives others.
    #[test]
    fn fluctuation_is_reproducible_per_particle_and_step() {
        let f = Fluctuation::new(7);
        let a = f.standard_normals(3, 10);
        let _ = f.standard_normals(4, 11);
        assert_eq!(a, f.standard_normals(3, 10));
        assert_ne!(a, f.standard_normals(4, 10));
        assert_ne!(a, f.standard_normals(3, 11));
        assert_ne!(a, Fluctuation::new(8).standard_normals(3, 10));
    }

    /// A bed split between two processes draws what one process draws: renewing the even
    /// grains on one copy and the odd on another, then adopting each other's grains, gives
    /// `renew`'s eddies exactly (the same numbers, ends and draws), over five renewals with
    /// lifetimes that differ per grain and a grain without turbulence.
    #[test]
    fn eddies_renewed_in_two_parts_equal_eddies_renewed_at_once() {
        let f = Fluctuation::new(11);
        let life = |p: usize| (p != 3).then(|| 0.01 * (1 + p % 4) as f64);
        let (mut whole, mut even, mut odd) = (Eddies::new(10), Eddies::new(10), Eddies::new(10));
        for step in 0..5 {
            let t = 0.013 * step as f64;
            whole.renew(&f, t, life);
            even.renew_listed(&f, t, (0..10).step_by(2).map(|p| (p, p)), life);
            odd.renew_listed(&f, t, (1..10).step_by(2).map(|p| (p, p)), life);
            for p in 0..10 {
                let (from, to) = if p % 2 == 0 {
                    (&even, &mut odd)
                } else {
                    (&odd, &mut even)
                };
                let (n, e) = (from.numbers()[p], from.ends()[p]);
                to.adopt(&f, p, n, e);
            }
        }
        assert_eq!(whole, even);
        assert_eq!(whole, odd);
    }
}

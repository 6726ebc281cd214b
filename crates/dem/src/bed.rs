//! The initial bed (paper §3.4, docs/physics.md §6): grains on the nodes of a 3-D grid, classes
//! mixed at random in the given counts, positions jittered at random without overlap, then
//! settled under gravity in still water until the bed is at rest.

use crate::fluid::QuiescentFluid;
use crate::particles::{ParticleClass, ParticleState};
use crate::world::{StepError, World};
use crate::Vec3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

/// How the grid of nodes is laid out over the flume section.
#[derive(Clone, Debug, PartialEq)]
pub struct GridLayout {
    /// Number of grains of each class (the paper: 8017, 1047, 286).
    pub counts: Vec<usize>,
    /// Streamwise length L of the domain, m (nodes fill [0, L)).
    pub length: f64,
    /// Width W between the side walls, m (nodes fill [0, W]).
    pub width: f64,
    /// Clearance between neighbouring grains at their nodes, as a fraction of the diameter.
    pub gap: f64,
    /// How much of the free space around a grain in its node the random offset may use, in
    /// [0, 1]; 1 lets a grain touch its node's boundary.
    pub jitter: f64,
    /// Seed of the class shuffle and the offsets.
    pub seed: u64,
}

/// Places grains on a grid whose node spacing fits the largest grain. A node takes one grain;
/// a node whose grain is small enough to fit k³ times takes up to k³ consecutive grains of
/// that class from the shuffled sequence, on a k × k × k sub-grid, so that a bed of mostly
/// small grains is not stretched into a tall column. Each grain stays inside its own
/// (sub-)node, so no two grains overlap and none crosses a wall or the periodic boundary.
/// The grains are numbered along the curve of [`grain_order`], not node by node.
pub fn grid_bed(classes: &[ParticleClass], layout: &GridLayout) -> Result<ParticleState, String> {
    check_layout(classes, layout)?;
    let grid = Grid::of(classes, layout)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(layout.seed);
    let sequence = shuffled_classes(&layout.counts, &mut rng);
    let mut state = ParticleState::default();
    let mut next = 0usize;
    let mut index = 0usize;
    while next < sequence.len() {
        fill_node(&grid, index, classes, &sequence, &mut next, &mut rng, &mut state);
        index += 1;
    }
    Ok(state.renumbered(&grain_order(&state, classes)))
}

/// Refuses a layout with a count per class other than one, a jitter outside [0, 1] or a
/// negative gap.
fn check_layout(classes: &[ParticleClass], layout: &GridLayout) -> Result<(), String> {
    if layout.counts.len() != classes.len() {
        return Err(format!(
            "{} counts given for {} classes",
            layout.counts.len(),
            classes.len()
        ));
    }
    if !(0.0..=1.0).contains(&layout.jitter) || layout.gap < 0.0 {
        return Err(format!(
            "jitter {} must be in [0, 1] and gap {} non-negative",
            layout.jitter, layout.gap
        ));
    }
    Ok(())
}

/// The grid of nodes over the flume section, filled x first, then z, then upwards in y.
struct Grid {
    /// Nodes along x.
    nx: usize,
    /// Nodes along z.
    nz: usize,
    /// A node's size, m: L/nx, the spacing, W/nz.
    node: Vec3,
    /// The clearance between neighbouring grains, as a fraction of the diameter.
    gap: f64,
    /// How much of the free space around a grain in its (sub-)node its offset may use.
    jitter: f64,
}

impl Grid {
    /// The grid whose node spacing is the largest diameter times 1 + gap, as many whole
    /// nodes as fit the domain's length and width; an error where not one fits.
    fn of(classes: &[ParticleClass], layout: &GridLayout) -> Result<Self, String> {
        let d_max = classes.iter().map(|c| c.diameter).fold(0.0, f64::max);
        let spacing = d_max * (1.0 + layout.gap);
        let nx = (layout.length / spacing).floor() as usize;
        let nz = (layout.width / spacing).floor() as usize;
        if nx == 0 || nz == 0 {
            return Err(format!(
                "the domain {} m × {} m is smaller than one grid node of {spacing:.4} m (largest diameter plus gap)",
                layout.length, layout.width
            ));
        }
        Ok(Grid {
            nx,
            nz,
            node: Vec3::new(layout.length / nx as f64, spacing, layout.width / nz as f64),
            gap: layout.gap,
            jitter: layout.jitter,
        })
    }
}

/// The class of each grain of `counts` (so many of class 0, then of class 1, …) in an order
/// shuffled with `rng`.
fn shuffled_classes(counts: &[usize], rng: &mut rand_chacha::ChaCha8Rng) -> Vec<u16> {
    let mut sequence: Vec<u16> = counts
        .iter()
        .enumerate()
        .flat_map(|(c, &n)| std::iter::repeat_n(c as u16, n))
        .collect();
    sequence.shuffle(rng);
    sequence
}

/// Places into node number `index` of `grid` the grains of `sequence` from `next` on: the
/// next grain, and after it up to k³ − 1 more of its class where k of them (diameter times
/// 1 + the grid's gap) fit along the node's shortest side, one per cell of a k × k × k sub-grid, each
/// offset at random (`rng`) within its cell's free space. Advances `next` past them.
fn fill_node(
    grid: &Grid,
    index: usize,
    classes: &[ParticleClass],
    sequence: &[u16],
    next: &mut usize,
    rng: &mut rand_chacha::ChaCha8Rng,
    state: &mut ParticleState,
) {
    let (nx, nz, node) = (grid.nx, grid.nz, grid.node);
    let (ix, iz, iy) = (index % nx, (index / nx) % nz, index / (nx * nz));
    let corner = Vec3::new(ix as f64 * node.x, iy as f64 * node.y, iz as f64 * node.z);
    let c = sequence[*next];
    let d = classes[c as usize].diameter;
    let k = ((node.min() / (d * (1.0 + grid.gap))).floor() as usize).max(1);
    let sub = node / k as f64;
    for s in 0..k * k * k {
        if *next >= sequence.len() || sequence[*next] != c {
            break;
        }
        let cell = Vec3::new((s % k) as f64, (s / (k * k)) as f64, ((s / k) % k) as f64);
        let free = (sub - Vec3::repeat(d)) * (0.5 * grid.jitter);
        let offset = Vec3::new(
            rng.gen_range(-1.0..=1.0),
            rng.gen_range(-1.0..=1.0),
            rng.gen_range(-1.0..=1.0),
        );
        let centre = corner + (cell + Vec3::repeat(0.5)).component_mul(&sub);
        state.push(c, centre + offset.component_mul(&free));
        *next += 1;
    }
}

/// The order in which a bed's grains are best numbered: along a Morton curve (see
/// [`curve_order`]) through cells the size of the smallest grain. Numbered so, a grain's
/// contacts are mostly with grains of nearby numbers, whose records lie near its own in
/// memory. On the settled reference bed (`sheetflow bench`) the median number distance of a
/// contact falls from 468 (the grid's order) to 12, the first-level data cache misses of a
/// step by 22 % (valgrind's cachegrind), and the time of a step by 1–3 %; a bed too large for
/// the caches gains more. The order changes no physics, only the order of the force sums, and
/// so the last bits.
pub fn grain_order(state: &ParticleState, classes: &[ParticleClass]) -> Vec<usize> {
    let cell = classes.iter().map(|c| c.diameter).fold(f64::INFINITY, f64::min);
    curve_order(&state.position, cell)
}

/// The points in the order of a Morton (Z-order) curve through cubic cells of side `cell`
/// (m) from the points' lowest corner: `order[k]` is the point that comes k-th. Points of one
/// cell keep their order. A curve that visits the cells of each 2 × 2 × 2 block before the
/// next block, at every scale, keeps most neighbours near each other in the order.
pub fn curve_order(positions: &[Vec3], cell: f64) -> Vec<usize> {
    /// Bits per axis of a cell index: 2²¹ cells, so that three fit a `u64`.
    const BITS: u32 = 21;
    let low = positions.iter().fold(Vec3::repeat(f64::INFINITY), |l, p| l.inf(p));
    let spread = |c: f64| -> u64 {
        // The bits of the cell index, two zeros after each (the classic bit spreading).
        let mut x = (c.max(0.0) as u64).min((1 << BITS) - 1);
        x = (x | x << 32) & 0x1f00000000ffff;
        x = (x | x << 16) & 0x1f0000ff0000ff;
        x = (x | x << 8) & 0x100f00f00f00f00f;
        x = (x | x << 4) & 0x10c30c30c30c30c3;
        (x | x << 2) & 0x1249249249249249
    };
    let key = |p: &Vec3| {
        let c = (p - low) / cell;
        spread(c.x) | spread(c.y) << 1 | spread(c.z) << 2
    };
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by_key(|&k| key(&positions[k]));
    order
}

/// When a bed counts as settled, and how long to try.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleCriteria {
    /// The bed is at rest when the root-mean-square translational grain speed
    /// √(Σ m v² / Σ m) falls below this, m/s (see [`rms_speed`]).
    pub rms_speed: f64,
    /// Give up after this much simulated time, s.
    pub max_time: f64,
    /// Test the criterion every this much simulated time, s.
    pub check_interval: f64,
}

/// The outcome of settling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settled {
    /// Simulated time it took, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Final root-mean-square speed, m/s.
    pub rms_speed: f64,
}

/// Why a bed did not settle.
#[derive(Debug, thiserror::Error)]
pub enum SettleError {
    /// The run itself failed.
    #[error(transparent)]
    Step(#[from] StepError),
    /// The bed still moved when the time ran out.
    #[error("the bed did not settle within {max_time} s of simulated time: the rms translational grain speed is still {rms_speed:.3e} m/s, above the threshold {threshold:.1e} m/s; raise the settling time limit, or add background damping for a dry bed")]
    NotSettled {
        /// The time limit, s.
        max_time: f64,
        /// The rms speed reached, m/s.
        rms_speed: f64,
        /// The threshold, m/s.
        threshold: f64,
    },
}

/// The root-mean-square translational grain speed √(Σ m v² / Σ m) of a world, m/s.
///
/// Rotation is left out on purpose: without rolling or twisting resistance nothing damps a
/// grain's spin about the axis through its contact points, and a surface grain resting on two
/// others may spin in place for ever without moving the bed.
pub fn rms_speed(world: &World) -> f64 {
    let s = world.state();
    let c = world.class_constants();
    let (mut mass, mut momentum2) = (0.0, 0.0);
    for (v, &k) in s.velocity.iter().zip(&s.class) {
        let m = c[k as usize].mass;
        mass += m;
        momentum2 += m * v.norm_squared();
    }
    (momentum2 / mass).sqrt()
}

/// Runs `world` in still water until it is at rest. `progress` is called at every check
/// with the world and its current rms speed.
pub fn settle(
    world: &mut World,
    criteria: &SettleCriteria,
    mut progress: impl FnMut(&World, f64),
) -> Result<Settled, SettleError> {
    let dt = world.config().dt;
    let per_check = ((criteria.check_interval / dt).round() as u64).max(1);
    let start = (world.time(), world.steps());
    loop {
        world.run(per_check, &QuiescentFluid)?;
        let speed = rms_speed(world);
        progress(world, speed);
        if speed < criteria.rms_speed {
            return Ok(Settled {
                time: world.time() - start.0,
                steps: world.steps() - start.1,
                rms_speed: speed,
            });
        }
        if world.time() - start.0 >= criteria.max_time {
            return Err(SettleError::NotSettled {
                max_time: criteria.max_time,
                rms_speed: speed,
                threshold: criteria.rms_speed,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbour::minimum_image;
    use crate::particles::Material;

    fn classes() -> Vec<ParticleClass> {
        let m = Material {
            youngs_modulus: 5e5,
            poisson_ratio: 0.3,
        };
        [("small", 5.15e-3), ("middle", 9.88e-3), ("large", 15.6e-3)]
            .iter()
            .map(|&(n, d)| ParticleClass {
                name: n.into(),
                diameter: d,
                density: 1318.0,
                material: m,
                rotates: true,
            })
            .collect()
    }

    /// The curve takes the eight cells of each 2 × 2 × 2 block of cells before any cell of
    /// another block (and so on at every scale), and the points of one cell in their order.
    /// Points at the centres of a seeded shuffle of the cells of a 4 × 4 × 4 grid, then two
    /// more in the first cell.
    #[test]
    fn the_curve_takes_blocks_of_cells_whole() {
        let mut cells: Vec<[usize; 3]> = (0..64).map(|k| [k % 4, (k / 4) % 4, k / 16]).collect();
        cells.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        cells.extend([[0, 0, 0], [0, 0, 0]]);
        let points: Vec<Vec3> = cells
            .iter()
            .map(|c| Vec3::new(c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5))
            .collect();
        let order = curve_order(&points, 1.0);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..66).collect::<Vec<_>>(), "a permutation");
        let first: Vec<usize> = (0..66).filter(|&k| cells[k] == [0, 0, 0]).collect();
        assert_eq!(order[..3], first[..], "the first cell's points first, in their order");
        for (chunk, eight) in order[2..].chunks(8).enumerate() {
            let blocks: std::collections::BTreeSet<[usize; 3]> =
                eight.iter().map(|&k| cells[k].map(|c| c / 2)).collect();
            assert_eq!(blocks.len(), 1, "chunk {chunk} of eight spans the blocks {blocks:?}");
        }
    }

    /// The grid holds the requested counts, with no overlap between any two grains
    /// (periodic in x) and every grain inside the walls.
    #[test]
    fn grid_bed_has_the_counts_and_no_overlap() {
        let layout = GridLayout {
            counts: vec![800, 100, 30],
            length: 0.1,
            width: 0.05,
            gap: 0.05,
            jitter: 1.0,
            seed: 3,
        };
        let cl = classes();
        let s = grid_bed(&cl, &layout).unwrap();
        for (c, &n) in layout.counts.iter().enumerate() {
            assert_eq!(s.class.iter().filter(|&&k| k as usize == c).count(), n);
        }
        let r = |p: usize| cl[s.class[p] as usize].diameter / 2.0;
        for i in 0..s.len() {
            let p = s.position[i];
            assert!(p.x - r(i) >= -1e-12 && p.x + r(i) <= 0.1 + 1e-12);
            assert!(p.z - r(i) >= -1e-12 && p.z + r(i) <= 0.05 + 1e-12 && p.y - r(i) >= -1e-12);
            for j in i + 1..s.len() {
                let d = minimum_image(s.position[j] - p, Some(0.1)).norm();
                assert!(d >= r(i) + r(j), "grains {i} and {j} overlap");
            }
        }
    }

    /// The same seed gives the same bed; another seed another.
    #[test]
    fn grid_bed_is_seeded() {
        let layout = GridLayout {
            counts: vec![50, 10, 5],
            length: 0.1,
            width: 0.05,
            gap: 0.05,
            jitter: 1.0,
            seed: 1,
        };
        let a = grid_bed(&classes(), &layout).unwrap();
        assert_eq!(a, grid_bed(&classes(), &layout).unwrap());
        let b = grid_bed(&classes(), &GridLayout { seed: 2, ..layout }).unwrap();
        assert_ne!(a.position, b.position);
    }
}

//! Summary statistics of a bed: what a run reports about the grains it holds.

use dem::neighbour::minimum_image;
use dem::World;
use serde::Serialize;

/// One class's share of the bed.
#[derive(Clone, Debug, Serialize)]
pub struct ClassStats {
    /// Class name.
    pub name: String,
    /// Number of grains.
    pub count: usize,
    /// Mean centre height, m.
    pub mean_height: f64,
}

/// Summary of a bed.
#[derive(Clone, Debug, Serialize)]
pub struct BedStats {
    /// Number of grains.
    pub particles: usize,
    /// Per class.
    pub classes: Vec<ClassStats>,
    /// The bed surface estimate 2⟨y⟩, m.
    pub surface_height: f64,
    /// Solid volume over L W · 2⟨y⟩.
    pub solid_fraction: f64,
    /// Grain–grain contacts per grain.
    pub contacts_per_grain: f64,
    /// Listed neighbour pairs per grain.
    pub pairs_per_grain: f64,
    /// The largest overlap over the smaller diameter, among all contacts (walls included).
    pub max_overlap_fraction: f64,
    /// The mean overlap over the smaller diameter, among grain–grain contacts.
    pub mean_overlap_fraction: f64,
}

/// Computes the statistics of `world`, a bed in a flume of length `length` and width `width`.
pub fn bed_stats(world: &World, length: f64, width: f64) -> BedStats {
    let s = world.state();
    let k = world.class_constants();
    let n = s.len();
    let mean_y = s.position.iter().map(|p| p.y).sum::<f64>() / n.max(1) as f64;
    let volume: f64 = s
        .class
        .iter()
        .map(|&c| dem::particles::A3 * (2.0 * k[c as usize].radius).powi(3))
        .sum();
    let classes = world
        .classes()
        .iter()
        .enumerate()
        .map(|(c, class)| {
            let ys: Vec<f64> = (0..n)
                .filter(|&p| s.class[p] as usize == c)
                .map(|p| s.position[p].y)
                .collect();
            ClassStats {
                name: class.name.clone(),
                count: ys.len(),
                mean_height: ys.iter().sum::<f64>() / ys.len().max(1) as f64,
            }
        })
        .collect();
    let nl = world.neighbours();
    let period = world.config().domain.periodic_length;
    let (mut contacts, mut sum, mut max) = (0usize, 0.0, 0.0f64);
    for q in 0..nl.len() {
        let (i, j) = (nl.owner[q] as usize, nl.partner[q] as usize);
        let (ri, rj) = (k[s.class[i] as usize].radius, k[s.class[j] as usize].radius);
        let overlap = ri + rj - minimum_image(s.position[j] - s.position[i], period).norm();
        if overlap > 0.0 {
            contacts += 1;
            sum += overlap / (2.0 * ri.min(rj));
            max = max.max(overlap / (2.0 * ri.min(rj)));
        }
    }
    for (p, x) in s.position.iter().enumerate() {
        let r = k[s.class[p] as usize].radius;
        for wall in &world.config().domain.walls {
            max = max.max((r - wall.distance(x)) / (2.0 * r));
        }
    }
    BedStats {
        particles: n,
        classes,
        surface_height: 2.0 * mean_y,
        solid_fraction: volume / (length * width * 2.0 * mean_y),
        contacts_per_grain: 2.0 * contacts as f64 / n.max(1) as f64,
        pairs_per_grain: nl.len() as f64 / n.max(1) as f64,
        max_overlap_fraction: max,
        mean_overlap_fraction: sum / contacts.max(1) as f64,
    }
}

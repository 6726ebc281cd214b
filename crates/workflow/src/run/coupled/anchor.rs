//! Where the fluid meets the bed: the settled bed's surface, the column's bottom placed
//! `coupling.bottom_offset` d below it by `coupling.anchor`, and what a grain below the
//! column's first centre feels (docs/physics.md §5).

use crate::case::{AnchorName, Case, CouplingMode, FlowSpec};
use coupling::exchange::NearBed;
use dem::{Vec3, World};

/// The column's bottom in the DEM's y, placed so that its first grid point lies
/// `bottom_offset` reference diameters d below the bed surface, the mean centre height of the
/// highest grain of each `surface_patch` d_m square of the bed's plan: the first cell centre
/// (`first_centre` m above the bottom) or the bottom itself, as `coupling.anchor` says
/// (docs/physics.md §5).
pub fn column_bottom(case: &Case, world: &World, first_centre: f64) -> f64 {
    bottom_below(case, bed_surface(case, world), first_centre)
}

/// The one-way column's bottom below the bed surface `surface` (m) for a first cell centre
/// `first_centre` m above it ([`column_bottom`]).
pub(super) fn bottom_below(case: &Case, surface: f64, first_centre: f64) -> f64 {
    let first_point = surface - case.coupling.bottom_offset * case.reference_diameter();
    match case.coupling.anchor {
        AnchorName::FirstCentre => first_point - first_centre,
        AnchorName::Wall => first_point,
    }
}

/// What a one-way grain below the column's first cell centre feels, as `coupling.anchor`
/// says: still fluid, or the rough wall's log layer down to its zero z₀ = C_s k_s/E
/// (docs/physics.md §5). A two-way grain sees the cells through the bed instead.
pub fn near_bed(case: &Case) -> NearBed {
    match (case.coupling.anchor, case.coupling.mode, &case.flow) {
        (AnchorName::Wall, CouplingMode::OneWay, Some(flow)) => NearBed::LogLayer {
            z0: crate::run::flow::log_law_zero(case, flow),
        },
        _ => NearBed::Still,
    }
}

/// The plane a two-way run's bed shear is taken on, m in the DEM's y: where the one-way
/// column of the same case on the same bed has its wall, so that both report the stress on
/// one plane (docs/physics.md §8).
pub(super) fn shear_plane(case: &Case, flow: &FlowSpec, surface: f64) -> f64 {
    bottom_below(
        case,
        surface,
        crate::run::flow::build_column(case, flow).grid().centres[0],
    )
}

/// The bed surface of `world` in the DEM's y, m: the mean centre height of the highest grain
/// of each `coupling.surface_patch` d_m square of the bed's plan ([`surface_elevation`]).
pub fn bed_surface(case: &Case, world: &World) -> f64 {
    let patch = case.coupling.surface_patch * case.mean_diameter();
    surface_elevation(&world.state().position, case.domain.length, case.domain.width, patch)
}

/// The column of a run on `world`'s bed, and its bottom in the DEM's y (m). One-way, the
/// case's column over the bed, its first centre `coupling.bottom_offset` d below the surface
/// grains ([`column_bottom`]); two-way, the column through the bed from the bed wall at
/// y = 0 ([`crate::run::flow::build_bed_column`]), built on the bed surface `surface` (m).
pub(super) fn column_on(case: &Case, flow: &FlowSpec, world: &World, surface: f64) -> (column::Column, f64) {
    match case.coupling.mode {
        CouplingMode::OneWay => {
            let column = crate::run::flow::build_column(case, flow);
            let bottom = column_bottom(case, world, column.grid().centres[0]);
            (column, bottom)
        }
        CouplingMode::TwoWay => (crate::run::flow::build_bed_column(case, flow, surface), 0.0),
    }
}

/// The mean centre height (m) of the surface grains of a bed of plan `length` × `width` (m,
/// x periodic from 0, z from 0): the plan is cut into the whole number of squares of side
/// nearest `patch` (m) that tile it, and each square that holds a grain centre gives its
/// highest one. A grain resting on the surface then moves the mean by its own height over
/// the number of squares, where a "within a layer of the highest" rule moves by a diameter.
pub fn surface_elevation(positions: &[Vec3], length: f64, width: f64, patch: f64) -> f64 {
    let nx = ((length / patch).round() as usize).max(1);
    let nz = ((width / patch).round() as usize).max(1);
    let mut highest = vec![f64::NEG_INFINITY; nx * nz];
    for p in positions {
        let i = ((p.x.rem_euclid(length) / length * nx as f64) as usize).min(nx - 1);
        let k = ((p.z / width * nz as f64).max(0.0) as usize).min(nz - 1);
        highest[i * nz + k] = highest[i * nz + k].max(p.y);
    }
    let tops: Vec<f64> = highest.into_iter().filter(|y| y.is_finite()).collect();
    tops.iter().sum::<f64>() / tops.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    //! The bed surface that places the column, on constructed beds whose answer is known to
    //! round-off (1e-12 m: sums of a few dozen heights of order 1e-2 m), and the two
    //! anchorings of the column's first grid point (exact to round-off, 1e-15 m).

    use super::*;

    /// A flat top layer: one grain at height `top` in the middle of each of nx × nz squares
    /// of side `side`, over a buried layer 5 mm lower.
    fn layered(nx: usize, nz: usize, side: f64, top: f64) -> Vec<Vec3> {
        let mut grains = Vec::new();
        for i in 0..nx {
            for k in 0..nz {
                let (x, z) = ((i as f64 + 0.5) * side, (k as f64 + 0.5) * side);
                grains.push(Vec3::new(x, top, z));
                grains.push(Vec3::new(x, top - 5e-3, z));
            }
        }
        grains
    }

    /// The two anchorings of the paper's first grid point, d/4 below the surface grains: the
    /// first cell centre there puts the column's bottom a further first centre lower; the wall
    /// there puts the bottom itself d/4 below, with the log layer from z₀ = k_s/30 (C_s = E/30)
    /// to the first centre. Exact to round-off (1e-15 m).
    #[test]
    fn the_anchoring_places_the_first_centre_or_the_wall_at_d_over_4() {
        let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        let anchored = |value: &str| {
            let text = quick.replacen(
                "mode = \"one-way\"",
                &format!("mode = \"one-way\"\nanchor = \"{value}\""),
                1,
            );
            Case::parse(&text).unwrap()
        };
        let (centre, wall) = (anchored("first-centre"), anchored("wall"));
        let (surface, first_centre) = (0.02, 5.1e-3);
        let d4 = 0.25 * centre.reference_diameter();
        assert!((bottom_below(&centre, surface, first_centre) - (surface - d4 - first_centre)).abs() < 1e-15);
        assert!((bottom_below(&wall, surface, first_centre) - (surface - d4)).abs() < 1e-15);
        assert_eq!(near_bed(&centre), NearBed::Still);
        let NearBed::LogLayer { z0 } = near_bed(&wall) else {
            panic!("the wall anchoring gives the log layer");
        };
        assert!((z0 - wall.mean_diameter() / 30.0).abs() < 1e-15, "{z0}");
    }

    #[test]
    fn a_flat_surface_is_its_top_layer() {
        let bed = layered(6, 4, 0.01, 0.03);
        assert!((surface_elevation(&bed, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
    }

    /// Regression: the surface grains were those within d_m of the single highest centre,
    /// so one grain resting on the bed lifted the column by most of a diameter. Now it lifts
    /// the surface by its height above the layer over the number of squares (24 here).
    #[test]
    fn one_protruding_grain_moves_the_surface_by_its_share() {
        let mut bed = layered(6, 4, 0.01, 0.03);
        bed.push(Vec3::new(0.025, 0.03 + 0.012, 0.015));
        let surface = surface_elevation(&bed, 0.06, 0.04, 0.01);
        assert!((surface - (0.03 + 0.012 / 24.0)).abs() < 1e-12, "{surface}");
    }

    /// Grains whose x lies past the periodic length count in the square they wrap into; a
    /// square with no grain is left out of the mean rather than counted as zero.
    #[test]
    fn wrapped_grains_count_and_empty_squares_do_not() {
        let mut bed = layered(6, 4, 0.01, 0.03);
        bed.retain(|p| !(p.x < 0.01 && p.z < 0.01));
        bed.push(Vec3::new(0.065, 0.03, 0.005));
        assert!((surface_elevation(&bed, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
        let sparse = vec![Vec3::new(0.005, 0.02, 0.005), Vec3::new(0.055, 0.04, 0.035)];
        assert!((surface_elevation(&sparse, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
    }
}

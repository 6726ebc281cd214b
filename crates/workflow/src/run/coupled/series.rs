//! What a coupled run writes as it goes, row by row: `series.csv` (per class, the mean
//! centre height, its rise, the transport rate and the top layer's speed; the kinetic
//! energy, the bed shear and the share asleep), `fluid.csv` (the column's profile) and, two-way,
//! the column's fluid fraction. Each file is appended to and synced, so a resumed run cuts it
//! back to its checkpoint's length and goes on.

use anyhow::{Context, Result};
use coupling::coupler::{Coupler, FluidSolver};
use dem::World;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// The two-way column's fluid fraction per cell at each output (time, phase, cell, height
/// above the column's bottom, α).
pub const FLUID_FRACTION_CSV: &str = "column-fluid-fraction.csv";

/// Mean centre height per class, m.
pub(super) fn class_heights(world: &World) -> Vec<f64> {
    let s = world.state();
    let n = world.classes().len();
    let (mut sum, mut count) = (vec![0.0; n], vec![0usize; n]);
    for (x, &c) in s.position.iter().zip(&s.class) {
        sum[c as usize] += x.y;
        count[c as usize] += 1;
    }
    sum.iter().zip(&count).map(|(s, &c)| s / c.max(1) as f64).collect()
}

/// Appends `text` to the file `path`, writing `header` first where the file is new, and
/// syncs it.
pub(super) fn append(path: &Path, header: &str, text: &str) -> Result<()> {
    let new = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    if new {
        f.write_all(header.as_bytes())?;
    }
    f.write_all(text.as_bytes())?;
    f.sync_data()?;
    Ok(())
}

/// Per class, what series.csv records of the bed: the mean centre height (m), the volume
/// transport rate per unit plan area `area` (m²/s, A₃ d³ u summed over the grains), and the
/// mean speed of the top layer (m/s; grains whose centre lies within the largest diameter of
/// the highest).
pub(super) struct ClassStatistics {
    height: Vec<f64>,
    transport: Vec<f64>,
    top_speed: Vec<f64>,
    /// The share of the grains asleep, where sleeping is on (`[sleep]`).
    pub(super) asleep: Option<f64>,
}

impl ClassStatistics {
    /// The statistics of `world`'s `n` classes over the plan area `area` (m²).
    pub(super) fn of(world: &World, n: usize, area: f64) -> Self {
        let s = world.state();
        let k = world.class_constants();
        let (mut height, mut count, mut transport) = (vec![0.0; n], vec![0usize; n], vec![0.0; n]);
        for ((x, v), &c) in s.position.iter().zip(&s.velocity).zip(&s.class) {
            let c = c as usize;
            height[c] += x.y;
            count[c] += 1;
            transport[c] += dem::particles::A3 * (2.0 * k[c].radius).powi(3) * v.x / area;
        }
        let d3 = k.iter().map(|c| 2.0 * c.radius).fold(0.0, f64::max);
        let top = s.position.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
        let (mut speed, mut in_top) = (vec![0.0; n], vec![0usize; n]);
        for ((x, v), &c) in s.position.iter().zip(&s.velocity).zip(&s.class) {
            if x.y > top - d3 {
                speed[c as usize] += v.norm();
                in_top[c as usize] += 1;
            }
        }
        ClassStatistics {
            height: height.iter().zip(&count).map(|(h, &c)| h / c.max(1) as f64).collect(),
            transport,
            top_speed: speed.iter().zip(&in_top).map(|(v, &c)| v / c.max(1) as f64).collect(),
            asleep: (!world.sleep_state().asleep.is_empty())
                .then(|| world.sleep_state().sleepers() as f64 / s.len().max(1) as f64),
        }
    }
}

/// series.csv's header for the classes `names`, with the share of grains asleep last where
/// `sleeping`.
pub(super) fn series_header(names: &[String], sleeping: bool) -> String {
    let mut header = String::from("time_s,phase_deg,exchange,kinetic_energy_J");
    for name in names {
        let _ = write!(header, ",height_{name}_m,rise_{name}_m,transport_{name}_m2_s");
    }
    header.push_str(",bed_shear_Pa");
    for name in names {
        let _ = write!(header, ",top_speed_{name}_m_s");
    }
    if sleeping {
        header.push_str(",asleep_fraction");
    }
    header.push('\n');
    header
}

/// One row of series.csv at (time s, phase °, exchange): the kinetic energy (J), each
/// class's height, rise from `initial` (m) and transport, the bed shear (Pa; nan where the
/// fluid reports none), each class's top-layer speed and, where sleeping is on, the share of
/// grains asleep.
pub(super) fn series_row(
    (time, phase, e): (f64, f64, u64),
    kinetic: f64,
    stats: &ClassStatistics,
    initial: &[f64],
    bed_shear: Option<f64>,
) -> String {
    let mut row = format!("{time:.9},{phase:.3},{e},{kinetic:.9e}");
    for ((h, h0), q) in stats.height.iter().zip(initial).zip(&stats.transport) {
        let _ = write!(row, ",{h:.9e},{:.9e},{q:.9e}", h - h0);
    }
    match bed_shear {
        Some(tau) => {
            let _ = write!(row, ",{tau:.9e}");
        }
        None => row.push_str(",nan"),
    }
    for v in &stats.top_speed {
        let _ = write!(row, ",{v:.9e}");
    }
    if let Some(a) = stats.asleep {
        let _ = write!(row, ",{a:.6}");
    }
    row.push('\n');
    row
}

/// The fluid's profile rows (fluid.csv) and, in a two-way run, its cells' fluid fraction.
pub(super) fn write_profile_rows<F: FluidSolver>(
    out: &Path,
    coupler: &Coupler<F>,
    time: f64,
    phase: f64,
) -> Result<()> {
    let p = coupler.profile();
    let mut rows = String::new();
    for (i, y) in p.centres.iter().enumerate() {
        let _ = writeln!(rows, "{time:.9},{phase:.3},{i},{y:.6e},{:.9e},{:.9e}", p.u[i], p.k[i]);
    }
    append(
        &out.join("fluid.csv"),
        "time_s,phase_deg,cell,y_above_bottom_m,u_m_s,k_m2_s2\n",
        &rows,
    )?;
    let alpha = coupler.fluid_fraction();
    if !alpha.is_empty() {
        let mut rows = String::new();
        for (i, y) in p.centres.iter().enumerate() {
            let _ = writeln!(rows, "{time:.9},{phase:.3},{i},{y:.6e},{:.9e}", alpha[i]);
        }
        append(
            &out.join(FLUID_FRACTION_CSV),
            "time_s,phase_deg,cell,y_above_bottom_m,fluid_fraction\n",
            &rows,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    //! series.csv's header and row on constructed statistics, exact text.

    use super::*;

    /// Two classes: the row holds each class's height, rise and transport in the header's
    /// order, the bed shear or nan, and the top-layer speeds.
    #[test]
    fn a_series_row_follows_its_header() {
        let names = ["small".to_string(), "large".to_string()];
        let header = series_header(&names, false);
        assert_eq!(
            header,
            "time_s,phase_deg,exchange,kinetic_energy_J,height_small_m,rise_small_m,transport_small_m2_s,\
             height_large_m,rise_large_m,transport_large_m2_s,bed_shear_Pa,top_speed_small_m_s,top_speed_large_m_s\n"
        );
        let stats = ClassStatistics {
            height: vec![0.02, 0.03],
            transport: vec![1e-5, 2e-5],
            top_speed: vec![0.5, 0.25],
            asleep: None,
        };
        let row = series_row((0.125, 9.0, 50), 1e-3, &stats, &[0.01, 0.04], Some(8.0));
        assert_eq!(
            row,
            "0.125000000,9.000,50,1.000000000e-3,2.000000000e-2,1.000000000e-2,1.000000000e-5,\
             3.000000000e-2,-1.000000000e-2,2.000000000e-5,8.000000000e0,5.000000000e-1,2.500000000e-1\n"
        );
        assert_eq!(header.split(',').count(), row.split(',').count());
        let row = series_row((0.125, 9.0, 50), 1e-3, &stats, &[0.01, 0.04], None);
        assert!(row.contains(",nan,"), "{row}");
        let sleeping = ClassStatistics {
            asleep: Some(0.25),
            ..stats
        };
        let row = series_row((0.125, 9.0, 50), 1e-3, &sleeping, &[0.01, 0.04], None);
        assert!(row.ends_with(",0.250000\n"), "{row}");
        let header = series_header(&names, true);
        assert!(header.ends_with(",asleep_fraction\n"), "{header}");
        assert_eq!(header.split(',').count(), row.split(',').count());
    }
}

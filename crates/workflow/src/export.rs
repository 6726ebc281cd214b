//! `sheetflow export vtk RUN_DIR`: a run folder as files ParaView opens (XML VTK written
//! with vtkio), under `RUN_DIR/vtk/`:
//!
//! - `particles_<exchange>.vtu` per snapshot: the grains as points (with vertex cells) with
//!   `diameter` (m), `class`, `velocity` (m/s), `angular_velocity` (rad/s) and
//!   `force_magnitude` (N); ParaView's Glyph filter with a sphere, scale by `diameter`,
//!   factor 1, draws them at true size;
//! - `fluid_<exchange>.vtu`: the fluid column's profile at that time as a polyline at the
//!   flume's mid-width, with `u` (m/s) and `k` (m²/s²);
//! - `walls.vtu`: the bed (y = 0) and the side walls (z = 0, z = W) as quads;
//! - `series.pvd`: the time series of all three (open it in ParaView).

use crate::case::Case;
use crate::snapshots;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

/// What an export wrote.
#[derive(Clone, Debug)]
pub struct Exported {
    /// The folder of the files.
    pub dir: PathBuf,
    /// Snapshots exported.
    pub snapshots: usize,
    /// The series file.
    pub series: PathBuf,
}

fn write_vtu(path: &Path, piece: UnstructuredGridPiece) -> Result<()> {
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(piece),
    };
    let partial = path.with_extension("partial.vtu");
    vtk.export(&partial)
        .with_context(|| format!("writing {}", partial.display()))?;
    std::fs::rename(&partial, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn cells(kind: CellType, groups: &[Vec<u64>]) -> Cells {
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    for g in groups {
        connectivity.extend_from_slice(g);
        offsets.push(connectivity.len() as u64);
    }
    Cells {
        cell_verts: VertexNumbers::XML { connectivity, offsets },
        types: vec![kind; groups.len()],
    }
}

/// The particles of one snapshot.
fn particles_piece(s: &snapshots::Snapshot) -> Result<UnstructuredGridPiece> {
    let n = s.header.particles;
    let field = |name: &str| s.field(name).with_context(|| format!("the snapshot has no {name}"));
    let interleave = |f: &[Vec<f64>; 3]| -> Vec<f64> { (0..n).flat_map(|i| [f[0][i], f[1][i], f[2][i]]).collect() };
    let (x, v, w, f) = (
        field("position")?,
        field("velocity")?,
        field("angular_velocity")?,
        field("force")?,
    );
    let diameter: Vec<f64> = s.class.iter().map(|&c| s.header.diameters[c as usize]).collect();
    let class: Vec<i32> = s.class.iter().map(|&c| c as i32).collect();
    let force: Vec<f64> = (0..n)
        .map(|i| (f[0][i] * f[0][i] + f[1][i] * f[1][i] + f[2][i] * f[2][i]).sqrt())
        .collect();
    Ok(UnstructuredGridPiece {
        points: interleave(x).into(),
        cells: cells(CellType::Vertex, &(0..n as u64).map(|i| vec![i]).collect::<Vec<_>>()),
        data: Attributes {
            point: vec![
                Attribute::scalars("diameter", 1).with_data(diameter),
                Attribute::scalars("class", 1).with_data(class),
                Attribute::vectors("velocity").with_data(interleave(v)),
                Attribute::vectors("angular_velocity").with_data(interleave(w)),
                Attribute::scalars("force_magnitude", 1).with_data(force),
            ],
            cell: vec![],
        },
    })
}

/// One cell of a written profile: y above the column's bottom (m), u (m/s), k (m²/s²).
pub type ProfileRow = (f64, f64, f64);

/// The profiles of fluid.csv, by time as written (to 9 decimals).
pub fn fluid_profiles(path: &Path) -> Result<BTreeMap<String, Vec<ProfileRow>>> {
    let mut out: BTreeMap<String, Vec<ProfileRow>> = BTreeMap::new();
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    for (n, line) in text.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let bad = || {
            format!(
                "{}, line {}: expected time, phase, cell, y, u, k",
                path.display(),
                n + 1
            )
        };
        if cols.len() != 6 {
            bail!(bad());
        }
        let num = |i: usize| cols[i].parse::<f64>().with_context(bad);
        out.entry(cols[0].to_string())
            .or_default()
            .push((num(3)?, num(4)?, num(5)?));
    }
    Ok(out)
}

/// Exports the run in `run` (see the module documentation).
pub fn vtk(run: &Path) -> Result<Exported> {
    let case = Case::load(&run.join("case.toml")).with_context(|| format!("{} is not a run folder", run.display()))?;
    let bottom = match crate::run_dir::read_summary(run)? {
        Some(summary) => summary.column_bottom,
        None => crate::coupled::stored_bottom(run)?.unwrap_or(0.0),
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(run.join("snapshots"))
        .with_context(|| format!("{} has no snapshots folder", run.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "bin"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("{} has no snapshots to export", run.join("snapshots").display());
    }
    let dir = run.join("vtk");
    std::fs::create_dir_all(&dir)?;
    let (length, width) = (case.domain.length, case.domain.width);
    let height = case.flow.as_ref().map_or(0.1, |f| f.height) + bottom;
    let corners = [
        [0.0, 0.0, 0.0],
        [length, 0.0, 0.0],
        [length, 0.0, width],
        [0.0, 0.0, width],
        [0.0, height, 0.0],
        [length, height, 0.0],
        [length, height, width],
        [0.0, height, width],
    ];
    write_vtu(
        &dir.join("walls.vtu"),
        UnstructuredGridPiece {
            points: corners.iter().flatten().copied().collect::<Vec<f64>>().into(),
            cells: cells(CellType::Quad, &[vec![0, 1, 2, 3], vec![0, 1, 5, 4], vec![3, 2, 6, 7]]),
            data: Attributes {
                point: vec![],
                cell: vec![Attribute::scalars("wall", 1).with_data(vec![0i32, 1, 2])],
            },
        },
    )?;
    let profiles = fluid_profiles(&run.join("fluid.csv")).unwrap_or_default();
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for file in &files {
        let s = snapshots::read(file)?;
        let stem = file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("snapshot")
            .to_string();
        let name = format!("particles_{stem}.vtu");
        write_vtu(&dir.join(&name), particles_piece(&s)?)?;
        let t = s.header.time;
        let _ = writeln!(pvd, "    <DataSet timestep=\"{t}\" part=\"0\" file=\"{name}\"/>");
        if let Some(rows) = profiles.get(&format!("{t:.9}")) {
            let fluid = format!("fluid_{stem}.vtu");
            let points: Vec<f64> = rows
                .iter()
                .flat_map(|r| [0.5 * length, bottom + r.0, 0.5 * width])
                .collect();
            write_vtu(
                &dir.join(&fluid),
                UnstructuredGridPiece {
                    points: points.into(),
                    cells: cells(CellType::PolyLine, &[(0..rows.len() as u64).collect()]),
                    data: Attributes {
                        point: vec![
                            Attribute::scalars("u", 1).with_data(rows.iter().map(|r| r.1).collect::<Vec<f64>>()),
                            Attribute::scalars("k", 1).with_data(rows.iter().map(|r| r.2).collect::<Vec<f64>>()),
                        ],
                        cell: vec![],
                    },
                },
            )?;
            let _ = writeln!(pvd, "    <DataSet timestep=\"{t}\" part=\"1\" file=\"{fluid}\"/>");
        }
        let _ = writeln!(pvd, "    <DataSet timestep=\"{t}\" part=\"2\" file=\"walls.vtu\"/>");
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    let series = dir.join("series.pvd");
    crate::checkpoint::write_atomically(&series, pvd.as_bytes())?;
    Ok(Exported {
        dir,
        snapshots: files.len(),
        series,
    })
}

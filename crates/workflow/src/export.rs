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
use crate::run::snapshots;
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
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_profiles(&text, path)
}

/// The profiles of a fluid.csv `text` (read from `path`, which errors name), by time as
/// written; a line that is not time, phase, cell, y, u, k is an error naming it.
fn parse_profiles(text: &str, path: &Path) -> Result<BTreeMap<String, Vec<ProfileRow>>> {
    let mut out: BTreeMap<String, Vec<ProfileRow>> = BTreeMap::new();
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

/// Exports the run in `run` (see the module documentation): the walls, then per snapshot
/// its grains and, where fluid.csv has the same time, the fluid's profile, then the series.
pub fn vtk(run: &Path) -> Result<Exported> {
    let case = Case::load(&run.join("case.toml")).with_context(|| format!("{} is not a run folder", run.display()))?;
    let bottom = match crate::run::run_dir::read_summary(run)? {
        Some(summary) => summary.column_bottom,
        None => crate::run::coupled::stored_bottom(run)?.unwrap_or(0.0),
    };
    let files = snapshot_files(run)?;
    let dir = run.join("vtk");
    std::fs::create_dir_all(&dir)?;
    let (length, width) = (case.domain.length, case.domain.width);
    let height = case.flow.as_ref().map_or(0.1, |f| f.height) + bottom;
    write_vtu(&dir.join("walls.vtu"), walls_piece(length, width, height))?;
    let profiles = fluid_profiles(&run.join("fluid.csv")).unwrap_or_default();
    let mut entries = Vec::new();
    for file in &files {
        let s = snapshots::read(file)?;
        let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("snapshot");
        let t = s.header.time;
        let name = format!("particles_{stem}.vtu");
        write_vtu(&dir.join(&name), particles_piece(&s)?)?;
        entries.push((t, 0, name));
        if let Some(rows) = profiles.get(&format!("{t:.9}")) {
            let fluid = format!("fluid_{stem}.vtu");
            write_vtu(
                &dir.join(&fluid),
                fluid_piece(rows, [0.5 * length, bottom, 0.5 * width]),
            )?;
            entries.push((t, 1, fluid));
        }
        entries.push((t, 2, "walls.vtu".into()));
    }
    let series = dir.join("series.pvd");
    crate::files::write_atomically(&series, collection(&entries).as_bytes())?;
    Ok(Exported {
        dir,
        snapshots: files.len(),
        series,
    })
}

/// The run's snapshot files, in order; an error where there are none.
fn snapshot_files(run: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(run.join("snapshots"))
        .with_context(|| format!("{} has no snapshots folder", run.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "bin"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("{} has no snapshots to export", run.join("snapshots").display());
    }
    Ok(files)
}

/// The bed (y = 0) and the side walls (z = 0, z = `width`) of a flume `length` long and
/// `height` high (m) as quads, each with its number in `wall`.
fn walls_piece(length: f64, width: f64, height: f64) -> UnstructuredGridPiece {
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
    UnstructuredGridPiece {
        points: corners.iter().flatten().copied().collect::<Vec<f64>>().into(),
        cells: cells(CellType::Quad, &[vec![0, 1, 2, 3], vec![0, 1, 5, 4], vec![3, 2, 6, 7]]),
        data: Attributes {
            point: vec![],
            cell: vec![Attribute::scalars("wall", 1).with_data(vec![0i32, 1, 2])],
        },
    }
}

/// One fluid profile as a polyline through its cells, `origin` + (0, y, 0) each (m), with
/// `u` and `k`.
fn fluid_piece(rows: &[ProfileRow], origin: [f64; 3]) -> UnstructuredGridPiece {
    let points: Vec<f64> = rows
        .iter()
        .flat_map(|r| [origin[0], origin[1] + r.0, origin[2]])
        .collect();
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
    }
}

/// The ParaView collection (series.pvd) of `entries`: (time in s, part, file).
fn collection(entries: &[(f64, usize, String)]) -> String {
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, part, file) in entries {
        let _ = writeln!(pvd, "    <DataSet timestep=\"{t}\" part=\"{part}\" file=\"{file}\"/>");
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    pvd
}

#[cfg(test)]
mod tests {
    //! The parts of an export on constructed data: fluid.csv's profiles grouped by their time
    //! as written and a malformed line named, the walls' eight corners and three quads, a
    //! profile's polyline at its heights, and the collection's entries in order. Exact: the
    //! values pass through unchanged, and a height is the origin's plus the cell's, the same sum.

    use super::*;

    #[test]
    fn fluid_profiles_are_grouped_by_time_and_a_bad_line_is_named() {
        let text = "time_s,phase_deg,cell,y_m,u_m_s,k_m2_s2\n0.125000000,9.0,0,0.001,0.2,1e-4\n\
                    0.125000000,9.0,1,0.003,0.3,2e-4\n0.250000000,18.0,0,0.001,0.4,3e-4\n";
        let p = parse_profiles(text, Path::new("fluid.csv")).unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p["0.125000000"], vec![(0.001, 0.2, 1e-4), (0.003, 0.3, 2e-4)]);
        assert_eq!(p["0.250000000"], vec![(0.001, 0.4, 3e-4)]);
        let e = parse_profiles("h\n0.1,0,0,0.001,0.2\n", Path::new("run/fluid.csv")).unwrap_err();
        assert!(
            e.to_string()
                .contains("run/fluid.csv, line 2: expected time, phase, cell, y, u, k"),
            "{e}"
        );
    }

    #[test]
    fn walls_and_a_profile_are_their_points_and_cells() {
        let walls = walls_piece(0.5, 0.1, 0.2);
        let points: Vec<f64> = walls.points.clone().cast_into().unwrap();
        assert_eq!(points.len(), 8 * 3);
        assert_eq!(&points[18..21], &[0.5, 0.2, 0.1], "the seventh corner is (L, H, W)");
        assert_eq!(walls.cells.types, vec![CellType::Quad; 3]);
        let fluid = fluid_piece(&[(0.001, 0.2, 1e-4), (0.003, 0.3, 2e-4)], [0.25, 0.05, 0.05]);
        let points: Vec<f64> = fluid.points.clone().cast_into().unwrap();
        assert_eq!(points, vec![0.25, 0.05 + 0.001, 0.05, 0.25, 0.05 + 0.003, 0.05]);
        assert_eq!(fluid.cells.types, vec![CellType::PolyLine]);
    }

    #[test]
    fn the_collection_lists_each_part_at_its_time() {
        let pvd = collection(&[(0.0, 0, "particles_0.vtu".into()), (0.125, 2, "walls.vtu".into())]);
        assert!(
            pvd.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""),
            "{pvd}"
        );
        assert!(pvd.contains("    <DataSet timestep=\"0\" part=\"0\" file=\"particles_0.vtu\"/>\n    <DataSet timestep=\"0.125\" part=\"2\" file=\"walls.vtu\"/>\n"), "{pvd}");
        assert!(pvd.ends_with("  </Collection>\n</VTKFile>\n"));
    }
}

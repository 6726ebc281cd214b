//! The statistical half of `sheetflow validate dem --against lammps`: the same coupled case
//! as an ensemble under each engine (the same members' seeds, so the same settled beds and
//! fluctuations), and per class the mean centre's rise at the end and the mean transport
//! rate over the run, each engine's mean ± standard error over its members. A row passes
//! when the two means lie within two standard errors of their difference,
//! 2 √(SE_builtin² + SE_lammps²): the bed is chaotic, so a run is a member, and only the
//! spread of several tells a model difference from chance.

use crate::case::Case;
use crate::charts::{self, Panel, Series, Style};
use crate::ensemble::{self, Plan};
use crate::executor::Backend;
use crate::progress::Progress;
use crate::table::Csv;
use anyhow::{Context, Result};
use dem::verification::Check;
use std::path::{Path, PathBuf};

/// Mean and standard error of `xs` (SE 0 for fewer than two).
pub fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n.max(1.0);
    if xs.len() < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// One member's per class rise of the mean centre at the end (m) and mean transport rate
/// over the run's rows (m²/s), from its folder.
fn member(dir: &Path, classes: &[String]) -> Result<MemberValues> {
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json"))?)
        .with_context(|| format!("{}: summary.json", dir.display()))?;
    let rise = summary["classes"]
        .as_array()
        .context("summary.json has no classes")?
        .iter()
        .map(|c| c[2].as_f64().unwrap_or(f64::NAN))
        .collect();
    let text = std::fs::read_to_string(dir.join("series.csv"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().context("an empty series.csv")?.split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect())
        .collect();
    let transport = classes
        .iter()
        .map(|name| {
            let column = header.iter().position(|h| *h == format!("transport_{name}_m2_s"));
            column.map_or(f64::NAN, |c| {
                rows.iter().map(|r| r[c]).sum::<f64>() / rows.len().max(1) as f64
            })
        })
        .collect();
    Ok((rise, transport))
}

/// A member's per class rises (m) and transport rates (m²/s).
type MemberValues = (Vec<f64>, Vec<f64>);

/// Per class, each engine's members' values of one measure.
struct Measure {
    name: &'static str,
    unit: &'static str,
    builtin: Vec<Vec<f64>>,
    lammps: Vec<Vec<f64>>,
}

/// Runs `case_path` as an ensemble of `members` under each engine in `folder` (`builtin/`,
/// `lammps/` with `processes` LAMMPS processes) and compares them; returns the rows and the
/// report's section, and writes `ensemble-comparison.csv` and `.png` into `folder`.
pub fn compare(
    case_path: &Path,
    folder: &Path,
    members: usize,
    processes: usize,
    progress: &Progress,
) -> Result<(Vec<Check>, String)> {
    let case = Case::load(case_path)?;
    let classes: Vec<String> = case.classes.iter().map(|c| c.name.clone()).collect();
    std::fs::create_dir_all(folder)?;
    let lammps_case = write_lammps_case(case_path, &case, folder, processes)?;
    let values = [
        ensemble_values(
            case_path,
            &folder.join("builtin"),
            members,
            processes,
            &classes,
            progress,
        )?,
        ensemble_values(&lammps_case, &folder.join("lammps"), members, 1, &classes, progress)?,
    ];
    let per_class = |engine: usize, pick: fn(&MemberValues) -> &Vec<f64>| -> Vec<Vec<f64>> {
        (0..classes.len())
            .map(|c| values[engine].iter().map(|m| pick(m)[c]).collect())
            .collect()
    };
    let measures = [
        Measure {
            name: "mean centre's rise at the end",
            unit: "mm",
            builtin: scaled(per_class(0, |m| &m.0), 1e3),
            lammps: scaled(per_class(1, |m| &m.0), 1e3),
        },
        Measure {
            name: "mean transport rate",
            unit: "mm²/s",
            builtin: scaled(per_class(0, |m| &m.1), 1e6),
            lammps: scaled(per_class(1, |m| &m.1), 1e6),
        },
    ];
    write_outputs(folder, &classes, &measures)?;
    Ok(rows(&classes, &measures, members))
}

/// The case at `case_path` on the LAMMPS engine with `processes` processes, written into
/// `folder` as `lammps.toml`; returns its path.
fn write_lammps_case(case_path: &Path, case: &Case, folder: &Path, processes: usize) -> Result<PathBuf> {
    let text = std::fs::read_to_string(case_path).with_context(|| format!("cannot read {}", case_path.display()))?;
    let mut edited: toml::Value = toml::from_str(&case.portable_text(&text)?)?;
    let mut engine = toml::map::Map::new();
    engine.insert("kind".into(), "lammps".into());
    engine.insert("processes".into(), toml::Value::Integer(processes as i64));
    edited
        .as_table_mut()
        .context("a case is a table")?
        .insert("engine".into(), toml::Value::Table(engine));
    let path = folder.join("lammps.toml");
    std::fs::write(&path, toml::to_string(&edited)?)?;
    Ok(path)
}

/// Runs (or resumes) the ensemble of `members` of `case_path` in `dir`, each on `threads`
/// threads, and returns each member's values; an ensemble that does not finish is an error
/// naming its members' failures.
fn ensemble_values(
    case_path: &Path,
    dir: &Path,
    members: usize,
    threads: usize,
    classes: &[String],
    progress: &Progress,
) -> Result<Vec<MemberValues>> {
    let plan = Plan {
        members,
        threads,
        executor: Backend::Local { jobs: 1 },
    };
    let record = match ensemble::Record::load(dir) {
        Ok(_) => ensemble::resume(dir, Some(members), &plan, progress)?,
        Err(_) => ensemble::run(case_path, dir, &plan, progress)?,
    };
    let failed: Vec<String> = record
        .members
        .iter()
        .filter(|m| m.state != crate::executor::State::Done)
        .map(|m| {
            format!(
                "member {}: {}",
                m.number,
                m.error.as_deref().unwrap_or("did not finish")
            )
        })
        .collect();
    if !failed.is_empty() {
        anyhow::bail!(
            "the ensemble in {} did not finish: {}",
            dir.display(),
            failed.join("; ")
        );
    }
    record
        .finished()
        .map(|m| member(&dir.join(&m.folder), classes))
        .collect()
}

fn scaled(xs: Vec<Vec<f64>>, factor: f64) -> Vec<Vec<f64>> {
    xs.into_iter()
        .map(|v| v.into_iter().map(|x| x * factor).collect())
        .collect()
}

/// The rows: per measure and class, LAMMPS's mean against the built-in engine's, within two
/// standard errors of their difference; and the report's table.
fn rows(classes: &[String], measures: &[Measure], members: usize) -> (Vec<Check>, String) {
    let mut checks = Vec::new();
    let mut note = format!(
        "\nThe quick case as an ensemble of {members} under each engine (the same seeds), mean ± SE:\n\n\
         | measure | class | built-in | LAMMPS | difference / 2 SE |\n|---|---|---|---|---|\n"
    );
    for m in measures {
        for (c, name) in classes.iter().enumerate() {
            let (b, sb) = mean_se(&m.builtin[c]);
            let (l, sl) = mean_se(&m.lammps[c]);
            let two_se = 2.0 * (sb * sb + sl * sl).sqrt();
            note.push_str(&format!(
                "| {} ({}) | {name} | {b:.4} ± {sb:.4} | {l:.4} ± {sl:.4} | {:.2} |\n",
                m.name,
                m.unit,
                (l - b).abs() / two_se.max(1e-300)
            ));
            checks.push(
                Check::new(
                    format!("quick case, ensemble of {members} per engine: {name}"),
                    format!(
                        "{} ({}), LAMMPS's mean against the built-in's, scale 2 SE",
                        m.name, m.unit
                    ),
                    b,
                    l,
                    1.0,
                )
                .with_scale(two_se.max(1e-300)),
            );
        }
    }
    (checks, note)
}

/// `ensemble-comparison.csv` and `ensemble-comparison.png`: per measure and class, each
/// engine's mean and standard error, the two engines side by side.
fn write_outputs(folder: &Path, classes: &[String], measures: &[Measure]) -> Result<()> {
    let mut csv = Csv::new([
        "measure",
        "class",
        "builtin_mean",
        "builtin_se",
        "lammps_mean",
        "lammps_se",
    ]);
    let mut panels = Vec::new();
    for m in measures {
        let mut series = Vec::new();
        for (e, (engine, values)) in [("built-in", &m.builtin), ("LAMMPS", &m.lammps)]
            .into_iter()
            .enumerate()
        {
            let stats: Vec<(f64, f64)> = values.iter().map(|v| mean_se(v)).collect();
            let x = |c: usize| c as f64 + 1.0 + 0.1 * (e as f64 - 0.5);
            let at = |sign: f64| {
                stats
                    .iter()
                    .enumerate()
                    .map(|(c, s)| (x(c), s.0 + sign * s.1))
                    .collect()
            };
            series.push(Series::new(engine, at(0.0), Style::Points, e));
            series.push(Series::new(format!("{engine} + SE"), at(1.0), Style::Thin, e));
            series.push(Series::new(format!("{engine} − SE"), at(-1.0), Style::Thin, e));
        }
        for (c, name) in classes.iter().enumerate() {
            let (b, sb) = mean_se(&m.builtin[c]);
            let (l, sl) = mean_se(&m.lammps[c]);
            csv.row([
                m.name.to_string(),
                name.clone(),
                b.to_string(),
                sb.to_string(),
                l.to_string(),
                sl.to_string(),
            ]);
        }
        panels.push(Panel {
            title: format!("{} by class (1 = {})", m.name, classes.join(", ")),
            x_label: "class".into(),
            y_label: m.unit.into(),
            series,
            log_x: false,
            log_y: false,
        });
    }
    csv.write(&folder.join("ensemble-comparison.csv"))?;
    charts::draw(&folder.join("ensemble-comparison.png"), &panels, 2, (640, 420))
}

#[cfg(test)]
mod tests {
    //! The comparison's sums on constructed members: the mean and standard error to round-off,
    //! and a row that passes within two standard errors and fails beyond.

    use super::*;

    #[test]
    fn mean_and_standard_error_of_four() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((se - (5.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_row_fails_beyond_two_standard_errors() {
        let measure = |shift: f64| Measure {
            name: "rise",
            unit: "mm",
            builtin: vec![vec![1.0, 2.0, 3.0, 4.0]],
            lammps: vec![vec![1.0 + shift, 2.0 + shift, 3.0 + shift, 4.0 + shift]],
        };
        let classes = vec!["small".to_string()];
        let (near, _) = rows(&classes, &[measure(0.5)], 4);
        let (far, _) = rows(&classes, &[measure(3.0)], 4);
        assert!(near[0].passed() && !far[0].passed());
    }
}

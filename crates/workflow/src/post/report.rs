//! report.md: who ran, the scene and its flow, the paper's observations against the runs',
//! what the runs could not judge, the force budget and the files, each section its own
//! function.

use super::flow::{flow_figures, tanaka_thu};
use super::load::Run;
use super::onset::onset_ratios;
use super::verdict::{Group, Observation};
use crate::ensemble;
use crate::files::write_atomically;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

/// Writes the reproduction report ([`report`]) to `out`/report.md and adds it to `files`; the
/// report lists the files written before it.
pub(super) fn write(
    out: &Path,
    runs: &[Run],
    record: Option<&ensemble::Record>,
    observations: &[Observation],
    net: &str,
    files: &mut Vec<String>,
) -> Result<()> {
    let report = report(runs, record, observations, net, files);
    write_atomically(&out.join("report.md"), report.as_bytes())?;
    files.push("report.md".into());
    Ok(())
}

/// The reproduction report (report.md): who ran, the scene and its flow, the paper's
/// observations against the runs' (where the flow is the paper's), the net transport `net`,
/// what the runs could not judge, the force budget and the files, each section its own
/// function.
fn report(
    runs: &[Run],
    record: Option<&ensemble::Record>,
    observations: &[Observation],
    net: &str,
    files: &[String],
) -> String {
    [
        scene(runs, record),
        observations_table(observations),
        net.to_string(),
        caveats(runs),
        runs[0]
            .budget
            .as_deref()
            .map_or(String::new(), |b| budget_table(&runs[0].label, b)),
        file_list(files),
    ]
    .concat()
}

/// Who made the figures: an ensemble's members (and those that stopped, with their error),
/// or one run, with what one run can tell.
fn who_ran(runs: &[Run], record: Option<&ensemble::Record>) -> String {
    let Some(rec) = record else {
        return "One run: a verdict below is the sign of one sample of a chaotic bed, which cannot tell sorting from \
                noise; `sheetflow ensemble CASE --members N` gives the spread to judge against."
            .to_string();
    };
    let mut text = format!(
        "An ensemble of {} members that differ only in their seeds (bed and fluctuation); {} finished and \
         make every figure and number below.",
        rec.members.len(),
        runs.len()
    );
    for m in rec.members.iter().filter(|m| m.state == ensemble::State::Failed) {
        let _ = write!(
            text,
            " Member {:02} (bed seed {}, fluctuation seed {}) stopped: {}.",
            m.number,
            m.bed_seed,
            m.coupling_seed,
            m.error.as_deref().unwrap_or("no error line in its log")
        );
    }
    text
}

/// The report's title and its first paragraphs: who ran, the grains, flume and flow, and
/// the flow's Shields number and own figures ([`flow_figures`]).
/// The run's wave in words: its shape and parameters, and the current it rides on.
fn wave_words(r: &Run) -> String {
    use crate::case::ShapeName;
    let Some(f) = r.case.flow.as_ref() else {
        return String::new();
    };
    let shape = match f.shape {
        ShapeName::Sine => "the sine U_max sin ωt".to_string(),
        ShapeName::Skewed => format!(
            "the skewed wave of Abreu et al. (2010), r = {}, φ = {}°",
            f.nonlinearity, f.skew_phase
        ),
        ShapeName::Stokes2 => format!("a second-order Stokes wave, U₂ = {} m/s", f.second_harmonic),
        ShapeName::Series => format!("the record {}", f.series.as_deref().unwrap_or("?")),
    };
    if f.current != 0.0 {
        format!("{shape} on a current of {} m/s (depth-mean, alone)", f.current)
    } else {
        shape
    }
}

fn scene(runs: &[Run], record: Option<&ensemble::Record>) -> String {
    let r = &runs[0];
    let s = r.case.grains.density / r.case.fluid.density;
    let grains = r.snapshots[0].header.particles;
    let flow = match r.case.flow.as_ref().map_or(0.0, |f| f.current) {
        current if current != 0.0 && r.u_max == 0.0 => format!(
            "a steady current of {current} m/s (depth-mean), run in units of T = {} s",
            r.period
        ),
        _ => {
            let fw = tanaka_thu(r);
            let shields = 0.5 * fw * r.u_max * r.u_max / ((s - 1.0) * r.case.domain.gravity * r.dm);
            format!(
                "{}, T = {} s, U_max = {} m/s; Shields number of the flow (Tanaka & Thu's f_w = {fw:.4} for k_s = d_m = {} \
                 m): Ψ = {shields:.3}, against the paper's 0.27",
                wave_words(r),
                r.period,
                r.u_max,
                r.dm
            )
        }
    };
    format!(
        "# Reproduction report: {}\n\n{}\n\n{grains} grains ({}), flume L = {} m × W = {} m, {:.2} periods run, {} \
         snapshots a run; heights are y/d from the initial bed surface, d = d₁ = {} mm.\n\n{flow}.{}\n\n",
        record.map_or(r.case.name(), |rec| rec.case.as_str()),
        who_ran(runs, record),
        r.names
            .iter()
            .zip(&r.diameters)
            .map(|(n, d)| format!("{n} {:.2} mm", d * 1000.0))
            .collect::<Vec<_>>()
            .join(", "),
        r.case.domain.length,
        r.width(),
        r.reached(),
        r.snapshots.len(),
        r.d * 1000.0,
        flow_figures(runs),
    )
}

/// The table of the paper's observations against the runs', with how a match is judged.
fn observations_table(observations: &[Observation]) -> String {
    let mut md = String::from(
        "Each row is a set of inequalities computed per run. With several runs it matches when each holds by more \
         than two standard errors of the runs' mean (the numbers are mean ± standard error); a sanity bound must hold \
         in every run.\n",
    );
    for group in [Group::Claims, Group::Calibration, Group::Sanity] {
        let rows: Vec<&Observation> = observations.iter().filter(|o| o.group == group).collect();
        if !rows.is_empty() {
            let _ = write!(md, "\n## {}\n\n", group.title());
            md.push_str(&rows_table(&rows));
        }
    }
    md
}

/// One group's rows as a table.
fn rows_table(observations: &[&Observation]) -> String {
    let mut md = String::from("| the paper observes | the runs show | matches | chart |\n| --- | --- | --- | --- |\n");
    for o in observations {
        let _ = writeln!(
            md,
            "| {} | {} | {} | [{c}]({c}) |",
            o.paper.replace('|', "\\|"),
            o.shown.replace('|', "\\|"),
            if o.matches { "yes" } else { "**no**" },
            c = o.chart
        );
    }
    md
}

/// What the runs could not judge: stages not reached, the onset of motion without the data
/// it needs.
fn caveats(runs: &[Run]) -> String {
    let mut md = String::new();
    if runs.iter().any(|r| r.reached() < 1.5) {
        md.push_str(
            "\nNot every run reached the fully developed stage (t/T > 1): the layering is judged on the last stage \
             reached, and the stage comparisons are left out.\n",
        );
    }
    if runs.iter().all(|r| onset_ratios(r).is_none()) {
        md.push_str(
            "\nFig. 6 needs the bed shear of the built-in column and the top-layer speeds in series.csv (runs of \
             this version with coupling.fluid = \"builtin\"); these runs have no onset of motion to show.\n",
        );
    }
    md
}

/// The force budget of the run `label`: each term's mean magnitude per grain over the
/// class's buoyant weight, a column per class.
fn budget_table(label: &str, classes: &[crate::run::force_budget::ClassRow]) -> String {
    let mut md = format!(
        "\n## Force budget ({label})\n\nMean magnitude of each force term per grain over the run's series samples, over \
         the class's buoyant weight (the torque over weight × radius); terms the case has off are estimated and \
         marked (off).\n\n| term |"
    );
    for c in classes {
        let _ = write!(md, " {} |", c.class);
    }
    md.push_str("\n| --- |");
    md.push_str(&" ---: |".repeat(classes.len()));
    md.push('\n');
    for (t, term) in classes[0].terms.iter().enumerate() {
        let off = if term.active { "" } else { " (off)" };
        let _ = write!(md, "| {}{off} |", term.term);
        for c in classes {
            let _ = write!(md, " {:.3} |", c.terms.get(t).map_or(f64::NAN, |row| row.of_weight));
        }
        md.push('\n');
    }
    md
}

/// The report's charts (shown) and data files (linked).
fn file_list(files: &[String]) -> String {
    let mut md = String::from("\n## Charts and data\n\n");
    for f in files {
        if f.ends_with(".png") {
            let _ = writeln!(md, "![{f}]({f})");
        } else {
            let _ = writeln!(md, "- [{f}]({f})");
        }
    }
    md
}

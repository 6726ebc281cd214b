//! Charts as PNG files (plotters, bitmap backend): panels of line and point series on linear
//! or logarithmic axes. Text needs a TrueType font; the first of the usual system fonts that
//! exists is used (Debian: fonts-dejavu-core, installed by scripts/install-fonts.sh).
//! Files are written atomically (a temporary file renamed into place).

use anyhow::{bail, Context, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A solid line.
    Line,
    /// Markers only.
    Points,
    /// A line with markers.
    LinePoints,
    /// A thin, light line (the edges of a band: mean ± standard error); never in the legend.
    Thin,
}

/// One series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Its name in the legend.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// The palette index of its colour.
    pub colour: usize,
    /// A label written beside each point (none where empty), so that a reader can tell
    /// which point is which.
    pub labels: Vec<String>,
}

impl Series {
    /// A series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style, colour: usize) -> Self {
        Series {
            name: name.into(),
            points,
            style,
            colour,
            labels: Vec::new(),
        }
    }

    /// The series with `labels`, one per point in order, written beside its points.
    pub fn labelled(mut self, labels: Vec<String>) -> Self {
        assert_eq!(labels.len(), self.points.len(), "one label per point");
        self.labels = labels;
        self
    }
}

/// One panel.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Its caption.
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The y axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Logarithmic axes.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

/// The colours of the series (and of the classes in the bed views), in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(0, 0, 0),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

const FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/Library/Fonts/Arial.ttf",
];

/// Registers the first font found as plotters' "sans-serif", once; an error naming the
/// install script where there is none (every picture with text calls it first).
pub fn font() -> Result<()> {
    static FOUND: OnceLock<Option<&'static str>> = OnceLock::new();
    let found = FOUND.get_or_init(|| {
        for path in FONTS {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Some(*path);
                }
            }
        }
        None
    });
    if found.is_none() {
        bail!(
            "charts need a TrueType font and none was found (looked for {}): install one with \
             scripts/install-fonts.sh (Debian: apt-get install fonts-dejavu-core)",
            FONTS.join(", ")
        );
    }
    Ok(())
}

/// Draws `panels` on a grid of `columns` columns, each panel `size` pixels, into the PNG
/// file `path` (written atomically).
pub fn draw(path: &Path, panels: &[Panel], columns: usize, size: (u32, u32)) -> Result<()> {
    font()?;
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let temporary = path.with_extension("partial.png");
    {
        let root = BitMapBackend::new(&temporary, (size.0 * columns as u32, size.1 * rows as u32)).into_drawing_area();
        root.fill(&WHITE)?;
        for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
            draw_panel(area, panel).with_context(|| format!("drawing panel {:?}", panel.title))?;
        }
        root.present()
            .with_context(|| format!("writing {}", temporary.display()))?;
    }
    std::fs::rename(&temporary, path)
        .with_context(|| format!("renaming {} to {}", temporary.display(), path.display()))?;
    Ok(())
}

/// The range of the panel's values along one axis, padded; positive for a log axis.
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        if hi <= lo {
            hi = lo * 10.0;
        }
        (lo / 1.3, hi * 1.3)
    } else {
        if hi <= lo {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            lo -= d;
            hi += d;
        }
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A tick label: at most three significant digits, in scientific notation where a plain
/// number would be long.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.2e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let digits = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The label of a tick at `v` on a linear axis spanning `span`: a value within 1e-9 of the
/// span of zero is zero (the ticks are multiples of a step, and a step's round-off would
/// otherwise label the zero tick "-2.78e-17").
fn linear_tick(v: f64, span: f64) -> String {
    tick(&if v.abs() < 1e-9 * span.abs() { 0.0 } else { v })
}

fn draw_panel(area: &DrawingArea<BitMapBackend, plotters::coord::Shift>, panel: &Panel) -> Result<()> {
    let (x0, x1) = range(
        panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
        panel.log_x,
    );
    let (y0, y1) = range(
        panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        panel.log_y,
    );
    let (x_span, y_span) = (x1 - x0, y1 - y0);
    let x_tick = |v: &f64| if panel.log_x { tick(v) } else { linear_tick(*v, x_span) };
    let y_tick = |v: &f64| if panel.log_y { tick(v) } else { linear_tick(*v, y_span) };
    let ticks: Ticks = (&x_tick, &y_tick);
    match (panel.log_x, panel.log_y) {
        (false, false) => draw_on(area, panel, x0..x1, y0..y1, ticks),
        (true, true) => draw_on(area, panel, (x0..x1).log_scale(), (y0..y1).log_scale(), ticks),
        (true, false) => draw_on(area, panel, (x0..x1).log_scale(), y0..y1, ticks),
        (false, true) => draw_on(area, panel, x0..x1, (y0..y1).log_scale(), ticks),
    }
}

/// The x and y tick labels of a panel.
type Ticks<'a> = (&'a dyn Fn(&f64) -> String, &'a dyn Fn(&f64) -> String);

fn draw_on<X, Y>(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    panel: &Panel,
    x: X,
    y: Y,
    (x_tick, y_tick): Ticks,
) -> Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(x_tick)
        .y_label_formatter(y_tick)
        .draw()?;
    for s in &panel.series {
        draw_series(&mut chart, s)?;
    }
    if panel.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
    }
    Ok(())
}

/// Draws one series on `chart`: its labels where it has them, its points in its style, and
/// its legend entry (a line, a marker, or both, as the series is drawn) where it is named and
/// not a thin member trace.
fn draw_series<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
    s: &Series,
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let colour = PALETTE[s.colour % PALETTE.len()];
    if !s.labels.is_empty() {
        let font = ("sans-serif", 12).into_font().color(&colour);
        chart.draw_series(
            s.points
                .iter()
                .zip(&s.labels)
                .filter(|(p, _)| p.0.is_finite() && p.1.is_finite())
                .map(|(&p, label)| EmptyElement::at(p) + Text::new(label.clone(), (6, -14), font.clone())),
        )?;
    }
    let points: Vec<(f64, f64)> = s
        .points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let legend = match s.style {
        Style::Line => chart.draw_series(LineSeries::new(points, colour.stroke_width(2)))?,
        Style::Points => chart.draw_series(points.into_iter().map(|p| Circle::new(p, 3, colour.filled())))?,
        Style::LinePoints => {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
            chart.draw_series(LineSeries::new(points, colour.stroke_width(1)))?
        }
        Style::Thin => chart.draw_series(LineSeries::new(points, colour.mix(0.45).stroke_width(1)))?,
    };
    if s.name.is_empty() || s.style == Style::Thin {
        return Ok(());
    }
    // The legend's glyph is the series' own: a line, a marker, or both.
    let style = s.style;
    legend.label(s.name.as_str()).legend(move |(x, y)| {
        let line = if style == Style::Points { 0.0 } else { 1.0 };
        let radius = if style == Style::Line { 0 } else { 3 };
        EmptyElement::at((x, y))
            + PathElement::new(vec![(0, 0), (18, 0)], colour.mix(line).stroke_width(2))
            + Circle::new((9, 0), radius, colour.filled())
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_and_exact_enough() {
        assert_eq!(tick(&10.0), "10");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&0.05), "0.05");
        assert_eq!(tick(&0.0123), "0.0123");
        assert_eq!(tick(&0.0), "0");
        assert_eq!(tick(&2.5e-4), "2.5e-4");
        assert_eq!(tick(&123456.0), "1.23e5");
        assert_eq!(tick(&-3.0), "-3");
    }

    /// Regression: Fig. 5 labelled its zero tick "-2.78e-17", a step's round-off.
    #[test]
    fn the_zero_tick_of_a_linear_axis_is_zero() {
        assert_eq!(linear_tick(-2.78e-17, 0.5), "0");
        assert_eq!(linear_tick(0.1, 0.5), "0.1");
        assert_eq!(linear_tick(2.5e-13, 1e-12), "2.5e-13");
    }

    #[test]
    fn log_range_ignores_non_positive_values() {
        let (lo, hi) = range([0.0, -1.0, 0.01, 1.0].into_iter(), true);
        assert!(lo > 0.0 && lo < 0.01 && hi > 1.0);
    }

    #[test]
    fn draws_a_png_when_a_font_is_installed() {
        if font().is_err() {
            eprintln!("skipped: no TrueType font installed (scripts/install-fonts.sh installs one)");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.png");
        let panel = Panel {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::new("a", vec![(1.0, 1.0), (10.0, 100.0)], Style::LinePoints, 0)],
            log_x: true,
            log_y: true,
        };
        draw(&path, &[panel.clone(), panel], 2, (300, 200)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(!dir.path().join("c.partial.png").exists());
    }
}

//! A reader for OpenFOAM's ascii field files (`internalField uniform …` or
//! `nonuniform List<scalar|vector> N ( … )`, with an optional `boundaryField` whose patch
//! `value` entries are read the same way) and for the `probes` function object's output.
//! It rejects anything it does not understand, naming the file and the line: a truncated
//! list, a wrong count, a value that is not a number.

use super::FoamError;
use std::path::{Path, PathBuf};

/// The values of one field: one number per cell (scalar) or three (vector), in cell order.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// A scalar per cell.
    Scalar(Vec<f64>),
    /// A vector per cell.
    Vector(Vec<[f64; 3]>),
}

impl Values {
    /// The scalar values, or the x components of vectors.
    pub fn x(&self) -> Vec<f64> {
        match self {
            Values::Scalar(v) => v.clone(),
            Values::Vector(v) => v.iter().map(|c| c[0]).collect(),
        }
    }

    /// The number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::Scalar(v) => v.len(),
            Values::Vector(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A field file read back: its internal field (expanded to `cells` values where it is
/// uniform) and the `value` of each patch that has one.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The cell values.
    pub internal: Values,
    /// `(patch name, values)` for each patch with a `value` entry.
    pub patches: Vec<(String, Values)>,
}

impl Field {
    /// The `value` of patch `name`.
    pub fn patch(&self, name: &str) -> Option<&Values> {
        self.patches.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

/// Reads the field file at `path` for a mesh of `cells` cells.
pub fn read_field(path: &Path, cells: usize) -> Result<Field, FoamError> {
    let text = std::fs::read_to_string(path).map_err(|e| FoamError::Io {
        path: path.to_path_buf(),
        error: e,
    })?;
    parse_field(&text, path, cells)
}

/// Parses the text of a field file (see [`read_field`]); `path` names it in errors.
pub fn parse_field(text: &str, path: &Path, cells: usize) -> Result<Field, FoamError> {
    let mut p = Parser::new(text, path);
    p.find_keyword("internalField")?;
    let internal = p.values(Some(cells))?;
    let mut patches = Vec::new();
    if p.find_keyword_opt("boundaryField") {
        p.expect("{")?;
        loop {
            let Some(name) = p.word()? else {
                return Err(p.error("the boundaryField is not closed (truncated file?)"));
            };
            if name == "}" {
                break;
            }
            p.expect("{")?;
            let mut depth = 1;
            while depth > 0 {
                match p.word()? {
                    None => return Err(p.error(&format!("patch {name} is not closed (truncated file?)"))),
                    Some("{") => depth += 1,
                    Some("}") => depth -= 1,
                    Some("value") if depth == 1 => {
                        let v = p.values(None)?;
                        patches.push((name.to_string(), v));
                    }
                    Some(_) => {}
                }
            }
        }
    }
    Ok(Field { internal, patches })
}

/// One probe series: the times and, per time, one value (scalar or vector) per probe.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSeries {
    /// Times, s.
    pub times: Vec<f64>,
    /// Per time, the x component (or the scalar) of each probe.
    pub values: Vec<Vec<f64>>,
}

/// Reads a `probes` or `patchProbes` output file: comment lines starting with `#`, then one
/// line per time, `t v₀ v₁ …` with vectors written `(x y z)`.
pub fn read_probes(path: &Path) -> Result<ProbeSeries, FoamError> {
    let text = std::fs::read_to_string(path).map_err(|e| FoamError::Io {
        path: path.to_path_buf(),
        error: e,
    })?;
    parse_probes(&text, path)
}

/// Parses the text of a probes file (see [`read_probes`]).
pub fn parse_probes(text: &str, path: &Path) -> Result<ProbeSeries, FoamError> {
    let mut series = ProbeSeries {
        times: Vec::new(),
        values: Vec::new(),
    };
    let mut width = None;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |what: &str| FoamError::Malformed {
            path: path.to_path_buf(),
            line: n + 1,
            what: what.to_string(),
        };
        let (t, row) = probe_line(line, &bad)?;
        check_probe_line(&series, &mut width, t, &row, &bad)?;
        series.times.push(t);
        series.values.push(row);
    }
    if series.times.is_empty() {
        return Err(FoamError::Malformed {
            path: path.to_path_buf(),
            line: text.lines().count(),
            what: "no samples in the probe file".into(),
        });
    }
    Ok(series)
}

/// One sample line of a probes file, `t v₀ v₁ …`: its time (s) and, per probe, the scalar
/// or the x component of the vector `(x y z)`. `bad` makes the error of a malformed line.
fn probe_line(line: &str, bad: &impl Fn(&str) -> FoamError) -> Result<(f64, Vec<f64>), FoamError> {
    let cleaned = line.replace('(', " ( ").replace(')', " ) ");
    let mut tokens = cleaned.split_whitespace();
    let t: f64 = parse_number(tokens.next().unwrap_or("")).ok_or_else(|| bad("expected a time"))?;
    let mut row = Vec::new();
    while let Some(tok) = tokens.next() {
        if tok == "(" {
            let x = tokens
                .next()
                .and_then(parse_number)
                .ok_or_else(|| bad("expected a vector"))?;
            for _ in 0..2 {
                tokens
                    .next()
                    .and_then(parse_number)
                    .ok_or_else(|| bad("expected a vector"))?;
            }
            if tokens.next() != Some(")") {
                return Err(bad("expected ')' after three vector components"));
            }
            row.push(x);
        } else {
            row.push(parse_number(tok).ok_or_else(|| bad(&format!("expected a number, found {tok:?}")))?);
        }
    }
    Ok((t, row))
}

/// Checks a sample at time `t` (s) with values `row` against those before it in `series`:
/// as many values as the first line had (`width`, set by the first line), and a time after
/// the last. `bad` makes the error of a line that fails.
fn check_probe_line(
    series: &ProbeSeries,
    width: &mut Option<usize>,
    t: f64,
    row: &[f64],
    bad: &impl Fn(&str) -> FoamError,
) -> Result<(), FoamError> {
    match *width {
        None => *width = Some(row.len()),
        Some(w) if w != row.len() => {
            return Err(bad(&format!(
                "{} values where earlier lines have {w} (truncated line?)",
                row.len()
            )))
        }
        _ => {}
    }
    if series.times.last().is_some_and(|&last| t <= last) {
        return Err(bad(&format!(
            "time {t} does not follow {}",
            series.times.last().unwrap()
        )));
    }
    Ok(())
}

/// An OpenFOAM number: a float, or `nan`/`inf` (rejected: a field with them is garbage).
fn parse_number(token: &str) -> Option<f64> {
    token.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A tokenizer over a dictionary file that knows its line numbers.
struct Parser<'a> {
    text: &'a str,
    pos: usize,
    path: PathBuf,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, path: &Path) -> Self {
        Parser {
            text,
            pos: 0,
            path: path.to_path_buf(),
        }
    }

    fn line(&self) -> usize {
        self.text[..self.pos].matches('\n').count() + 1
    }

    fn error(&self, what: &str) -> FoamError {
        FoamError::Malformed {
            path: self.path.clone(),
            line: self.line(),
            what: what.to_string(),
        }
    }

    /// Skips white space and comments (`// …` and `/* … */`).
    fn skip(&mut self) {
        loop {
            let rest = &self.text[self.pos..];
            let trimmed = rest.trim_start();
            self.pos += rest.len() - trimmed.len();
            if trimmed.starts_with("//") {
                self.pos += trimmed.find('\n').unwrap_or(trimmed.len());
            } else if trimmed.starts_with("/*") {
                self.pos += trimmed.find("*/").map_or(trimmed.len(), |e| e + 2);
            } else {
                return;
            }
        }
    }

    /// The next token: a punctuation character ( ) { } ; or a run of other characters.
    fn word(&mut self) -> Result<Option<&'a str>, FoamError> {
        self.skip();
        let rest = &self.text[self.pos..];
        let Some(first) = rest.chars().next() else {
            return Ok(None);
        };
        let len = if "(){};".contains(first) {
            1
        } else {
            rest.find(|c: char| c.is_whitespace() || "(){};".contains(c))
                .unwrap_or(rest.len())
        };
        self.pos += len;
        Ok(Some(&rest[..len]))
    }

    fn expect(&mut self, token: &str) -> Result<(), FoamError> {
        match self.word()? {
            Some(t) if t == token => Ok(()),
            Some(t) => Err(self.error(&format!("expected {token:?}, found {t:?}"))),
            None => Err(self.error(&format!(
                "expected {token:?}, found the end of the file (truncated file?)"
            ))),
        }
    }

    fn number(&mut self) -> Result<f64, FoamError> {
        match self.word()? {
            Some(t) => parse_number(t).ok_or_else(|| self.error(&format!("expected a finite number, found {t:?}"))),
            None => Err(self.error("expected a number, found the end of the file (truncated file?)")),
        }
    }

    /// Moves past the top-level keyword `key` at the start of an entry.
    fn find_keyword(&mut self, key: &str) -> Result<(), FoamError> {
        if self.find_keyword_opt(key) {
            Ok(())
        } else {
            Err(self.error(&format!("no {key} entry (truncated or not a field file?)")))
        }
    }

    fn find_keyword_opt(&mut self, key: &str) -> bool {
        let start = self.pos;
        let mut depth = 0usize;
        while let Ok(Some(w)) = self.word() {
            match w {
                "{" | "(" => depth += 1,
                "}" | ")" => depth = depth.saturating_sub(1),
                w if w == key && depth == 0 => return true,
                _ => {}
            }
        }
        self.pos = start;
        false
    }

    /// `uniform v;` or `nonuniform List<T> N ( … );`, with v a number or `(x y z)`;
    /// `expected` checks the count of a non-uniform list and sizes a uniform one.
    fn values(&mut self, expected: Option<usize>) -> Result<Values, FoamError> {
        match self.word()? {
            Some("uniform") => {
                let n = expected.unwrap_or(1);
                self.skip();
                let v = if self.text[self.pos..].starts_with('(') {
                    let v = self.vector()?;
                    Values::Vector(vec![v; n])
                } else {
                    Values::Scalar(vec![self.number()?; n])
                };
                self.expect(";")?;
                Ok(v)
            }
            Some("nonuniform") => {
                let kind = self.word()?.unwrap_or("");
                let vector = match kind {
                    "List<scalar>" => false,
                    "List<vector>" => true,
                    other => return Err(self.error(&format!("expected List<scalar> or List<vector>, found {other:?}"))),
                };
                self.skip();
                let count_line = self.line();
                let n = self.number()?;
                if n < 0.0 || n.fract() != 0.0 {
                    return Err(self.error(&format!("list size {n} is not a count")));
                }
                let n = n as usize;
                if let Some(e) = expected.filter(|&e| e != n) {
                    return Err(FoamError::Malformed {
                        path: self.path.clone(),
                        line: count_line,
                        what: format!("the list has {n} values but the mesh has {e} cells"),
                    });
                }
                self.expect("(")?;
                let values = if vector {
                    let mut v = Vec::with_capacity(n);
                    for _ in 0..n {
                        v.push(self.vector()?);
                    }
                    Values::Vector(v)
                } else {
                    let mut v = Vec::with_capacity(n);
                    for _ in 0..n {
                        v.push(self.number()?);
                    }
                    Values::Scalar(v)
                };
                self.expect(")")?;
                self.expect(";")?;
                Ok(values)
            }
            Some(t) => Err(self.error(&format!("expected uniform or nonuniform, found {t:?}"))),
            None => Err(self.error("expected field values, found the end of the file (truncated file?)")),
        }
    }

    fn vector(&mut self) -> Result<[f64; 3], FoamError> {
        self.expect("(")?;
        let v = [self.number()?, self.number()?, self.number()?];
        self.expect(")")?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIELD: &str = "FoamFile\n{\n    class volVectorField;\n    object U;\n}\n\
        // comment\ndimensions [0 1 -1 0 0 0 0];\n\ninternalField   nonuniform List<vector> \n3\n(\n\
        (1 0 0)\n(2.5e-1 0 0)\n(-3 1e-20 0)\n)\n;\n\nboundaryField\n{\n    bottom\n    {\n        type nutkWallFunction;\n\
        Cs uniform 0.5;\n        value uniform (0 0 0);\n    }\n    top { type symmetryPlane; }\n}\n";

    #[test]
    fn reads_a_nonuniform_vector_field_and_its_patch_values() {
        let f = parse_field(FIELD, Path::new("0/U"), 3).unwrap();
        assert_eq!(f.internal.x(), vec![1.0, 0.25, -3.0]);
        assert_eq!(f.patch("bottom"), Some(&Values::Vector(vec![[0.0; 3]])));
        assert!(f.patch("top").is_none());
    }

    #[test]
    fn expands_a_uniform_field_to_the_mesh() {
        let text = "internalField uniform 1e-6;\nboundaryField { bottom { type zeroGradient; } }\n";
        let f = parse_field(text, Path::new("0/k"), 4).unwrap();
        assert_eq!(f.internal, Values::Scalar(vec![1e-6; 4]));
    }

    fn error_of(text: &str, cells: usize) -> String {
        parse_field(text, Path::new("10/U"), cells).unwrap_err().to_string()
    }

    #[test]
    fn truncated_field_is_rejected_with_file_and_line() {
        let cut = &FIELD[..FIELD.find("(2.5e-1").unwrap() + 4];
        let e = error_of(cut, 3);
        assert!(
            e.contains("10/U") && e.contains("line 13") && e.contains("truncated"),
            "{e}"
        );
    }

    #[test]
    fn wrong_count_is_rejected_naming_the_mesh_size() {
        let e = error_of(FIELD, 4);
        assert!(
            e.contains("line 10") && e.contains("3 values but the mesh has 4"),
            "{e}"
        );
    }

    #[test]
    fn garbage_value_is_rejected_with_its_line() {
        let e = error_of(&FIELD.replace("2.5e-1", "2.5e-1x"), 3);
        assert!(e.contains("line 13") && e.contains("\"2.5e-1x\""), "{e}");
        let e = error_of(&FIELD.replace("2.5e-1", "nan"), 3);
        assert!(e.contains("finite number"), "{e}");
    }

    #[test]
    fn probe_files_give_times_and_x_components() {
        let text = "# Probe 0 (0 0 0)\n#  Time\n 0.005 (1 2 3) 4\n 0.01 (5 6 7) 8\n";
        let s = parse_probes(text, Path::new("U")).unwrap();
        assert_eq!(s.times, vec![0.005, 0.01]);
        assert_eq!(s.values, vec![vec![1.0, 4.0], vec![5.0, 8.0]]);
        let e = parse_probes("# x\n0.005 (1 2 3) 4\n0.01 (5 6\n", Path::new("U"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3"), "{e}");
    }
}

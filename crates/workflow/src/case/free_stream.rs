//! `flow.shape = "series"`: the free stream read from a CSV file of time (s) and velocity
//! (m/s), one row a line, checked row by row before anything runs (docs/physics.md §5). A
//! header line of names and lines starting with `#` are skipped.

use super::CaseError;
use column::{Record, RecordError, Repeat};
use std::path::Path;

/// Reads the record in `path` (run as `repeat` says), naming the file, the line and the fix
/// of whatever is wrong with it.
pub fn read(path: &Path, repeat: Repeat) -> Result<Record, CaseError> {
    let text = std::fs::read(path).map_err(|error| {
        bad(
            path,
            None,
            &format!("cannot be read ({error}); flow.series names it relative to the case file's folder"),
        )
    })?;
    let text =
        String::from_utf8(text).map_err(|_| bad(path, None, "is not text (UTF-8); write it as a CSV of time,u"))?;
    let (lines, times, velocities) = rows(path, &text)?;
    Record::new(&times, &velocities, repeat).map_err(|e| {
        let line = e.row().map(|row| lines[row]);
        let hint = match e {
            RecordError::StartsMoving {
                crossing: Some(row), ..
            } => format!(" (the velocity changes sign at line {})", lines[row]),
            _ => String::new(),
        };
        bad(path, line, &format!("{e}{hint}"))
    })
}

/// A file's rows: each row's line number (from 1), time (s) and velocity (m/s).
type Rows = (Vec<usize>, Vec<f64>, Vec<f64>);

/// The rows of `text` (the file `path`).
fn rows(path: &Path, text: &str) -> Result<Rows, CaseError> {
    let (mut lines, mut times, mut velocities) = (Vec::new(), Vec::new(), Vec::new());
    for (number, line) in text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let numbers: Vec<Option<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
        let header = times.is_empty() && lines.is_empty() && numbers.iter().all(Option::is_none);
        if header {
            lines.push(0);
            continue;
        }
        match numbers[..] {
            [Some(t), Some(u)] => {
                lines.push(number);
                times.push(t);
                velocities.push(u);
            }
            _ => {
                return Err(bad(
                    path,
                    Some(number),
                    &format!(
                    "`{line}` is not two numbers: each row is the time in s and the velocity in m/s, separated by a \
                         comma (a first line of names is a header)"
                ),
                ))
            }
        }
    }
    if lines.first() == Some(&0) {
        lines.remove(0);
    }
    Ok((lines, times, velocities))
}

/// The error for `path` at `line` (from 1), where there is one.
fn bad(path: &Path, line: Option<usize>, why: &str) -> CaseError {
    let at = line.map_or(String::new(), |l| format!(" line {l}"));
    CaseError::Inconsistent(format!("flow.series {}{at}: {why}", path.display()))
}

#[cfg(test)]
mod tests {
    //! The file's rows as the record takes them, and each malformed file refused naming its
    //! line: the reader adds only the line numbers and the file to the record's own checks.

    use super::*;

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("u.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    fn periodic(extra: &str) -> String {
        let mut text = String::from("# a comment\ntime,u\n");
        for i in 0..=20 {
            let t = i as f64 * 0.25;
            text.push_str(&format!("{t},{}\n", (2.0 * std::f64::consts::PI * t / 5.0).sin()));
        }
        text + extra
    }

    #[test]
    fn a_header_and_comments_are_skipped_and_the_period_is_the_records_length() {
        let (_dir, path) = file(&periodic(""));
        let record = read(&path, Repeat::Periodic).unwrap();
        assert_eq!(record.span(), 5.0);
        assert!((record.amplitude() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_malformed_row_is_refused_naming_its_line() {
        let message = |text: &str| {
            let (_dir, path) = file(text);
            read(&path, Repeat::Once).unwrap_err().to_string()
        };
        let text = periodic("5.25,0.1,3\n");
        assert!(
            message(&text).contains("line 24: `5.25,0.1,3` is not two numbers"),
            "{}",
            message(&text)
        );
        let text = periodic("5.0,0.0\n");
        assert!(
            message(&text).contains("line 24: time 5 s is not after"),
            "{}",
            message(&text)
        );
        let text = periodic("5.25,NaN\n");
        assert!(message(&text).contains("line 24: a time or velocity is not a finite number"));
        let missing = read(Path::new("no-such.csv"), Repeat::Once).unwrap_err().to_string();
        assert!(missing.contains("flow.series no-such.csv: cannot be read"), "{missing}");
        let (_dir, path) = file("time,u\n0,0.5\n1,0.2\n2,-0.1\n3,0.5\n");
        let m = read(&path, Repeat::Once).unwrap_err().to_string();
        assert!(
            m.contains("starts at u = 0.5 m/s") && m.contains("changes sign at line 4"),
            "{m}"
        );
    }
}

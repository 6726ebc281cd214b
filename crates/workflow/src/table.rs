//! The one writer of the program's CSV tables (post's figures, the speed–accuracy and fluid
//! sweeps, the stability chart, bench's terms, a column run's profiles): a header, rows of
//! exactly as many cells, a cell quoted where it holds a comma, a quote or a line break
//! (RFC 4180), `#` comment lines, and further tables in the same file after a blank line;
//! written atomically. Each caller formats its own numbers (their precision is part of what
//! the figure says); the writer owns the layout. The run's own series (`series.csv`,
//! `fluid.csv`), appended row by row as the run goes, are written by the run.

use crate::files::write_atomically;
use anyhow::Result;
use std::path::Path;

/// A CSV table being built.
#[derive(Clone, Debug)]
pub struct Csv {
    columns: usize,
    text: String,
}

impl Csv {
    /// A table with the column names `header`.
    pub fn new<S: AsRef<str>>(header: impl IntoIterator<Item = S>) -> Self {
        let mut csv = Csv {
            columns: 0,
            text: String::new(),
        };
        csv.header(header);
        csv
    }

    fn header<S: AsRef<str>>(&mut self, header: impl IntoIterator<Item = S>) {
        let names: Vec<String> = header.into_iter().map(|s| field(s.as_ref())).collect();
        self.columns = names.len();
        self.text += &names.join(",");
        self.text.push('\n');
    }

    /// Adds a row; it must have one cell per column (a program error otherwise).
    pub fn row<S: AsRef<str>>(&mut self, cells: impl IntoIterator<Item = S>) {
        let cells: Vec<String> = cells.into_iter().map(|s| field(s.as_ref())).collect();
        assert_eq!(
            cells.len(),
            self.columns,
            "a row of {} cells in a table of {} columns: {cells:?}",
            cells.len(),
            self.columns
        );
        self.text += &cells.join(",");
        self.text.push('\n');
    }

    /// Adds a comment line `# {line}`.
    pub fn comment(&mut self, line: &str) {
        self.text += "# ";
        self.text += line;
        self.text.push('\n');
    }

    /// Starts another table in the same file, after a blank line, with its own header.
    pub fn section<S: AsRef<str>>(&mut self, header: impl IntoIterator<Item = S>) {
        self.text.push('\n');
        self.header(header);
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Writes the table to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomically(path, self.text.as_bytes())
    }
}

/// A cell as CSV holds it: quoted, with its quotes doubled, where it holds a comma, a quote
/// or a line break.
fn field(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

#[cfg(test)]
mod tests {
    //! The layout of a table: plain cells as they are, a cell with a comma or a quote quoted
    //! with its quotes doubled, comments and a second section; a row of the wrong width is a
    //! program error.

    use super::*;

    #[test]
    fn cells_are_quoted_only_where_csv_needs_it() {
        let mut csv = Csv::new(["setting", "error"]);
        csv.row(["Δt/stable 0.3", "1.5e-3"]);
        csv.row(["E × 2, own load", "say \"hi\""]);
        csv.comment("noise floor: 2.0e-2");
        csv.section(["a", "b", "c"]);
        csv.row(["1", "2", "3"]);
        assert_eq!(
            csv.text(),
            "setting,error\nΔt/stable 0.3,1.5e-3\n\"E × 2, own load\",\"say \"\"hi\"\"\"\n# noise floor: 2.0e-2\n\na,b,c\n1,2,3\n"
        );
    }

    #[test]
    #[should_panic(expected = "a row of 3 cells in a table of 2 columns")]
    fn a_row_of_the_wrong_width_is_refused() {
        Csv::new(["a", "b"]).row(["1", "2", "3"]);
    }
}

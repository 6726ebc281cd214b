//! Progress reporting: an indicatif bar on a terminal, plain log lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::cell::Cell;
use std::io::IsTerminal;
use std::time::Instant;

/// Where progress goes.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    terminal: bool,
}

impl Progress {
    /// Progress on standard error: a bar when it is a terminal.
    pub fn stderr() -> Self {
        Progress {
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// Prints a one-line note.
    pub fn note(&self, message: &str) {
        eprintln!("{message}");
    }

    /// A bar over `total` seconds of simulated time.
    pub fn bar(&self, label: &str, total: f64) -> Bar {
        let bar = if self.terminal {
            let b = ProgressBar::new((total * 1000.0).round() as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:30}] t = {pos} ms of {len} ms, {per_sec}, {eta} left · {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            Some(b)
        } else {
            self.note(&format!("{label} (up to {total} s simulated)"));
            None
        };
        Bar {
            bar,
            started: Instant::now(),
            last_line: Cell::new(0.0),
        }
    }
}

/// One progress bar.
pub struct Bar {
    bar: Option<ProgressBar>,
    started: Instant,
    last_line: Cell<f64>,
}

impl Bar {
    /// Shows simulated time `time` (s) and a message; off a terminal, a line every 10 s of
    /// wall time.
    pub fn update(&self, time: f64, message: &str) {
        match &self.bar {
            Some(b) => {
                b.set_position((time * 1000.0).round() as u64);
                b.set_message(message.to_string());
            }
            None => {
                let wall = self.started.elapsed().as_secs_f64();
                if wall - self.last_line.get() >= 10.0 {
                    eprintln!("  t = {time:.3} s simulated, {wall:.0} s elapsed: {message}");
                    self.last_line.set(wall);
                }
            }
        }
    }

    /// A log line: above the bar on a terminal, on its own line otherwise.
    pub fn line(&self, message: &str) {
        match &self.bar {
            Some(b) => b.println(message),
            None => eprintln!("  {message}"),
        }
    }

    /// Ends the bar with a message.
    pub fn finish(self, message: &str) {
        match self.bar {
            Some(b) => b.finish_with_message(message.to_string()),
            None => eprintln!("  {message} ({:.1} s elapsed)", self.started.elapsed().as_secs_f64()),
        }
    }
}

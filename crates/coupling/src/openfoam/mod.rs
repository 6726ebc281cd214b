//! The OpenFOAM adapter: the stock solvers of an installed OpenFOAM (Debian's `openfoam`
//! package, v1912) run as separate processes on cases this module writes, and their ascii
//! output read back. Nothing is compiled against OpenFOAM.
//!
//! - [`Installation`] finds the binaries and the data folder the solvers need
//!   (`WM_PROJECT_DIR`), and runs one utility in a case folder with its log captured.
//! - [`case`] writes the column cases (pimpleFoam, oscillatory or laminar; boundaryFoam,
//!   steady channel) from the templates in the repository's `openfoam/` folder.
//! - [`fields`] reads field and probe files, rejecting malformed ones with file and line.
//!
//! Every failure is a [`FoamError`] that says what went wrong and what to do about it.

pub mod case;
pub mod fields;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Where to install OpenFOAM from, for error messages.
const INSTALL_HINT: &str = "install it with scripts/install-openfoam.sh (Debian: apt-get install openfoam), \
     or set SHEETFLOW_OPENFOAM_BIN to the folder that holds pimpleFoam";

/// What can go wrong with OpenFOAM.
#[derive(Debug, thiserror::Error)]
pub enum FoamError {
    /// A utility is not installed.
    #[error("OpenFOAM's {program} was not found in {searched}: {INSTALL_HINT}")]
    NotInstalled {
        /// The utility.
        program: String,
        /// Where it was looked for.
        searched: String,
    },
    /// The data folder the solvers need is missing.
    #[error(
        "OpenFOAM's data folder was not found (tried {tried}): set WM_PROJECT_DIR to the folder holding \
         etc/controlDict (Debian: /usr/share/openfoam), or {INSTALL_HINT}"
    )]
    NoProjectDir {
        /// The folders tried.
        tried: String,
    },
    /// A utility exited with an error or printed one.
    #[error("{program} failed in {case} ({status}); from {log}:\n{excerpt}")]
    Failed {
        /// The utility.
        program: String,
        /// The case folder.
        case: PathBuf,
        /// How it ended.
        status: String,
        /// Its log file.
        log: PathBuf,
        /// The lines of the log that matter.
        excerpt: String,
    },
    /// A utility ran past its time limit and was stopped.
    #[error(
        "{program} did not finish within {seconds} s in {case} and was stopped (log: {log}); \
         raise the time limit (coupling.timeout in a coupled run, crosscheck.timeout for validate fluid) \
         if the case is simply long"
    )]
    Timeout {
        /// The utility.
        program: String,
        /// The case folder.
        case: PathBuf,
        /// The limit, s.
        seconds: f64,
        /// Its log file.
        log: PathBuf,
    },
    /// A utility finished but left no output where it should.
    #[error("{program} finished in {case} but produced no output: {what} (log: {log})")]
    NoOutput {
        /// The utility.
        program: String,
        /// The case folder.
        case: PathBuf,
        /// What is missing.
        what: String,
        /// Its log file.
        log: PathBuf,
    },
    /// The socket transport cannot start a solver that can run its hook: OpenFOAM's
    /// `systemCall` refuses root, and no unprivileged way to run it reaches the case.
    #[error("cannot start pimpleFoam for the socket transport in {case}: {why}; {fix}")]
    SolverUnreachable {
        /// The case folder.
        case: PathBuf,
        /// What was tried and why each way failed.
        why: String,
        /// What the user can do.
        fix: String,
    },
    /// The solver ran without its hook holding it in step with the DEM.
    #[error(
        "pimpleFoam in {case} ran on without its hook holding it in step (the hook failed; from {log}):\n{lines}\n\
         check that the hook program can run and reach the socket, or use coupling.transport = \"file\""
    )]
    HookFailed {
        /// The case folder.
        case: PathBuf,
        /// The solver's log.
        log: PathBuf,
        /// The log's lines from the hook or the shell that ran it.
        lines: String,
    },
    /// A file OpenFOAM wrote could not be understood.
    #[error("{}, line {line}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
        /// What is wrong.
        what: String,
    },
    /// OpenFOAM's mesh is not the mesh that was asked for.
    #[error("the OpenFOAM mesh in {case} does not match the column: {what}")]
    MeshMismatch {
        /// The case folder.
        case: PathBuf,
        /// The difference.
        what: String,
    },
    /// A file could not be read or written. The message holds the error's own text, so
    /// it is not also the source (an error chain would print it twice).
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
}

/// An OpenFOAM installation: the folder of its binaries and its data folder.
#[derive(Clone, Debug)]
pub struct Installation {
    /// The folder that holds pimpleFoam, blockMesh, ….
    pub bin: PathBuf,
    /// `WM_PROJECT_DIR`: the folder that holds `etc/controlDict`.
    pub project_dir: PathBuf,
}

/// How long one utility ran.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elapsed {
    /// Wall time, s.
    pub seconds: f64,
}

impl Installation {
    /// Finds OpenFOAM: the binaries in `SHEETFLOW_OPENFOAM_BIN` or else the folder of
    /// `pimpleFoam` on `PATH`; the data folder from `WM_PROJECT_DIR`, else
    /// `/usr/share/openfoam` (Debian), else `share/openfoam` beside the binaries.
    pub fn locate() -> Result<Self, FoamError> {
        let bin = match std::env::var_os("SHEETFLOW_OPENFOAM_BIN") {
            Some(dir) if PathBuf::from(&dir).join("pimpleFoam").is_file() => PathBuf::from(dir),
            Some(dir) => {
                return Err(FoamError::NotInstalled {
                    program: "pimpleFoam".into(),
                    searched: format!("SHEETFLOW_OPENFOAM_BIN = {}", PathBuf::from(dir).display()),
                })
            }
            None => {
                let path = std::env::var_os("PATH").unwrap_or_default();
                std::env::split_paths(&path)
                    .find(|dir| dir.join("pimpleFoam").is_file())
                    .ok_or_else(|| FoamError::NotInstalled {
                        program: "pimpleFoam".into(),
                        searched: "PATH".into(),
                    })?
            }
        };
        let mut tried = Vec::new();
        if let Some(dir) = std::env::var_os("WM_PROJECT_DIR") {
            tried.push(PathBuf::from(dir));
        }
        tried.push(PathBuf::from("/usr/share/openfoam"));
        if let Some(prefix) = bin.parent() {
            tried.push(prefix.join("share/openfoam"));
        }
        let project_dir = tried
            .iter()
            .find(|d| d.join("etc/controlDict").is_file())
            .cloned()
            .ok_or_else(|| FoamError::NoProjectDir {
                tried: tried
                    .iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        Ok(Installation { bin, project_dir })
    }

    /// The path of utility `program`, checked to exist.
    pub fn program(&self, program: &str) -> Result<PathBuf, FoamError> {
        let path = self.bin.join(program);
        if path.is_file() {
            Ok(path)
        } else {
            Err(FoamError::NotInstalled {
                program: program.into(),
                searched: self.bin.display().to_string(),
            })
        }
    }

    /// Runs `program args…` in the case folder `case` with `WM_PROJECT_DIR` set, its output
    /// in `case/log.<program>`, stopping it after `timeout`. A non-zero exit, a
    /// "FOAM FATAL" message in the log or a signal is a [`FoamError::Failed`] quoting the
    /// log's lines that matter.
    pub fn run(&self, program: &str, args: &[&str], case: &Path, timeout: Duration) -> Result<Elapsed, FoamError> {
        let exe = self.program(program)?;
        let log = case.join(format!("log.{program}"));
        let io = |source| FoamError::Io {
            path: log.clone(),
            error: source,
        };
        let out = std::fs::File::create(&log).map_err(io)?;
        let err = out.try_clone().map_err(io)?;
        let started = Instant::now();
        let mut child = Command::new(&exe)
            .args(args)
            .current_dir(case)
            .env("WM_PROJECT_DIR", &self.project_dir)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(|e| FoamError::Io {
                path: exe.clone(),
                error: e,
            })?;
        let status = loop {
            if let Some(status) = child.try_wait().map_err(io)? {
                break status;
            }
            if started.elapsed() > timeout {
                let _ = child.kill();
                let _ = child.wait();
                return Err(FoamError::Timeout {
                    program: program.into(),
                    case: case.to_path_buf(),
                    seconds: timeout.as_secs_f64(),
                    log,
                });
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let seconds = started.elapsed().as_secs_f64();
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        let fatal = text.contains("FOAM FATAL");
        if !status.success() || fatal {
            let status = match (status.code(), fatal) {
                (Some(0), true) => "exit status 0, but it printed FOAM FATAL ERROR".to_string(),
                (Some(code), _) => format!("exit status {code}"),
                (None, _) => "killed by a signal".to_string(),
            };
            return Err(FoamError::Failed {
                program: program.into(),
                case: case.to_path_buf(),
                status,
                log,
                excerpt: excerpt(&text),
            });
        }
        Ok(Elapsed { seconds })
    }
}

/// The lines of a log that explain a failure: the FOAM FATAL block (up to 20 lines from
/// its start), or else the last 12 lines.
pub fn excerpt(log: &str) -> String {
    let lines: Vec<&str> = log.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.contains("FOAM FATAL"))
        .unwrap_or(lines.len().saturating_sub(12));
    let block: Vec<&str> = lines[start..]
        .iter()
        .take(20)
        .copied()
        .filter(|l| !l.trim().is_empty())
        .map(str::trim_end)
        .collect();
    block.iter().map(|l| format!("    {l}")).collect::<Vec<_>>().join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_quotes_the_fatal_block() {
        let log = "Create time\n\nTime = 0.005\n\n--> FOAM FATAL IO ERROR:\nkeyword div(phi,U) is undefined\n\nfile: system/fvSchemes\n\n    From function x\nFOAM exiting\n";
        let e = excerpt(log);
        assert!(
            e.starts_with("    --> FOAM FATAL IO ERROR:") && e.contains("div(phi,U)") && e.contains("FOAM exiting")
        );
        assert!(!e.contains("Create time"));
    }
}

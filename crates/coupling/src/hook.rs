//! The hook run by a pimpleFoam held in lock-step with the DEM (socket transport,
//! [`crate::foam_fluid`]), as the binary `sheetflow-hook SOCKET`: pimpleFoam's
//! `systemCall` function object runs it after every exchange interval; it connects to the
//! orchestrator's Unix socket, says `ready`, and waits for the reply: `go` lets the solver
//! take its next interval (exit 0). When the orchestrator is gone (no socket, a closed
//! connection, anything but `go`) it stops the solver, whose run would otherwise go on
//! unattended: it sends SIGTERM to the solver (its grandparent, the hook being run through
//! `sh -c`) and exits 1.

use crate::protocol::{line, GO, READY};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;

/// The hook program's whole work; its exit status is the process's.
pub fn main() {
    let Some(socket) = std::env::args().nth(1) else {
        eprintln!("usage: sheetflow-hook SOCKET");
        std::process::exit(2);
    };
    let mut stream = match UnixStream::connect(&socket) {
        Ok(stream) => stream,
        Err(e) => stop(&format!("cannot reach the orchestrator's socket {socket}: {e}")),
    };
    let outcome = (|| -> std::io::Result<String> {
        stream.write_all(&line(READY))?;
        let mut reply = String::new();
        BufReader::new(stream).read_line(&mut reply)?;
        Ok(reply)
    })();
    match outcome {
        Ok(reply) if reply.trim() == GO => {}
        Ok(reply) => stop(&format!("the orchestrator at {socket} said {reply:?} instead of {GO}")),
        Err(e) => stop(&format!("the orchestrator at {socket} is gone: {e}")),
    }
}

/// Says why on stderr (the solver's log), stops the solver and exits 1.
fn stop(why: &str) -> ! {
    eprintln!("sheetflow-hook: {why}: stopping the solver");
    stop_solver();
    std::process::exit(1);
}

/// SIGTERM to the grandparent, the solver that ran `sh -c sheetflow-hook …`, but only when
/// it is one: the grandparent's command name must end in "Foam" (pimpleFoam). A hook whose
/// parent died has been handed to another process (init, or a supervisor), and that
/// process's parent must never be signalled.
fn stop_solver() {
    let parent = std::os::unix::process::parent_id();
    let stat = std::fs::read_to_string(format!("/proc/{parent}/stat")).unwrap_or_default();
    // Field 4 of /proc/PID/stat is the parent's pid; the command name (field 2) is in
    // parentheses and may hold spaces, so count from the last ')'.
    let grandparent = stat
        .rsplit_once(')')
        .and_then(|(_, rest)| rest.split_whitespace().nth(1))
        .and_then(|p| p.parse::<u32>().ok());
    let Some(pid) = grandparent.filter(|&p| p > 1) else {
        return;
    };
    let name = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap_or_default();
    if name.trim().ends_with("Foam") {
        let _ = std::process::Command::new("kill")
            .args(["-TERM", &pid.to_string()])
            .status();
    }
}

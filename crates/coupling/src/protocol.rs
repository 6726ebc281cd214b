//! What both ends of an exchange agree on: the stamp every message carries (its exchange
//! number and time, checked by the receiver), and the handshake of the socket transport,
//! where `sheetflow-hook` ([`crate::hook`]) says [`READY`] when its solver has finished an
//! interval and the orchestrator ([`crate::foam_fluid`]) answers [`GO`] to let it take
//! the next. Each message is one line.

/// What the hook says when its solver has finished an exchange interval.
pub const READY: &str = "ready";

/// The orchestrator's answer that lets the solver take its next interval.
pub const GO: &str = "go";

/// A handshake message as the line that carries it on the socket.
pub fn line(message: &str) -> Vec<u8> {
    format!("{message}\n").into_bytes()
}

/// The time and the exchange number a message belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stamp {
    /// The exchange number, from 0 at the start of the run.
    pub exchange: u64,
    /// The simulated time of the exchange, s.
    pub time: f64,
}

/// A message that does not follow the one before it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ExchangeError {
    /// Wrong exchange number or time.
    #[error(
        "{what} message out of order: expected exchange {expected} at t = {expected_time} s, got exchange {got} at \
         t = {got_time} s (a stale file or a partner that skipped or repeated a step)"
    )]
    OutOfOrder {
        /// Which direction.
        what: &'static str,
        /// The exchange number expected.
        expected: u64,
        /// Its time, s.
        expected_time: f64,
        /// The exchange number received.
        got: u64,
        /// Its time, s.
        got_time: f64,
    },
}

impl Stamp {
    /// Checks that `got` is this stamp (within 1e-6 of the exchange interval in time: a stale
    /// message is off by a whole interval, while the two clocks accumulate round-off).
    pub fn expect(&self, got: &Stamp, what: &'static str, interval: f64) -> Result<(), ExchangeError> {
        if got.exchange != self.exchange || (got.time - self.time).abs() > 1e-6 * interval.max(1e-300) {
            return Err(ExchangeError::OutOfOrder {
                what,
                expected: self.exchange,
                expected_time: self.time,
                got: got.exchange,
                got_time: got.time,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_order_message_is_rejected() {
        let expected = Stamp {
            exchange: 4,
            time: 0.01,
        };
        assert!(expected
            .expect(
                &Stamp {
                    exchange: 4,
                    time: 0.01
                },
                "profile",
                2.5e-3
            )
            .is_ok());
        let e = expected
            .expect(
                &Stamp {
                    exchange: 3,
                    time: 0.0075,
                },
                "profile",
                2.5e-3,
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected exchange 4") && e.contains("got exchange 3"), "{e}");
    }

    /// The handshake's lines are the words the other end compares, with their newline.
    #[test]
    fn handshake_lines_end_in_a_newline() {
        assert_eq!(line(READY), b"ready\n");
        assert_eq!(line(GO), b"go\n");
    }
}

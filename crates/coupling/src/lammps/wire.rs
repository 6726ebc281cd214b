//! The frames between the orchestrator and each LAMMPS process, over one TCP connection per
//! process: a tag byte, the payload's length (u64) and the payload, numbers little-endian.
//! The set-up is JSON ([`super::Setup`]); the profiles and the grains' states are arrays of
//! `f64`, sent as their bits, so that both ends hold the same numbers.

use std::io::{self, Read, Write};

/// What a frame carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Tag {
    /// Process → orchestrator, first: its rank and the number of processes.
    Hello = 1,
    /// Orchestrator → process: the run's set-up (JSON).
    Setup = 2,
    /// Orchestrator → process: the fluid's profile for the coming interval.
    Profile = 3,
    /// Process → orchestrator: its grains at an exchange.
    Report = 4,
    /// Process → orchestrator: LAMMPS's restart file of a step is written.
    Restarted = 5,
    /// Process → orchestrator: a failure, in words, before it stops.
    Failed = 6,
}

impl Tag {
    fn from_byte(b: u8) -> io::Result<Tag> {
        Ok(match b {
            1 => Tag::Hello,
            2 => Tag::Setup,
            3 => Tag::Profile,
            4 => Tag::Report,
            5 => Tag::Restarted,
            6 => Tag::Failed,
            _ => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!("unknown frame tag {b}"),
                ))
            }
        })
    }
}

/// Writes one frame.
pub fn send(out: &mut impl Write, tag: Tag, payload: &[u8]) -> io::Result<()> {
    out.write_all(&[tag as u8])?;
    out.write_all(&(payload.len() as u64).to_le_bytes())?;
    out.write_all(payload)?;
    out.flush()
}

/// Reads one frame.
pub fn receive(input: &mut impl Read) -> io::Result<(Tag, Vec<u8>)> {
    let mut head = [0u8; 9];
    input.read_exact(&mut head)?;
    let tag = Tag::from_byte(head[0])?;
    let len = u64::from_le_bytes(head[1..].try_into().expect("eight bytes"));
    if len > 1 << 36 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("a frame of {len} bytes"),
        ));
    }
    let mut payload = vec![0u8; len as usize];
    input.read_exact(&mut payload)?;
    Ok((tag, payload))
}

/// Builds a payload of numbers and arrays.
#[derive(Default)]
pub struct Encoder(pub Vec<u8>);

impl Encoder {
    /// Appends a u64.
    pub fn u64(&mut self, x: u64) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }

    /// Appends an f64 by its bits.
    pub fn f64(&mut self, x: f64) -> &mut Self {
        self.u64(x.to_bits())
    }

    /// Appends an array of f64, its length first.
    pub fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.u64(xs.len() as u64);
        self.0.reserve(8 * xs.len());
        for x in xs {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        self
    }

    /// Appends an array of u32, its length first.
    pub fn u32s(&mut self, xs: &[u32]) -> &mut Self {
        self.u64(xs.len() as u64);
        for x in xs {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
        self
    }
}

/// Reads a payload built by [`Encoder`], in the same order.
pub struct Decoder<'a> {
    bytes: &'a [u8],
}

impl<'a> Decoder<'a> {
    /// A reader of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Decoder { bytes }
    }

    fn take(&mut self, n: usize) -> io::Result<&'a [u8]> {
        if self.bytes.len() < n {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "a frame shorter than its contents",
            ));
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }

    /// The next u64.
    pub fn u64(&mut self) -> io::Result<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("eight bytes")))
    }

    /// The next f64.
    pub fn f64(&mut self) -> io::Result<f64> {
        self.u64().map(f64::from_bits)
    }

    fn len(&mut self, size: usize) -> io::Result<usize> {
        let n = self.u64()? as usize;
        if n.saturating_mul(size) > self.bytes.len() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "an array longer than its frame",
            ));
        }
        Ok(n)
    }

    /// The next array of f64.
    pub fn f64s(&mut self) -> io::Result<Vec<f64>> {
        let n = self.len(8)?;
        let raw = self.take(8 * n)?;
        Ok(raw
            .chunks_exact(8)
            .map(|c| f64::from_bits(u64::from_le_bytes(c.try_into().expect("eight bytes"))))
            .collect())
    }

    /// The next array of u32.
    pub fn u32s(&mut self) -> io::Result<Vec<u32>> {
        let n = self.len(4)?;
        let raw = self.take(4 * n)?;
        Ok(raw
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("four bytes")))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    //! A frame read back is the frame written, bit for bit (NaN, −0 and subnormals included):
    //! both ends of the bridge must hold the same numbers.

    use super::*;

    #[test]
    fn a_frame_of_numbers_reads_back_bit_for_bit() {
        let xs = [0.1, -0.0, f64::NAN, 5e-324, 1e308];
        let mut e = Encoder::default();
        e.u64(7).f64(-2.5).f64s(&xs).u32s(&[1, 9350]);
        let mut wire = Vec::new();
        send(&mut wire, Tag::Report, &e.0).unwrap();
        let (tag, payload) = receive(&mut wire.as_slice()).unwrap();
        assert_eq!(tag, Tag::Report);
        let mut d = Decoder::new(&payload);
        assert_eq!(d.u64().unwrap(), 7);
        assert_eq!(d.f64().unwrap(), -2.5);
        let back = d.f64s().unwrap();
        assert!(back.iter().zip(&xs).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(d.u32s().unwrap(), vec![1, 9350]);
        assert!(d.u64().is_err(), "reading past the end is an error");
    }

    /// A frame cut short is an error, not a panic or a short array.
    #[test]
    fn a_truncated_frame_is_an_error() {
        let mut e = Encoder::default();
        e.f64s(&[1.0, 2.0, 3.0]);
        let mut wire = Vec::new();
        send(&mut wire, Tag::Profile, &e.0).unwrap();
        wire.truncate(wire.len() - 3);
        assert!(receive(&mut wire.as_slice()).is_err());
        let mut d = Decoder::new(&e.0[..e.0.len() - 8]);
        assert!(d.f64s().is_err());
    }
}

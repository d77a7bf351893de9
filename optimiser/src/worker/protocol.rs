//! The worker protocol: what the optimiser and a worker process say to each other over the
//! worker's stdin and stdout. Self-contained, so a worker could as well be placed on another
//! machine (the pipes replaced by a socket): nothing in it refers to the parent's memory, its
//! files, its folder or its process; the FMU is named by an absolute path and its SHA-256.
//!
//! # Frames
//!
//! Every message is one frame: a 4-byte little-endian payload length `n` (at most
//! [`MAX_FRAME`]), then `n` bytes of payload. The payload's first byte is the message kind.
//! Integers are little-endian; an `f64` is its IEEE 754 bit pattern as a `u64`, so values (NaN,
//! ±inf, −0 included) cross bit for bit; `bytes` is a `u32` length and that many bytes; `text`
//! is `bytes` holding UTF-8.
//!
//! # Messages
//!
//! Parent to worker:
//!
//! | kind | message | fields |
//! |---|---|---|
//! | 1 | [`Spec`] (first, once) | magic `b"OPTW"`, `u16` version, `text` the resolved study as JSON ([`crate::resolved::ResolvedStudy`]), `u8` echo the FMU's log (0/1) |
//! | 2 | [`Batch`] | `u32` count `c`, `u32` dimension `d`, then `c` times: `u64` id, `d` `f64` parameter values |
//!
//! Worker to parent:
//!
//! | kind | message | fields |
//! |---|---|---|
//! | 3 | `Ready` (once, after the spec) | magic, `u16` version, `bytes` the folder the worker unpacked the FMU into (for the parent to remove should the worker be killed) |
//! | 4 | `Refused` (instead of `Ready`, then the worker exits) | `text` why |
//! | 5 | `Done`, one per candidate, in the order received, each as soon as it is finished | `u64` id, `u8` 1 then `f64` objective, `u32` count, that many `f64` term values; or `u8` 0 then `text` why the simulation failed |
//!
//! The spec is the study as data: the worker builds the study's simulation from it alone
//! (parsing no command line, opening no study or CSV file) and refuses an FMU whose SHA-256
//! differs from the one the spec names. A worker works through its candidates one at a time
//! and reports each outcome when it is done, so the parent always knows which candidate a
//! worker is on: the first it has sent and not had back. A worker exits when its stdin closes.
//! A parent meeting another version, or a frame it cannot decode, stops that worker.

use crate::evaluate::{Evaluation, Outcome};
use std::ffi::OsString;
use std::io::{self, Read, Write};
use std::path::PathBuf;

/// Bumped on any change to a frame's layout.
pub const VERSION: u16 = 3;
const MAGIC: &[u8; 4] = b"OPTW";
/// The longest payload accepted (64 MiB): a longer length is a broken stream, not a message.
pub const MAX_FRAME: u32 = 64 << 20;

const SPEC: u8 = 1;
const BATCH: u8 = 2;
const READY: u8 = 3;
const REFUSED: u8 = 4;
const DONE: u8 = 5;

/// What a worker needs to build a study's simulation: the resolved study.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// [`crate::resolved::ResolvedStudy`] as JSON.
    pub study: String,
    pub echo_log: bool,
}

/// Candidates to simulate, each with an id the outcome will carry.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    pub candidates: Vec<(u64, Vec<f64>)>,
}

/// A worker's message.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    Ready { folder: PathBuf },
    Refused(String),
    Done { id: u64, outcome: Outcome },
}

/// A parent's message.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    Spec(Spec),
    Batch(Batch),
}

fn bad(what: impl Into<String>) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, what.into())
}

/// Writes `payload` as one frame and flushes.
pub fn write_frame(w: &mut impl Write, payload: &[u8]) -> io::Result<()> {
    let n = u32::try_from(payload.len())
        .ok()
        .filter(|&n| n <= MAX_FRAME)
        .ok_or_else(|| bad(format!("a frame of {} bytes is too long", payload.len())))?;
    w.write_all(&n.to_le_bytes())?;
    w.write_all(payload)?;
    w.flush()
}

/// Reads one frame's payload; `None` at a clean end of the stream (before a length).
pub fn read_frame(r: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut len = [0u8; 4];
    let mut got = 0;
    while got < 4 {
        match r.read(&mut len[got..]) {
            Ok(0) if got == 0 => return Ok(None),
            Ok(0) => return Err(bad("the stream ended inside a frame's length")),
            Ok(k) => got += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    let n = u32::from_le_bytes(len);
    if n > MAX_FRAME {
        return Err(bad(format!(
            "a frame of {n} bytes: longer than {MAX_FRAME}"
        )));
    }
    let mut payload = vec![0; n as usize];
    r.read_exact(&mut payload)?;
    Ok(Some(payload))
}

/// Payload builder.
#[derive(Default)]
struct Out(Vec<u8>);

impl Out {
    fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn f64(&mut self, v: f64) -> &mut Self {
        self.u64(v.to_bits())
    }
    fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.u32(b.len() as u32);
        self.0.extend_from_slice(b);
        self
    }
    fn magic(&mut self) -> &mut Self {
        self.0.extend_from_slice(MAGIC);
        self.u16(VERSION)
    }
}

/// Payload reader; every read checks the length.
struct In<'a>(&'a [u8]);

impl In<'_> {
    fn take(&mut self, n: usize) -> io::Result<&[u8]> {
        if self.0.len() < n {
            return Err(bad("a message ends early"));
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u8(&mut self) -> io::Result<u8> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> io::Result<u16> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    fn u32(&mut self) -> io::Result<u32> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> io::Result<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> io::Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn bytes(&mut self) -> io::Result<Vec<u8>> {
        let n = self.u32()? as usize;
        Ok(self.take(n)?.to_vec())
    }
    fn text(&mut self) -> io::Result<String> {
        String::from_utf8(self.bytes()?).map_err(|_| bad("a text field is not UTF-8"))
    }
    /// A count of items at least `each` bytes long, checked against what is left, so a
    /// corrupt count cannot make a huge allocation.
    fn count(&mut self, each: usize) -> io::Result<usize> {
        let n = self.u32()? as usize;
        if n.saturating_mul(each.max(1)) > self.0.len() {
            return Err(bad(format!("a count of {n} items overruns the message")));
        }
        Ok(n)
    }
    fn magic(&mut self) -> io::Result<()> {
        if self.take(4)? != MAGIC {
            return Err(bad("not an optimiser worker message (no OPTW magic)"));
        }
        match self.u16()? {
            VERSION => Ok(()),
            v => Err(bad(format!(
                "worker protocol version {v}: expected {VERSION}"
            ))),
        }
    }
    fn end(&self) -> io::Result<()> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(bad(format!("{} bytes after the message", self.0.len())))
        }
    }
}

#[cfg(unix)]
fn os_bytes(s: &std::ffi::OsStr) -> Vec<u8> {
    use std::os::unix::ffi::OsStrExt;
    s.as_bytes().to_vec()
}

#[cfg(unix)]
fn os_string(b: Vec<u8>) -> OsString {
    use std::os::unix::ffi::OsStringExt;
    OsString::from_vec(b)
}

#[cfg(not(unix))]
fn os_bytes(s: &std::ffi::OsStr) -> Vec<u8> {
    s.to_string_lossy().into_owned().into_bytes()
}

#[cfg(not(unix))]
fn os_string(b: Vec<u8>) -> OsString {
    String::from_utf8_lossy(&b).into_owned().into()
}

impl Request {
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Out::default();
        match self {
            Request::Spec(s) => {
                o.u8(SPEC).magic().bytes(s.study.as_bytes());
                o.u8(s.echo_log as u8);
            }
            Request::Batch(b) => {
                let d = b.candidates.first().map_or(0, |(_, x)| x.len());
                o.u8(BATCH).u32(b.candidates.len() as u32).u32(d as u32);
                for (id, x) in &b.candidates {
                    assert_eq!(
                        x.len(),
                        d,
                        "every candidate of a batch has the same dimension"
                    );
                    o.u64(*id);
                    for v in x {
                        o.f64(*v);
                    }
                }
            }
        }
        o.0
    }

    pub fn decode(payload: &[u8]) -> io::Result<Request> {
        let mut i = In(payload);
        let r = match i.u8()? {
            SPEC => {
                i.magic()?;
                let study = i.text()?;
                let echo_log = i.u8()? != 0;
                Request::Spec(Spec { study, echo_log })
            }
            BATCH => {
                let n = i.u32()? as usize;
                let d = i.u32()? as usize;
                let each = 8 + 8 * d;
                if n.saturating_mul(each) != i.0.len() {
                    return Err(bad(format!(
                        "a batch of {n} candidates of {d} values is not {} bytes",
                        i.0.len()
                    )));
                }
                let candidates = (0..n)
                    .map(|_| {
                        let id = i.u64()?;
                        let x = (0..d).map(|_| i.f64()).collect::<io::Result<_>>()?;
                        Ok((id, x))
                    })
                    .collect::<io::Result<_>>()?;
                Request::Batch(Batch { candidates })
            }
            k => return Err(bad(format!("message kind {k} is not a request"))),
        };
        i.end()?;
        Ok(r)
    }
}

impl Reply {
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Out::default();
        match self {
            Reply::Ready { folder } => {
                o.u8(READY).magic().bytes(&os_bytes(folder.as_os_str()));
            }
            Reply::Refused(why) => {
                o.u8(REFUSED).bytes(why.as_bytes());
            }
            Reply::Done { id, outcome } => {
                o.u8(DONE).u64(*id);
                match outcome {
                    Ok(e) => {
                        o.u8(1).f64(e.objective).u32(e.terms.len() as u32);
                        for t in &e.terms {
                            o.f64(*t);
                        }
                        for list in [&e.metrics, &e.objectives, &e.constraints] {
                            o.u32(list.len() as u32);
                            for v in list {
                                o.f64(*v);
                            }
                        }
                    }
                    Err(why) => {
                        o.u8(0).bytes(why.as_bytes());
                    }
                }
            }
        }
        o.0
    }

    pub fn decode(payload: &[u8]) -> io::Result<Reply> {
        let mut i = In(payload);
        let r = match i.u8()? {
            READY => {
                i.magic()?;
                Reply::Ready {
                    folder: PathBuf::from(os_string(i.bytes()?)),
                }
            }
            REFUSED => Reply::Refused(i.text()?),
            DONE => {
                let id = i.u64()?;
                let outcome = match i.u8()? {
                    1 => {
                        let objective = i.f64()?;
                        let n = i.count(8)?;
                        let terms = (0..n).map(|_| i.f64()).collect::<io::Result<_>>()?;
                        let mut list = || -> io::Result<Vec<f64>> {
                            let n = i.count(8)?;
                            (0..n).map(|_| i.f64()).collect()
                        };
                        let (metrics, objectives, constraints) = (list()?, list()?, list()?);
                        Ok(Evaluation {
                            objective,
                            terms,
                            metrics,
                            objectives,
                            constraints,
                        })
                    }
                    0 => Err(i.text()?),
                    k => return Err(bad(format!("outcome tag {k}: expected 0 or 1"))),
                };
                Reply::Done { id, outcome }
            }
            k => return Err(bad(format!("message kind {k} is not a reply"))),
        };
        i.end()?;
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn through_a_pipe(payloads: &[Vec<u8>]) -> Vec<Vec<u8>> {
        let mut wire = vec![];
        for p in payloads {
            write_frame(&mut wire, p).unwrap();
        }
        let mut r = &wire[..];
        let mut out = vec![];
        while let Some(p) = read_frame(&mut r).unwrap() {
            out.push(p);
        }
        out
    }

    #[test]
    fn every_message_crosses_bit_for_bit() {
        let odd = [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            f64::MIN_POSITIVE / 3.0,
            0.1 + 0.2,
            -123456.789e200,
        ];
        let requests = [
            Request::Spec(Spec {
                study: "{\"name\": \"ü b\"}".into(),
                echo_log: true,
            }),
            Request::Batch(Batch {
                candidates: vec![(7, odd[..4].to_vec()), (u64::MAX, odd[4..].to_vec())],
            }),
            Request::Batch(Batch { candidates: vec![] }),
        ];
        let replies = [
            Reply::Ready {
                folder: "/tmp/optimiser-fmu-x".into(),
            },
            Reply::Refused("no Real parameter \"p\"".into()),
            Reply::Done {
                id: 1 << 40,
                outcome: Ok(Evaluation {
                    objective: odd[0],
                    terms: odd.to_vec(),
                    metrics: odd[1..].to_vec(),
                    objectives: vec![odd[0], odd[2]],
                    constraints: odd[3..].to_vec(),
                }),
            },
            Reply::Done {
                id: 0,
                outcome: Err("fmi2DoStep returned fmi2Error (é)".into()),
            },
        ];
        let frames = through_a_pipe(&requests.iter().map(Request::encode).collect::<Vec<_>>());
        for (r, f) in requests.iter().zip(&frames) {
            let back = Request::decode(f).unwrap();
            // NaN != NaN, so compare the encodings of what came back.
            assert_eq!(back.encode(), r.encode());
            if let (Request::Batch(a), Request::Batch(b)) = (r, &back) {
                for ((_, x), (_, y)) in a.candidates.iter().zip(&b.candidates) {
                    let bits = |v: &Vec<f64>| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(x), bits(y));
                }
            }
        }
        assert!(
            matches!(&Request::decode(&frames[0]).unwrap(), Request::Spec(s) if s.study.contains("ü b") && s.echo_log)
        );
        let frames = through_a_pipe(&replies.iter().map(Reply::encode).collect::<Vec<_>>());
        for (r, f) in replies.iter().zip(&frames) {
            assert_eq!(Reply::decode(f).unwrap().encode(), r.encode());
        }
        match Reply::decode(&frames[2]).unwrap() {
            Reply::Done { id, outcome: Ok(e) } => {
                assert_eq!(id, 1 << 40);
                let bits: Vec<u64> = e.terms.iter().map(|v| v.to_bits()).collect();
                assert_eq!(bits, odd.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
                let bits: Vec<u64> = e.metrics.iter().map(|v| v.to_bits()).collect();
                assert_eq!(
                    bits,
                    odd[1..].iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn broken_streams_and_messages_are_errors_not_panics() {
        // A length past the cap, a stream ending inside a frame.
        let mut r = &(MAX_FRAME + 1).to_le_bytes()[..];
        assert!(read_frame(&mut r).is_err());
        let mut r = &[5u8, 0, 0, 0, 1, 2][..];
        assert!(read_frame(&mut r).is_err());
        let mut r = &[5u8, 0][..];
        assert!(read_frame(&mut r).is_err());
        // Truncated, padded, unknown, wrong version, absurd counts.
        let done = Reply::Done {
            id: 1,
            outcome: Ok(Evaluation {
                objective: 1.0,
                terms: vec![1.0, 2.0],
                metrics: vec![3.0],
                objectives: vec![1.0],
                constraints: vec![],
            }),
        }
        .encode();
        for cut in 0..done.len() {
            assert!(Reply::decode(&done[..cut]).is_err(), "cut at {cut}");
        }
        let mut long = done.clone();
        long.push(0);
        assert!(Reply::decode(&long).is_err());
        assert!(Reply::decode(&[9]).is_err());
        assert!(Request::decode(&done).is_err());
        let mut v2 = Reply::Ready {
            folder: "/x".into(),
        }
        .encode();
        v2[5] = (VERSION + 1) as u8;
        let e = Reply::decode(&v2).unwrap_err().to_string();
        let (got, want) = (
            format!("version {}", VERSION + 1),
            format!("expected {VERSION}"),
        );
        assert!(e.contains(&got) && e.contains(&want), "{e}");
        let mut huge = vec![BATCH];
        huge.extend(u32::MAX.to_le_bytes());
        huge.extend(u32::MAX.to_le_bytes());
        assert!(Request::decode(&huge).is_err());
    }
}

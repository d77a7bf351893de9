//! FMU states (`fmi2GetFMUstate`): a per-instance registry, and their checked byte form
//! (`fmi2SerializeFMUstate`).
//!
//! The registry hands out handles, not addresses: a handle is a number (a process-wide
//! counter, never reused) in the `fmi2FMUstate` pointer. A handle is looked up by value in the
//! instance's own registry, so a foreign, freed or other instance's pointer is refused
//! without ever being dereferenced. States are freed with the instance.
//!
//! Byte layout (little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `FMI2XST\0` |
//! | 4 | format version, u32 ([`VERSION`]) |
//! | 8 | total length in bytes, u64 |
//! | 4 + g | GUID length g (u32), GUID (UTF-8) |
//! | 4 | phase, u32 (a [`Phase`] bit; one of [`allowed::STATE_PHASES`]) |
//! | 8 | start time (s), f64 |
//! | 8 | time (s), f64 |
//! | 1 | stop time defined, u8 (0 or 1) |
//! | 8 | stop time (s), f64 (0 when not defined) |
//! | 4 + 8p | number of parameters p (u32), then each parameter's value in value-reference order |
//! | 4 + 8n | number of state values n (u32), then [`Model::save_state`]'s values |
//! | 4 | CRC-32 (IEEE) of every byte before it |
//!
//! Deserialisation checks all of it, each parameter as `fmi2SetReal` does
//! ([`crate::Variable::check`]), and builds the state apart: on any error the instance and its
//! registry are unchanged.
#![forbid(unsafe_code)]

use crate::lifecycle::{self as allowed, Phase};
use crate::model::{Model, Stage};
use crate::Num;
use fmi_sys::fmi2 as sys;
use std::sync::atomic::{AtomicUsize, Ordering};

pub const MAGIC: &[u8; 8] = b"FMI2XST\0";
pub const VERSION: u32 = 1;
/// Relative tolerance on communication points: masters compute them as `t0 + n·h` or `t + h`.
pub const TIME_TOL: f64 = 1e-9;

/// States alive in the process (all instances): for tests that states are freed.
static LIVE: AtomicUsize = AtomicUsize::new(0);
/// The next handle; 0 is never one (it is NULL).
static NEXT: AtomicUsize = AtomicUsize::new(1);

/// How many FMU states are allocated in this process, over all instances of all models.
pub fn live_states() -> usize {
    LIVE.load(Ordering::SeqCst)
}

/// The instance's life-cycle values a state holds beside the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    pub phase: Phase,
    pub start_time: f64,
    pub time: f64,
    pub stop_time: Option<f64>,
}

pub struct Snapshot<M> {
    pub clock: Clock,
    pub model: M,
}

impl<M> Snapshot<M> {
    pub fn new(clock: Clock, model: M) -> Self {
        LIVE.fetch_add(1, Ordering::SeqCst);
        Snapshot { clock, model }
    }
}

impl<M> Drop for Snapshot<M> {
    fn drop(&mut self) {
        LIVE.fetch_sub(1, Ordering::SeqCst);
    }
}

pub struct Registry<M> {
    entries: Vec<(usize, Snapshot<M>)>,
}

fn unknown(h: sys::fmi2FMUstate) -> String {
    format!(
        "FMU state {h:p} is not one this instance holds: it was freed, belongs to another \
         instance, or was never handed out by fmi2GetFMUstate or fmi2DeSerializeFMUstate"
    )
}

impl<M> Registry<M> {
    pub fn new() -> Self {
        Registry {
            entries: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Keeps `s` and returns its new handle.
    pub fn insert(&mut self, s: Snapshot<M>) -> sys::fmi2FMUstate {
        let id = NEXT.fetch_add(1, Ordering::Relaxed);
        self.entries.push((id, s));
        std::ptr::without_provenance_mut(id)
    }

    fn position(&self, h: sys::fmi2FMUstate) -> Result<usize, String> {
        if h.is_null() {
            return Err("the FMU state is NULL".into());
        }
        self.entries
            .iter()
            .position(|(id, _)| *id == h.addr())
            .ok_or_else(|| unknown(h))
    }

    pub fn get(&self, h: sys::fmi2FMUstate) -> Result<&Snapshot<M>, String> {
        let i = self.position(h)?;
        Ok(&self.entries[i].1)
    }

    pub fn get_mut(&mut self, h: sys::fmi2FMUstate) -> Result<&mut Snapshot<M>, String> {
        let i = self.position(h)?;
        Ok(&mut self.entries[i].1)
    }

    /// Frees the state `h`.
    pub fn remove(&mut self, h: sys::fmi2FMUstate) -> Result<(), String> {
        let i = self.position(h)?;
        self.entries.swap_remove(i);
        Ok(())
    }
}

impl<M> Default for Registry<M> {
    fn default() -> Self {
        Self::new()
    }
}

fn n_params<M: Model>() -> usize {
    M::DESCRIPTION.parameters().count()
}

/// Size of the serialised form of a state of `M` (bytes).
pub fn serialized_size<M: Model>() -> usize {
    8 + 4
        + 8
        + 4
        + M::DESCRIPTION.guid.len()
        + 4
        + 8
        + 8
        + 1
        + 8
        + 4
        + 8 * n_params::<M>()
        + 4
        + 8 * M::STATE_LEN
        + 4
}

fn stage(phase: Phase) -> Stage {
    match phase {
        Phase::Instantiated | Phase::InitializationMode => Stage::Initialization,
        _ => Stage::Simulation,
    }
}

pub fn serialize<M: Model>(s: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let size = serialized_size::<M>();
    let guid = M::DESCRIPTION.guid.as_bytes();
    let params = M::DESCRIPTION
        .parameters()
        .map(|v| s.model.get_real(v.vr, stage(s.clock.phase)))
        .collect::<Result<Vec<f64>, String>>()?;
    let mut state = vec![0.0; M::STATE_LEN];
    s.model.save_state(&mut state);

    let mut b = Vec::with_capacity(size);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&(size as u64).to_le_bytes());
    b.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    b.extend_from_slice(guid);
    b.extend_from_slice(&(s.clock.phase as u32).to_le_bytes());
    b.extend_from_slice(&s.clock.start_time.to_le_bytes());
    b.extend_from_slice(&s.clock.time.to_le_bytes());
    b.push(s.clock.stop_time.is_some() as u8);
    b.extend_from_slice(&s.clock.stop_time.unwrap_or(0.0).to_le_bytes());
    for list in [&params, &state] {
        b.extend_from_slice(&(list.len() as u32).to_le_bytes());
        for v in list {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    debug_assert_eq!(b.len(), size);
    Ok(b)
}

/// Reads fields front to back; every read is bounds-checked (the length was checked first,
/// so a failure here means a length field lies).
struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let (head, tail) = self
            .rest
            .split_first_chunk::<N>()
            .ok_or_else(|| format!("serialized FMU state ends inside {what}"))?;
        self.rest = tail;
        Ok(*head)
    }
    fn bytes(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if n > self.rest.len() {
            return Err(format!("serialized FMU state ends inside {what}"));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        self.take::<4>(what).map(u32::from_le_bytes)
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        self.take::<8>(what).map(f64::from_le_bytes)
    }
    /// A count that must be `expected`, then that many f64s.
    fn f64s(&mut self, what: &str, expected: usize) -> Result<Vec<f64>, String> {
        let n = self.u32(what)? as usize;
        if n != expected {
            return Err(format!(
                "serialized FMU state has {n} {what}: expected {expected}"
            ));
        }
        (0..n).map(|_| self.f64(what)).collect()
    }
}

fn finite_time(name: &str, t: f64) -> Result<(), String> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "serialized FMU state: {name} = {t} s: expected a finite time"
        ))
    }
}

pub fn deserialize<M: Model>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let size = serialized_size::<M>();
    let guid = M::DESCRIPTION.guid;
    if bytes.len() != size {
        return Err(format!(
            "serialized FMU state has {} bytes: expected {size} (from fmi2SerializeFMUstate of \
             this FMU, GUID {guid})",
            bytes.len()
        ));
    }
    let mut r = Reader { rest: bytes };
    if &r.take::<8>("the magic")? != MAGIC {
        return Err(format!(
            "serialized FMU state does not start with the magic {:?}: it is not an FMU state of \
             this FMU (GUID {guid})",
            String::from_utf8_lossy(&MAGIC[..7])
        ));
    }
    let version = r.u32("the format version")?;
    if version != VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}: expected {VERSION}"
        ));
    }
    let length = u64::from_le_bytes(r.take::<8>("the length")?);
    if length != size as u64 {
        return Err(format!(
            "serialized FMU state says its length is {length} bytes: expected {size}"
        ));
    }
    let (body, crc) = bytes.split_at(size - 4);
    let stored = u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]);
    let computed = crc32fast::hash(body);
    if stored != computed {
        return Err(format!(
            "serialized FMU state is corrupted: its checksum is {stored:#010x}, its bytes give \
             {computed:#010x} (CRC-32)"
        ));
    }
    let g = r.u32("the GUID length")? as usize;
    let got = r.bytes(g, "the GUID")?;
    if got != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state is of the FMU with GUID {}: expected {guid}, this one's",
            String::from_utf8_lossy(got)
        ));
    }
    let bits = r.u32("the phase")?;
    let phase = Phase::from_bits(bits)
        .filter(|p| allowed::STATE_PHASES.allows(*p))
        .ok_or_else(|| {
            let name = Phase::from_bits(bits).map_or("unknown", |p| p.name());
            format!(
                "serialized FMU state: phase = {bits} ({name}) is not one an FMU state can be \
                 taken in: expected one of {}",
                allowed::STATE_PHASES.names()
            )
        })?;
    let start_time = r.f64("the start time")?;
    let time = r.f64("the time")?;
    let flag = r.take::<1>("the stop-time flag")?[0];
    let stop = r.f64("the stop time")?;
    finite_time("startTime", start_time)?;
    finite_time("time", time)?;
    if time < start_time {
        return Err(format!(
            "serialized FMU state: time = {time} s is before startTime = {start_time} s"
        ));
    }
    let stop_time = match flag {
        0 if stop == 0.0 => None,
        0 => {
            return Err(format!(
                "serialized FMU state: stopTime = {stop} s with the stop-time flag 0: expected 0"
            ))
        }
        1 => {
            finite_time("stopTime", stop)?;
            if stop < start_time || time > stop + TIME_TOL * (1.0 + stop.abs()) {
                return Err(format!(
                    "serialized FMU state: times out of order: expected startTime = \
                     {start_time} s <= time = {time} s <= stopTime = {stop} s"
                ));
            }
            Some(stop)
        }
        f => {
            return Err(format!(
                "serialized FMU state: stop-time flag = {f}: expected 0 or 1"
            ))
        }
    };
    let params = r.f64s("parameters", n_params::<M>())?;
    let state = r.f64s("state values", M::STATE_LEN)?;
    let mut vrs = Vec::with_capacity(params.len());
    for (v, &value) in M::DESCRIPTION.parameters().zip(&params) {
        v.check(value)
            .map_err(|e| format!("serialized FMU state: {e}"))?;
        vrs.push(v.vr);
    }
    if let Some(i) = state.iter().position(|v| !v.is_finite()) {
        return Err(format!(
            "serialized FMU state: state value {i} = {}: expected a finite value",
            Num(state[i])
        ));
    }
    let mut model = M::new()?;
    model
        .set_real(&vrs, &params, Stage::Initialization)
        .map_err(|e| format!("serialized FMU state: {e}"))?;
    model
        .load_state(&state)
        .map_err(|e| format!("serialized FMU state: {e}"))?;
    let clock = Clock {
        phase,
        start_time,
        time,
        stop_time,
    };
    Ok(Snapshot::new(clock, model))
}

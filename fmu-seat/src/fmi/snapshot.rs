//! FMU states (`fmi2GetFMUstate`) and their byte form (`fmi2SerializeFMUstate`).
//!
//! Byte layout, little-endian: magic `SEATFMU1`, the GUID (38 bytes), phase (u32), time,
//! stop-time flag (u8) and stop time, then f64s: every parameter in value-reference order,
//! the 16 states, the 2 inputs and their 2 derivatives. Other lengths, magics or GUIDs are
//! refused, so a state from another FMU (or another build of this one) is never loaded.
#![forbid(unsafe_code)]

use super::lifecycle::Phase;
use crate::description::{start_params, Kind, GUID, VARIABLES};
use crate::model::{InputVec, Seat, StateVec, NINPUT, NSTATE};

const MAGIC: &[u8; 8] = b"SEATFMU1";
/// Marks a live `Snapshot` so a pointer that is not one is caught before it is used.
const TAG: u64 = 0x5345_4154_5354_4154;

#[derive(Clone, Debug)]
pub struct Snapshot {
    tag: u64,
    pub phase: Phase,
    pub time: f64,
    pub stop_time: Option<f64>,
    pub seat: Seat,
}

fn n_params() -> usize {
    VARIABLES
        .iter()
        .filter(|v| matches!(v.kind, Kind::Param { .. }))
        .count()
}

/// Size of the serialised form (bytes).
pub fn serialized_size() -> usize {
    MAGIC.len() + GUID.len() + 4 + 8 + 1 + 8 + 8 * (n_params() + NSTATE + 2 * NINPUT)
}

impl Snapshot {
    pub fn new(phase: Phase, time: f64, stop_time: Option<f64>, seat: Seat) -> Self {
        Snapshot {
            tag: TAG,
            phase,
            time,
            stop_time,
            seat,
        }
    }

    pub fn is_valid(&self) -> bool {
        self.tag == TAG
    }

    pub fn serialize(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(serialized_size());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(GUID.as_bytes());
        b.extend_from_slice(&(self.phase as u32).to_le_bytes());
        b.extend_from_slice(&self.time.to_le_bytes());
        b.push(self.stop_time.is_some() as u8);
        b.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        let p = self.seat.params();
        let values = VARIABLES
            .iter()
            .filter_map(|v| match v.kind {
                Kind::Param { get, .. } => Some(get(p)),
                _ => None,
            })
            .chain(self.seat.state().iter().copied())
            .chain(self.seat.inputs().iter().copied())
            .chain(self.seat.input_derivatives().iter().copied());
        for v in values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        debug_assert_eq!(b.len(), serialized_size());
        b
    }

    pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
        if bytes.len() != serialized_size() {
            return Err(format!(
                "serialized FMU state has {} bytes: expected {} (from fmi2SerializeFMUstate of this FMU)",
                bytes.len(),
                serialized_size()
            ));
        }
        let (magic, rest) = bytes.split_at(MAGIC.len());
        let (guid, mut rest) = rest.split_at(GUID.len());
        if magic != MAGIC || guid != GUID.as_bytes() {
            return Err(format!(
                "serialized FMU state is not one of this FMU's (GUID {GUID})"
            ));
        }
        let mut take = |n: usize| {
            let (head, tail) = rest.split_at(n);
            rest = tail;
            head
        };
        let phase_bits = u32::from_le_bytes(take(4).try_into().unwrap());
        let phase = Phase::from_bits(phase_bits)
            .ok_or_else(|| format!("serialized FMU state has an unknown phase {phase_bits}"))?;
        let time = f64::from_le_bytes(take(8).try_into().unwrap());
        let has_stop = take(1)[0] != 0;
        let stop = f64::from_le_bytes(take(8).try_into().unwrap());
        let mut f64s = rest
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()));
        let mut params = start_params();
        for v in &VARIABLES {
            if let Kind::Param { set, .. } = v.kind {
                set(&mut params, f64s.next().unwrap());
            }
        }
        let z = StateVec::from_iterator(f64s.by_ref().take(NSTATE));
        let u = InputVec::from_iterator(f64s.by_ref().take(NINPUT));
        let du = InputVec::from_iterator(f64s.by_ref().take(NINPUT));
        if !(time.is_finite()
            && z.iter()
                .chain(u.iter())
                .chain(du.iter())
                .all(|v| v.is_finite()))
        {
            return Err("serialized FMU state holds non-finite values".into());
        }
        let mut seat = Seat::new(params).map_err(|e| format!("serialized FMU state: {e}"))?;
        seat.set_state(z);
        for j in 0..NINPUT {
            seat.set_input(j, u[j]);
            seat.set_input_derivative(j, du[j]);
        }
        Ok(Snapshot::new(phase, time, has_stop.then_some(stop), seat))
    }
}

//! The quarter car as pure mathematics: parameters, the state-space system, its exact
//! discretisation and the stepping simulation. Nothing here knows about FMI.
//!
//! Displacements are from the static equilibrium under gravity with the seat pressing on
//! the floor with `F_static` (N, positive up), positive up:
//!
//! ```text
//! m_s ẍ_s = −k_s (x_s − x_u) − c_s (ẋ_s − ẋ_u) + (F_seat − F_static)
//! m_u ẍ_u =  k_s (x_s − x_u) + c_s (ẋ_s − ẋ_u) − k_t (x_u − z_r) − c_t (ẋ_u − ż_r)
//! ```
//!
//! State `z = [x_s, x_u, ẋ_s, ẋ_u]`, inputs `u = [z_r, F_seat − F_static]`, `ż = A z + B₀ u
//! + B₁ u̇` (`B₁` carries the tyre damper's `c_t ż_r`).
#![forbid(unsafe_code)]

use crate::road::{Phasors, Road, Tape, Turn, BINS, CLASSES, RESYNC};
use nalgebra::{SMatrix, SVector};
use std::fmt;
use std::sync::Arc;

/// Standard gravity (m/s²), for the static loads: a constant of the model.
pub const G: f64 = 9.80665;
pub const NSTATE: usize = 4;
pub const NINPUT: usize = 2;
const NAUG: usize = NSTATE + 2 * NINPUT;
/// Step sizes whose maps are kept.
const CACHE: usize = 4;

pub type StateVec = SVector<f64, NSTATE>;
/// Values an FMU state holds beside the parameters: [`QuarterCar::save`].
pub const STATE_LEN: usize = 10 + 2 * BINS;
pub type InputVec = SVector<f64, NINPUT>;

/// Every parameter, in the units of the model description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Sprung mass (kg), without the seat and driver.
    pub m_s: f64,
    /// Unsprung mass (kg).
    pub m_u: f64,
    /// Suspension stiffness (N/m) and damping (N·s/m).
    pub k_s: f64,
    pub c_s: f64,
    /// Tyre stiffness (N/m) and damping (N·s/m).
    pub k_t: f64,
    pub c_t: f64,
    /// The seat's static force on the floor (N, positive up; negative: it presses down).
    pub f_static: f64,
    /// 0: `Gd(n0)` from `road_gd0`; 1..8: ISO 8608 class A..H.
    pub road_class: f64,
    /// `Gd(n0)` (m³).
    pub road_gd0: f64,
    /// Speed (m/s).
    pub road_speed: f64,
    pub road_seed: f64,
    /// 0: the internal road; 1: the input `z_r_in`.
    pub road_external: f64,
}

/// Start values: the IRI "Golden Car" quarter car (ASTM E1926; Sayers, Gillespie and
/// Queiroz, World Bank Technical Paper 45, 1986: `k_t/m_s = 653 s⁻²`, `k_s/m_s = 63.3 s⁻²`,
/// `c_s/m_s = 6.0 s⁻¹`, `m_u/m_s = 0.15`) scaled to a sprung mass of 250 kg; the load of
/// the default seat and driver (96.3919 kg); class C at 20 m/s.
pub const START: Params = Params {
    m_s: 250.0,
    m_u: 37.5,
    k_s: 15825.0,
    c_s: 1500.0,
    k_t: 163250.0,
    c_t: 0.0,
    f_static: -945.281626135,
    road_class: 3.0,
    road_gd0: 256e-6,
    road_speed: 20.0,
    road_seed: 1.0,
    road_external: 0.0,
};

/// A parameter the model refuses beyond the ranges the FMI layer checks.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError(pub String);

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

fn whole(name: &str, v: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v.fract() == 0.0 && (0.0..=hi).contains(&v) {
        Ok(())
    } else {
        Err(ParamError(format!(
            "{name} = {v}: expected a whole number from 0 to {hi}"
        )))
    }
}

impl Params {
    /// What the FMI layer cannot check from `[min, max]`: whole numbers, positive physics.
    pub fn validate(&self) -> Result<(), ParamError> {
        whole("road_class", self.road_class, 8.0)?;
        whole("road_seed", self.road_seed, 9007199254740991.0)?;
        whole("road_external", self.road_external, 1.0)?;
        for (name, v) in [
            ("m_s", self.m_s),
            ("m_u", self.m_u),
            ("k_s", self.k_s),
            ("k_t", self.k_t),
            ("road_speed", self.road_speed),
            ("road_gd0", self.road_gd0),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError(format!("{name} = {v}: expected a value > 0")));
            }
        }
        for (name, v) in [
            ("c_s", self.c_s),
            ("c_t", self.c_t),
            ("F_static", self.f_static),
        ] {
            if !v.is_finite() || (name != "F_static" && v < 0.0) {
                return Err(ParamError(format!(
                    "{name} = {v}: expected a finite value ≥ 0"
                )));
            }
        }
        Ok(())
    }

    /// `Gd(n0)` of the internal road (m³): the class's, or `road_gd0` for class 0.
    pub fn gd0(&self) -> f64 {
        match self.road_class as usize {
            c @ 1..=8 => CLASSES[c - 1].1,
            _ => self.road_gd0,
        }
    }

    pub fn external_road(&self) -> bool {
        self.road_external == 1.0
    }

    /// Static tyre load `(m_s + m_u) g − F_static` (N).
    pub fn f_tyre_static(&self) -> f64 {
        (self.m_s + self.m_u) * G - self.f_static
    }

    /// Static deflection of the suspension spring `(m_s g − F_static)/k_s` (m).
    pub fn sag_s(&self) -> f64 {
        (self.m_s * G - self.f_static) / self.k_s
    }

    fn road(&self) -> Option<Road> {
        Road::new(self.gd0(), self.road_speed, self.road_seed as u64)
    }

    /// What the internal road depends on.
    fn road_key(&self) -> (f64, f64, f64) {
        (self.gd0(), self.road_speed, self.road_seed)
    }
}

/// The continuous system `ż = A z + B₀ u + B₁ u̇`.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    pub a: SMatrix<f64, NSTATE, NSTATE>,
    pub b0: SMatrix<f64, NSTATE, NINPUT>,
    pub b1: SMatrix<f64, NSTATE, NINPUT>,
}

impl System {
    pub fn new(p: &Params) -> System {
        let (ms, mu) = (p.m_s, p.m_u);
        #[rustfmt::skip]
        let a = SMatrix::<f64, NSTATE, NSTATE>::new(
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -p.k_s / ms, p.k_s / ms, -p.c_s / ms, p.c_s / ms,
            p.k_s / mu, -(p.k_s + p.k_t) / mu, p.c_s / mu, -(p.c_s + p.c_t) / mu,
        );
        let mut b0 = SMatrix::<f64, NSTATE, NINPUT>::zeros();
        b0[(3, 0)] = p.k_t / mu;
        b0[(2, 1)] = 1.0 / ms;
        let mut b1 = SMatrix::<f64, NSTATE, NINPUT>::zeros();
        b1[(3, 0)] = p.c_t / mu;
        System { a, b0, b1 }
    }
}

/// The exact step map over `h` for inputs changing linearly over the step:
/// `z(h) = Φ z + Γ₀ u + Γ₁ u̇` ([`lti::foh`], with `B₁` the tyre damper's feed of `ż_r`).
pub type Discrete = lti::Foh<NSTATE, NINPUT>;

/// The step map of `sys` over `h` (s).
pub fn discretise(sys: &System, h: f64) -> Result<Discrete, String> {
    lti::foh::<NSTATE, NINPUT, NAUG>(&sys.a, &sys.b0, Some(&sys.b1), h).map_err(|e| e.to_string())
}

/// One simulation of the quarter car: parameters, state, inputs, the road, the step maps.
#[derive(Clone, Debug)]
pub struct QuarterCar {
    params: Params,
    system: System,
    road: Road,
    /// The internal road's phasors now (unless `stale`), and room for the next step's.
    phasors: Phasors,
    scratch: Phasors,
    /// The road's heights as recorded by this instance (shared with its FMU states), the
    /// point of it the run is at (`None`: off its path, e.g. after another step size), and
    /// whether `phasors` lag behind that point (a run reading the tape does not turn them).
    tape: Option<Arc<Tape>>,
    at: Option<usize>,
    stale: bool,
    /// The road in use before the last change of the road's parameters, and its tape.
    spare: Option<(Road, Option<Arc<Tape>>)>,
    /// Step maps and the road's turns, by step size.
    cache: Vec<(Discrete, Turn)>,
    /// `[x_s, x_u, ẋ_s, ẋ_u]` (m, m/s).
    z: StateVec,
    /// Time since the start (s): the internal road is at distance `road_speed · t`.
    t: f64,
    /// `F_seat` (N) and its rate over the coming step (N/s).
    f: f64,
    df: f64,
    /// `z_r_in` (m) and its rate (m/s).
    zr_in: f64,
    dzr_in: f64,
    /// The road height now (m), derived from `t` or `zr_in`.
    zr: f64,
}

impl QuarterCar {
    pub fn new(params: Params) -> Result<QuarterCar, ParamError> {
        params.validate()?;
        let road = params
            .road()
            .ok_or_else(|| ParamError("the road's parameters are out of range".into()))?;
        let phasors = road.phasors(0.0);
        let mut car = QuarterCar {
            system: System::new(&params),
            params,
            scratch: phasors.clone(),
            phasors,
            road,
            tape: None,
            at: Some(0),
            stale: false,
            spare: None,
            cache: Vec::with_capacity(CACHE),
            z: StateVec::zeros(),
            t: 0.0,
            f: params.f_static,
            df: 0.0,
            zr_in: 0.0,
            dzr_in: 0.0,
            zr: 0.0,
        };
        car.update_road();
        Ok(car)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn road(&self) -> &Road {
        &self.road
    }

    /// As [`QuarterCar::new`]`(params)`, keeping the road and the heights this instance
    /// recorded of it when the road is the same (`fmi2Reset`): later runs read them.
    pub fn restart(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        if params.road_key() != self.params.road_key() {
            self.switch_road(&params)?;
        }
        if params != self.params {
            self.system = System::new(&params);
            self.cache.clear();
        }
        self.params = params;
        self.z = StateVec::zeros();
        self.t = 0.0;
        (self.f, self.df, self.zr_in, self.dzr_in) = (params.f_static, 0.0, 0.0, 0.0);
        if let Some(tape) = self.tape.as_mut().and_then(Arc::get_mut) {
            tape.shrink();
        }
        self.at = Some(0);
        self.stale = self.tape.is_some();
        if !self.stale {
            self.phasors = self.road.phasors(0.0);
        }
        self.update_road();
        Ok(())
    }

    /// Replaces the parameters (all checked first); the step maps are recomputed on the next
    /// step, the road when its parameters changed.
    pub fn set_params(&mut self, p: Params) -> Result<(), ParamError> {
        p.validate()?;
        if p == self.params {
            return Ok(());
        }
        if p.road_key() != self.params.road_key() {
            self.switch_road(&p)?;
            self.at = (self.t == 0.0).then_some(0);
            self.stale = self.at.is_some() && self.tape.is_some();
            if !self.stale {
                self.phasors = self.road.phasors(self.t);
            }
        }
        self.params = p;
        self.system = System::new(&p);
        self.cache.clear();
        self.update_road();
        Ok(())
    }

    /// The road of `p` in place of the current one, which is kept aside with its tape: the
    /// one kept before is taken back if it is `p`'s (a master that sets the road's
    /// parameters after every `fmi2Reset` goes between the start values' road and its own).
    fn switch_road(&mut self, p: &Params) -> Result<(), ParamError> {
        let wanted =
            |r: &Road| (r.gd0, r.speed, r.seed) == (p.gd0(), p.road_speed, p.road_seed as u64);
        let (road, tape) = match self.spare.take() {
            Some((road, tape)) if wanted(&road) => (road, tape),
            _ => (
                p.road()
                    .ok_or_else(|| ParamError("the road's parameters are out of range".into()))?,
                None,
            ),
        };
        let old_road = std::mem::replace(&mut self.road, road);
        let old_tape = std::mem::replace(&mut self.tape, tape);
        self.spare = Some((old_road, old_tape));
        self.cache.clear();
        Ok(())
    }

    fn update_road(&mut self) {
        self.zr = if self.params.external_road() {
            self.zr_in
        } else if let (true, Some(k), Some(tape)) = (self.stale, self.at, &self.tape) {
            tape.height(k).unwrap_or(f64::NAN)
        } else {
            self.road.height_of(&self.phasors)
        };
    }

    /// The phasors brought up to the point the run is at, if a tape was read instead.
    fn catch_up(&mut self) {
        if let (true, Some(k), Some(tape)) = (self.stale, self.at, &self.tape) {
            let turn = self.road.turn(tape.h);
            self.road.replay(tape, k, &turn, &mut self.phasors);
        }
        self.stale = false;
    }

    /// The memory this instance holds for the heights of its road (bytes).
    pub fn tape_bytes(&self) -> usize {
        self.tape.as_ref().map_or(0, |t| t.bytes())
    }

    /// The memory this instance holds (bytes): itself, its road, phasors, tape and step maps.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<QuarterCar>()
            + 8 * 4 * BINS
            + 2 * 8 * (self.phasors.cos.capacity() + self.phasors.sin.capacity())
            + self.tape_bytes()
            + self.spare.as_ref().map_or(0, |(_, tape)| {
                8 * 4 * BINS + tape.as_ref().map_or(0, |t| t.bytes())
            })
            + self.cache.capacity() * std::mem::size_of::<(Discrete, Turn)>()
            + self.cache.len() * 2 * 8 * BINS
    }

    /// Input 0 `F_seat` (N), 1 `z_r_in` (m); its rate goes back to zero.
    pub fn set_input(&mut self, j: usize, v: f64) {
        if j == 0 {
            (self.f, self.df) = (v, 0.0);
        } else {
            (self.zr_in, self.dzr_in) = (v, 0.0);
            self.update_road();
        }
    }

    pub fn set_input_derivative(&mut self, j: usize, v: f64) {
        if j == 0 {
            self.df = v;
        } else {
            self.dzr_in = v;
        }
    }

    pub fn inputs(&self) -> [f64; 2] {
        [self.f, self.zr_in]
    }

    /// At rest at the static equilibrium for the current road height and seat force:
    /// `x_u = z_r + ΔF/k_t`, `x_s = x_u + ΔF/k_s`, `ΔF = F_seat − F_static`.
    pub fn settle(&mut self) {
        let df = self.f - self.params.f_static;
        let xu = self.zr + df / self.params.k_t;
        self.z = StateVec::new(xu + df / self.params.k_s, xu, 0.0, 0.0);
    }

    /// Advances by `h` (s) exactly for the road linear between its heights at both ends of
    /// the step (internal road), or following `z_r_in`'s derivative (held if none), and
    /// `F_seat` following its derivative (held if none). Not taken if the result would not
    /// be finite.
    pub fn step(&mut self, h: f64) -> Result<(), String> {
        let pos = match self
            .cache
            .iter()
            .position(|(d, _)| d.h.to_bits() == h.to_bits())
        {
            Some(p) => p,
            None => {
                let d = discretise(&self.system, h)?;
                if self.cache.len() == CACHE {
                    self.cache.remove(0);
                }
                self.cache.push((d, self.road.turn(h)));
                self.cache.len() - 1
            }
        };
        let t1 = self.t + h;
        // On the tape's path (steps of the tape's h from the start, or a first step): the
        // point this step reaches, and its height if recorded.
        let external = self.params.external_road();
        let same = (self.tape.as_ref()).is_some_and(|tape| tape.h.to_bits() == h.to_bits());
        let next = match self.at {
            _ if external => None,
            Some(k) if same => Some(k + 1),
            Some(0) => Some(1),
            _ => None,
        };
        let taped = match (next, &self.tape) {
            (Some(k), Some(tape)) if same => tape.height(k),
            _ => None,
        };
        if !external && taped.is_none() {
            self.catch_up();
        }
        let (d, turn) = &self.cache[pos];
        let (zr1, dzr) = if external {
            (self.zr_in + self.dzr_in * h, self.dzr_in)
        } else if let Some(z1) = taped {
            (z1, (z1 - self.zr) / h)
        } else {
            self.road
                .advance(&self.phasors, turn, t1, &mut self.scratch);
            let z1 = self.road.height_of(&self.scratch);
            (z1, (z1 - self.zr) / h)
        };
        let u = InputVec::new(self.zr, self.f - self.params.f_static);
        let du = InputVec::new(dzr, self.df);
        let z = d.step(&self.z, &u, &du);
        let f1 = self.f + self.df * h;
        if !z.iter().all(|v| v.is_finite()) || !zr1.is_finite() || !f1.is_finite() {
            return Err(format!(
                "the state would become non-finite with F_seat = {} N, road height {} m",
                self.f, self.zr
            ));
        }
        self.z = z;
        self.t = t1;
        self.f = f1;
        if external {
            self.zr_in = zr1;
        } else if taped.is_some() {
            self.stale = true;
        } else {
            std::mem::swap(&mut self.phasors, &mut self.scratch);
            if let Some(k) = next {
                if self
                    .tape
                    .as_ref()
                    .is_none_or(|tape| tape.h.to_bits() != h.to_bits())
                {
                    // The first step from the start: a new tape for this step size.
                    self.tape = Some(Arc::new(Tape::new(h, self.zr)));
                }
                let tape = self.tape.as_mut().expect("made above");
                if tape.wants(k) {
                    Arc::make_mut(tape).record(k, zr1, t1);
                }
            }
        }
        self.at = next;
        self.zr = zr1;
        Ok(())
    }

    pub fn state(&self) -> &StateVec {
        &self.z
    }

    pub fn x_floor(&self) -> f64 {
        self.z[0]
    }
    pub fn v_floor(&self) -> f64 {
        self.z[2]
    }
    /// `ẍ_s` now, from the state and the seat's force now.
    pub fn a_floor(&self) -> f64 {
        let p = &self.params;
        let z = &self.z;
        (-p.k_s * (z[0] - z[1]) - p.c_s * (z[2] - z[3]) + (self.f - p.f_static)) / p.m_s
    }
    /// `ẍ_u` now (m/s²), from the state, the road and its rate now (the internal road's
    /// exact rate; `z_r_in`'s derivative as set, 0 if none).
    pub fn a_u(&self) -> f64 {
        let p = &self.params;
        let z = &self.z;
        let dzr = if p.external_road() {
            self.dzr_in
        } else {
            self.road.velocity(self.t)
        };
        (p.k_s * (z[0] - z[1]) + p.c_s * (z[2] - z[3])
            - p.k_t * (z[1] - self.zr)
            - p.c_t * (z[3] - dzr))
            / p.m_u
    }

    /// Model Exchange: the time (s) the next values are for; the internal road moves to it.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        if !self.params.external_road() {
            self.phasors = self.road.phasors(t);
        }
        self.update_road();
    }

    /// Model Exchange: the state `[x_s, x_u, ẋ_s, ẋ_u]` (m, m/s).
    pub fn set_state(&mut self, z: [f64; 4]) {
        self.z = StateVec::new(z[0], z[1], z[2], z[3]);
    }

    pub fn x_u(&self) -> f64 {
        self.z[1]
    }
    pub fn v_u(&self) -> f64 {
        self.z[3]
    }
    pub fn z_r(&self) -> f64 {
        self.zr
    }
    pub fn d_tyre(&self) -> f64 {
        self.z[1] - self.zr
    }

    /// `[z (4), t, F_seat, Ḟ_seat, z_r_in, ż_r_in, steps since the road's resync, the road's
    /// phasors (cos, then sin)]`: what a restored instance needs to continue bit for bit.
    pub fn save(&self, out: &mut [f64]) {
        let mut caught_up;
        let phasors = if self.stale {
            caught_up = self.clone();
            caught_up.catch_up();
            &caught_up.phasors
        } else {
            &self.phasors
        };
        let z = &self.z;
        let head = [
            z[0],
            z[1],
            z[2],
            z[3],
            self.t,
            self.f,
            self.df,
            self.zr_in,
            self.dzr_in,
            phasors.steps as f64,
        ];
        let values = head.iter().chain(&phasors.cos).chain(&phasors.sin);
        for (o, v) in out.iter_mut().zip(values) {
            *o = *v;
        }
    }

    /// Takes up what [`QuarterCar::save`] wrote; changes nothing on error.
    pub fn load(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != STATE_LEN {
            return Err(format!("{} state values: expected {STATE_LEN}", s.len()));
        }
        if s[4] < 0.0 {
            return Err(format!("time since the start {} s: expected ≥ 0", s[4]));
        }
        let steps = s[9];
        if !(steps.fract() == 0.0 && (0.0..RESYNC as f64).contains(&steps)) {
            return Err(format!(
                "steps since the road's resync {steps}: expected a whole number below {RESYNC}"
            ));
        }
        let (cos, sin) = s[10..].split_at(BINS);
        if cos.iter().chain(sin).any(|v| v.abs() > 1.0 + 1e-9) {
            return Err("the road's phasors: expected cosines and sines within [-1, 1]".into());
        }
        self.z = StateVec::new(s[0], s[1], s[2], s[3]);
        (self.t, self.f, self.df, self.zr_in, self.dzr_in) = (s[4], s[5], s[6], s[7], s[8]);
        self.phasors.cos.copy_from_slice(cos);
        self.phasors.sin.copy_from_slice(sin);
        self.phasors.steps = steps as u32;
        (self.at, self.stale) = (None, false);
        self.update_road();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Params {
        Params {
            m_s: 317.0,
            m_u: 43.1,
            k_s: 18700.0,
            c_s: 1130.0,
            k_t: 187000.0,
            c_t: 210.0,
            f_static: -812.0,
            road_class: 4.0,
            road_external: 1.0,
            ..START
        }
    }

    /// The step against an independent integration: RK4 with 1000 substeps of the
    /// equations as written at the top of this module, road and force ramping.
    #[test]
    fn the_step_is_exact_for_inputs_ramping_over_it() {
        let p = params();
        let mut car = QuarterCar::new(p).unwrap();
        car.set_input(0, -700.0);
        car.set_input(1, 0.004);
        car.settle();
        car.set_input_derivative(0, 350.0);
        car.set_input_derivative(1, -0.3);
        let z0 = *car.state();
        let h = 0.02;
        car.step(h).unwrap();
        let rhs = |t: f64, z: [f64; 4]| {
            let (r, dr, f) = (0.004 - 0.3 * t, -0.3, -700.0 + 350.0 * t);
            [
                z[2],
                z[3],
                (-p.k_s * (z[0] - z[1]) - p.c_s * (z[2] - z[3]) + f - p.f_static) / p.m_s,
                (p.k_s * (z[0] - z[1]) + p.c_s * (z[2] - z[3])
                    - p.k_t * (z[1] - r)
                    - p.c_t * (z[3] - dr))
                    / p.m_u,
            ]
        };
        let mut z = [z0[0], z0[1], z0[2], z0[3]];
        let n = 1000;
        let dt = h / n as f64;
        for k in 0..n {
            let t = k as f64 * dt;
            let add = |z: [f64; 4], d: [f64; 4], s: f64| std::array::from_fn(|i| z[i] + s * d[i]);
            let k1 = rhs(t, z);
            let k2 = rhs(t + dt / 2.0, add(z, k1, dt / 2.0));
            let k3 = rhs(t + dt / 2.0, add(z, k2, dt / 2.0));
            let k4 = rhs(t + dt, add(z, k3, dt));
            z = std::array::from_fn(|i| {
                z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        for (i, (ours, rk4)) in car.state().iter().zip(z).enumerate() {
            let scale = rk4.abs().max(1e-6);
            assert!((ours - rk4).abs() < 1e-9 * scale, "{i}: {ours} vs {rk4}");
        }
        assert!((car.z_r() - (0.004 - 0.3 * h)).abs() < 1e-15);
        assert!((car.inputs()[0] - (-700.0 + 350.0 * h)).abs() < 1e-12);
    }

    /// Settled under any seat force, the car stays at rest: every force balances.
    #[test]
    fn settled_it_stays_at_rest() {
        let mut car = QuarterCar::new(params()).unwrap();
        car.set_input(0, -1234.5);
        car.set_input(1, 0.021);
        car.settle();
        assert!(car.a_floor().abs() < 1e-12);
        let z0 = *car.state();
        for _ in 0..500 {
            car.step(1e-3).unwrap();
        }
        for i in 0..4 {
            assert!((car.state()[i] - z0[i]).abs() < 1e-12, "{i}");
        }
    }

    /// The internal road: the inputs of each step are its heights at both ends.
    #[test]
    fn the_internal_road_is_sampled_at_every_step() {
        let p = Params {
            road_external: 0.0,
            ..params()
        };
        let mut car = QuarterCar::new(p).unwrap();
        car.settle();
        assert_eq!(car.z_r(), 0.0);
        for k in 1..=300 {
            car.step(1e-3).unwrap();
            let want = car.road().height(k as f64 * 1e-3);
            assert!((car.z_r() - want).abs() < 1e-12, "{k}");
        }
        assert!(car.x_floor() != 0.0);
    }

    /// Runs after a restart read the heights the first run recorded: every step's state and
    /// road height and a saved state mid-run are those of a fresh car turning its phasors, bit
    /// for bit, for a run as long, a longer one (past the tape, across resyncs), another step
    /// size, and a switch of step size mid-run.
    #[test]
    fn a_restarted_car_reads_its_tape_and_gives_the_same_bits() {
        let p = Params {
            road_external: 0.0,
            ..params()
        };
        let run = |car: &mut QuarterCar, steps: &[(usize, f64)]| {
            let mut out = vec![];
            car.set_input(0, -700.0);
            car.settle();
            for (i, &(n, h)) in steps.iter().enumerate() {
                for k in 0..n {
                    car.set_input(0, -700.0 + 40.0 * ((i * 7 + k) as f64 * 0.37).sin());
                    car.step(h).unwrap();
                    out.push((*car.state(), car.z_r().to_bits(), car.a_floor()));
                }
                out.push((StateVec::repeat(car.t), 0, 0.0));
                let mut saved = vec![0.0; STATE_LEN];
                car.save(&mut saved);
                out.push((
                    StateVec::from_row_slice(&saved[..4]),
                    saved[9] as u64,
                    saved[30],
                ));
                assert!(saved[10..].iter().all(|v| v.abs() <= 1.0));
            }
            out
        };
        let mut taped = QuarterCar::new(p).unwrap();
        let cases: [&[(usize, f64)]; 5] = [
            &[(1500, 1e-3)],
            &[(700, 1e-3), (800, 1e-3)],
            &[(2500, 1e-3), (10, 1e-3)],
            &[(300, 2e-3)],
            &[(1200, 1e-3), (50, 2.5e-4), (30, 1e-3)],
        ];
        for steps in cases {
            taped.restart(p).unwrap();
            let want = run(&mut QuarterCar::new(p).unwrap(), steps);
            assert_eq!(run(&mut taped, steps), want, "{steps:?}");
        }
        // One tape an instance: the 2 ms run replaced the 1 ms one, and the last run's first
        // step size made the tape now, up to its switch.
        assert_eq!(taped.tape.as_ref().unwrap().h, 1e-3);
        assert_eq!(taped.tape.as_ref().unwrap().len(), 1201);
        assert!(taped.tape_bytes() >= 8 * 1201);
        // An FMU state taken while reading shares the tape and continues alike.
        taped.restart(p).unwrap();
        for _ in 0..400 {
            taped.step(1e-3).unwrap();
        }
        let mut copy = taped.clone();
        for _ in 0..1000 {
            taped.step(1e-3).unwrap();
            copy.step(1e-3).unwrap();
        }
        assert_eq!(taped.save_vec(), copy.save_vec());
        // Another road starts a new tape.
        let q = Params {
            road_seed: 2.0,
            ..p
        };
        taped.restart(q).unwrap();
        let want = run(&mut QuarterCar::new(q).unwrap(), &[(1100, 1e-3)]);
        assert_eq!(run(&mut taped, &[(1100, 1e-3)]), want);
        assert_eq!(taped.tape.as_ref().unwrap().len(), 1101);
        // A master that sets the road after every reset (an SSD's binding): both roads and
        // their tapes are kept, and each run reads its road's.
        for _ in 0..2 {
            taped.restart(p).unwrap();
            assert_eq!(taped.tape.as_ref().unwrap().len(), 1401);
            taped.set_params(q).unwrap();
            assert_eq!(run(&mut taped, &[(1100, 1e-3)]), want);
            assert!(taped.stale, "the heights were read from q's tape");
        }
        assert!(taped.bytes() > 8 * (1401 + 1101));
    }

    /// A saved state continues bit for bit; a damaged one is refused and changes nothing.
    #[test]
    fn a_saved_state_continues_bit_for_bit() {
        let mut car = QuarterCar::new(Params {
            road_external: 0.0,
            ..params()
        })
        .unwrap();
        car.settle();
        for _ in 0..1234 {
            car.step(1e-3).unwrap();
        }
        let mut saved = vec![0.0; STATE_LEN];
        car.save(&mut saved);
        let mut other = QuarterCar::new(Params {
            road_external: 0.0,
            ..params()
        })
        .unwrap();
        other.load(&saved).unwrap();
        for _ in 0..1500 {
            car.step(1e-3).unwrap();
            other.step(1e-3).unwrap();
        }
        assert_eq!(car.save_vec(), other.save_vec());
        let before = other.save_vec();
        for (i, bad) in [(9, 0.5), (9, RESYNC as f64), (4, -1.0), (20, 1.5)] {
            let mut s = saved.clone();
            s[i] = bad;
            assert!(other.load(&s).is_err(), "{i} = {bad}");
            assert_eq!(other.save_vec(), before);
        }
        assert!(other.load(&saved[1..]).is_err());
    }

    impl QuarterCar {
        fn save_vec(&self) -> Vec<f64> {
            let mut v = vec![0.0; STATE_LEN];
            self.save(&mut v);
            v
        }
    }

    /// Whole numbers only for the switches; a non-finite step result is refused.
    #[test]
    fn bad_values_are_refused() {
        for p in [
            Params {
                road_class: 2.5,
                ..START
            },
            Params {
                road_external: 0.5,
                ..START
            },
            Params {
                road_seed: 1.5,
                ..START
            },
        ] {
            assert!(QuarterCar::new(p).is_err(), "{p:?}");
        }
        let mut car = QuarterCar::new(Params {
            road_external: 1.0,
            ..START
        })
        .unwrap();
        car.set_input(0, 1.7e308);
        car.set_input_derivative(0, 1e308);
        let z = *car.state();
        assert!(car.step(0.1).is_err(), "F_seat would overflow");
        assert_eq!(car.state(), &z);
        assert_eq!(car.inputs()[0], 1.7e308);
        car.set_input(0, 0.0);
        car.set_input(1, -1e308);
        car.set_input_derivative(1, -1e308);
        assert!(car.step(0.1).is_err(), "the road would overflow");
        assert_eq!(car.state(), &z);
    }

    /// At the stiffest, lightest corner and the longest step, the exponential is computed in
    /// bounded time and the map composes: two half steps are one step.
    #[test]
    fn the_worst_corner_discretises_and_composes() {
        let p = Params {
            m_s: 1.0,
            m_u: 1.0,
            k_s: 1e7,
            c_s: 1e6,
            k_t: 1e7,
            c_t: 1e5,
            ..START
        };
        let sys = System::new(&p);
        let t = std::time::Instant::now();
        let one = discretise(&sys, 0.1).unwrap();
        let half = discretise(&sys, 0.05).unwrap();
        assert!(t.elapsed().as_millis() < 100);
        let two = half.phi * half.phi;
        let err = (two - one.phi).abs().max();
        assert!(err < 1e-9 * one.phi.abs().max().max(1.0), "{err}");
        let p = Params {
            m_s: 1e5,
            m_u: 1e4,
            k_s: 100.0,
            c_s: 0.0,
            k_t: 1000.0,
            c_t: 0.0,
            ..START
        };
        let one = discretise(&System::new(&p), 0.1).unwrap();
        assert!(one.phi.iter().all(|v| v.is_finite()));
    }
}

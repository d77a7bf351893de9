//! `Seat`: one simulation of the model: parameters, state, held inputs and the cache of
//! exact step maps. The FMU instance wraps one of these.

use super::{
    Discrete, InputMode, InputVec, Output, ParamError, Params, StateVec, System, NDOF, NFLOOR,
    NFMU_INPUT, NINPUT, NSTATE,
};
use std::fmt;

/// How many step sizes keep their discretisation; a master alternating a few step sizes
/// (e.g. a regular step and a shorter last one) then never recomputes.
const CACHE: usize = 4;

/// The rows `c, d` of the accelerations `a_i = c·z + d·u`, laid out for a short dot product:
/// masters read accelerations at every step.
#[derive(Clone, Debug)]
#[repr(C, align(32))]
struct AccRows {
    c: [[f64; NSTATE]; NDOF],
    d: [[f64; NINPUT]; NDOF],
}

impl AccRows {
    fn new(system: &System) -> Self {
        let mut rows = AccRows {
            c: [[0.0; NSTATE]; NDOF],
            d: [[0.0; NINPUT]; NDOF],
        };
        for i in 0..NDOF {
            let (c, d) = system.output_row(Output::A(i));
            rows.c[i].copy_from_slice(c.as_slice());
            rows.d[i].copy_from_slice(d.as_slice());
        }
        rows
    }

    /// `c·z + d·u`, by [`acceleration`].
    #[inline]
    fn acceleration(&self, i: usize, z: &StateVec, u: &InputVec) -> Option<f64> {
        let (c, d) = (self.c.get(i)?, self.d.get(i)?);
        let z: &[f64; NSTATE] = z.as_slice().try_into().ok()?;
        let u: &[f64; NINPUT] = u.as_slice().try_into().ok()?;
        Some(acceleration(c, d, z, u))
    }
}

/// `c·z + d·u`, `c·z` folding halves: `tₖ = cₖzₖ + cₖ₊₈zₖ₊₈`, then `tₖ + tₖ₊₄`, then `+ tₖ₊₂`,
/// then the last two, then `+ d₀u₀`, then `+ d₁u₁`: the order every vector width computes
/// naturally, so all targets agree in every bit, with a dependency chain of four adds.
/// Inlined as baseline x86-64 (SSE2) code: dispatched to AVX2 or AVX-512 at run time it
/// takes as many instructions, and the call costs the caller's registers.
#[inline(always)]
fn acceleration(c: &[f64; NSTATE], d: &[f64; NINPUT], z: &[f64; NSTATE], u: &[f64; NINPUT]) -> f64 {
    let lo: [f64; 4] = std::array::from_fn(|k| c[k] * z[k] + c[k + 8] * z[k + 8]);
    let hi: [f64; 4] = std::array::from_fn(|k| c[k + 4] * z[k + 4] + c[k + 12] * z[k + 12]);
    let t: [f64; 4] = std::array::from_fn(|k| lo[k] + hi[k]);
    let t = [t[0] + t[2], t[1] + t[3]];
    t[0] + t[1] + d[0] * u[0] + d[1] * u[1]
}

/// Why a step was not taken; the state is left as it was.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StepError {
    /// The step would have left the state non-finite (inputs or state of absurd size).
    NonFinite,
    /// The step map for this step size and these parameters cannot be computed.
    Discretisation(String),
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NonFinite => write!(f, "the state would become non-finite"),
            StepError::Discretisation(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for StepError {}

/// The inputs as set, with their rates: what [`Seat::held`] saves and [`Seat::restore`]
/// puts back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    pub u: InputVec,
    pub du: InputVec,
    /// `[a_b, ȧ_b]` (m/s², m/s³).
    pub a_b: [f64; 2],
}

#[derive(Clone, Debug)]
pub struct Seat {
    params: Params,
    mode: InputMode,
    system: System,
    acc: AccRows,
    cache: Vec<Discrete>,
    /// `[x_se, x1..x7, v_se, v1..v7]` (m, m/s), from static equilibrium; in acceleration
    /// mode relative to the floor (`x − 1·x_b`, `ẋ − 1·v_b`).
    z: StateVec,
    /// `[x_b, v_b]` (m, m/s) at the current time, as set (read in displacement mode; in
    /// acceleration mode the floor's start).
    u: InputVec,
    /// `[ẋ_b, v̇_b]` over the next step (first-order hold); zero means zero-order hold.
    du: InputVec,
    /// `a_b` (m/s²) as set, and its rate `ȧ_b` (m/s³) over the next step (read in
    /// acceleration mode).
    a_b: f64,
    da_b: f64,
    /// The floor's own `[x_b, v_b]` (m, m/s) in acceleration mode, integrated from `a_b`
    /// (zero in displacement mode, where the inputs give them).
    floor: [f64; NFLOOR],
}

impl Seat {
    /// At rest at static equilibrium, floor at 0, in displacement mode.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let system = System::new(&params);
        Ok(Seat {
            acc: AccRows::new(&system),
            system,
            params,
            mode: InputMode::Displacement,
            cache: Vec::with_capacity(CACHE),
            z: StateVec::zeros(),
            u: InputVec::zeros(),
            du: InputVec::zeros(),
            a_b: 0.0,
            da_b: 0.0,
            floor: [0.0; NFLOOR],
        })
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Replaces the parameters; the step maps are recomputed on the next step.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        if params != self.params {
            self.params = params;
            self.rebuild();
        }
        Ok(())
    }

    pub fn input_mode(&self) -> InputMode {
        self.mode
    }

    /// Chooses what drives the seat; the state is put at rest with the floor
    /// ([`Seat::settle`]), as the mode is a fixed parameter, set before the simulation.
    pub fn set_input_mode(&mut self, mode: InputMode) {
        if mode != self.mode {
            self.mode = mode;
            self.rebuild();
            self.settle();
        }
    }

    fn rebuild(&mut self) {
        self.system = System::with_mode(&self.params, self.mode);
        self.acc = AccRows::new(&self.system);
        self.cache.clear();
    }

    pub fn state(&self) -> &StateVec {
        &self.z
    }

    pub fn set_state(&mut self, z: StateVec) {
        self.z = z;
    }

    /// `[x_b, v_b]` as set.
    pub fn inputs(&self) -> &InputVec {
        &self.u
    }

    pub fn input_derivatives(&self) -> &InputVec {
        &self.du
    }

    /// FMU input `j` as set (0 `x_b` in m, 1 `v_b` in m/s, 2 `a_b` in m/s²).
    #[inline]
    pub fn input(&self, j: usize) -> f64 {
        match j {
            0 | 1 => self.u[j],
            _ => self.a_b,
        }
    }

    /// Sets FMU input `j` (0 `x_b` in m, 1 `v_b` in m/s, 2 `a_b` in m/s²); its derivative
    /// goes back to zero until the master sets one again.
    #[inline(always)]
    pub fn set_input(&mut self, j: usize, value: f64) {
        if j < NINPUT {
            self.u[j] = value;
            self.du[j] = 0.0;
        } else {
            self.a_b = value;
            self.da_b = 0.0;
        }
    }

    /// The inputs and their rates, for [`Seat::restore`].
    #[inline(always)]
    pub fn held(&self) -> Held {
        Held {
            u: self.u,
            du: self.du,
            a_b: [self.a_b, self.da_b],
        }
    }

    /// Puts back the inputs and their rates as [`Seat::held`] gave them.
    pub fn restore(&mut self, held: Held) {
        self.u = held.u;
        self.du = held.du;
        [self.a_b, self.da_b] = held.a_b;
    }

    /// Sets the rate of change of FMU input `j` over the coming steps (m/s, m/s², m/s³).
    #[inline(always)]
    pub fn set_input_derivative(&mut self, j: usize, value: f64) {
        if j < NINPUT {
            self.du[j] = value;
        } else {
            self.da_b = value;
        }
    }

    /// The floor's `[x_b, v_b]` (m, m/s) as the FMU integrates them in acceleration mode.
    pub fn floor(&self) -> [f64; NFLOOR] {
        self.floor
    }

    /// The floor's acceleration that drives the floor's states: `a_b` in acceleration mode,
    /// 0 in displacement mode (where they are not used).
    pub fn floor_acceleration(&self) -> f64 {
        match self.mode {
            InputMode::Displacement => 0.0,
            InputMode::Acceleration => self.a_b,
        }
    }

    /// Puts every mass at rest at the static equilibrium for the current floor position:
    /// `x_i = x_b`, `ẋ_i = 0`. In acceleration mode the floor's states start from the inputs
    /// `x_b`, `v_b` (so `z = 0`, `ż = −1·v_b`: the masses at rest while the floor moves).
    pub fn settle(&mut self) {
        self.z = StateVec::zeros();
        match self.mode {
            InputMode::Displacement => {
                for i in 0..NDOF {
                    self.z[i] = self.u[0];
                }
                self.floor = [0.0; NFLOOR];
            }
            InputMode::Acceleration => {
                for i in 0..NDOF {
                    self.z[NDOF + i] = -self.u[1];
                }
                self.floor = [self.u[0], self.u[1]];
            }
        }
    }

    /// Model Exchange: takes up the absolute states `[x; ẋ]` and the floor's `[x_b, v_b]`
    /// (the FMU's continuous states).
    pub fn set_absolute_state(&mut self, x: &StateVec, floor: [f64; NFLOOR]) {
        self.floor = floor;
        self.z = *x;
        if self.mode == InputMode::Acceleration {
            for i in 0..NDOF {
                self.z[i] -= floor[0];
                self.z[NDOF + i] -= floor[1];
            }
        }
    }

    /// Puts back a floor state [`Seat::floor`] gave.
    pub fn set_floor(&mut self, floor: [f64; NFLOOR]) {
        self.floor = floor;
    }

    /// Advances by `h` (s, > 0) exactly; the inputs follow their derivatives over the step.
    /// A step whose map cannot be computed, or whose result is not finite (inputs of absurd
    /// size), is not taken.
    #[inline]
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        if self.mode == InputMode::Acceleration {
            return self.step_relative(h);
        }
        // The map found by reference (no index to check again); a ramp if either derivative
        // is non-zero, tested on the bits (shifted past the sign, so -0 is zero too).
        let d = match self.cache.iter().find(|d| d.h.to_bits() == h.to_bits()) {
            Some(d) => d,
            None => {
                let pos = self.add_discrete(h)?;
                &self.cache[pos]
            }
        };
        let foh = (self.du[0].to_bits() | self.du[1].to_bits()) << 1 != 0;
        if !d.advance(&mut self.z, &self.u, foh.then_some(&self.du)) {
            return Err(StepError::NonFinite);
        }
        if foh {
            self.u += self.du * h;
        }
        Ok(())
    }

    /// [`Seat::step`] in acceleration mode: the relative state driven by `a_b`, and the
    /// floor's own states, both exact, both or neither.
    #[inline(never)]
    fn step_relative(&mut self, h: f64) -> Result<(), StepError> {
        let d = match self.cache.iter().find(|d| d.h.to_bits() == h.to_bits()) {
            Some(d) => d,
            None => {
                let pos = self.add_discrete(h)?;
                &self.cache[pos]
            }
        };
        let Some(floor_map) = d.floor() else {
            return Err(StepError::Discretisation(
                "no floor map in acceleration mode".into(),
            ));
        };
        let floor = floor_map.step(&self.floor, self.a_b, self.da_b);
        if !floor.iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFinite);
        }
        let foh = self.da_b.to_bits() << 1 != 0;
        let (u, du) = (InputVec::new(self.a_b, 0.0), InputVec::new(self.da_b, 0.0));
        if !d.advance(&mut self.z, &u, foh.then_some(&du)) {
            return Err(StepError::NonFinite);
        }
        self.floor = floor;
        if foh {
            self.a_b += self.da_b * h;
        }
        Ok(())
    }

    /// The step map's input in this mode: `[x_b, v_b]`, or `[a_b, 0]`, with its rate.
    fn drive(&self) -> (InputVec, InputVec) {
        match self.mode {
            InputMode::Displacement => (self.u, self.du),
            InputMode::Acceleration => {
                (InputVec::new(self.a_b, 0.0), InputVec::new(self.da_b, 0.0))
            }
        }
    }

    /// Off the hot path: a new step size or new parameters. A failure caches nothing.
    #[inline(never)]
    fn add_discrete(&mut self, h: f64) -> Result<usize, StepError> {
        let d =
            Discrete::new(&self.system, h).map_err(|e| StepError::Discretisation(e.to_string()))?;
        if self.cache.len() == CACHE {
            self.cache.remove(0);
        }
        self.cache.push(d);
        Ok(self.cache.len() - 1)
    }

    /// Acceleration `i` (m/s², 0 the seat, `i` segment `xi`), from its stored row.
    #[inline(always)]
    pub fn acceleration(&self, i: usize) -> f64 {
        self.output(Output::A(i))
    }

    /// The output's value: accelerations from their stored rows, the others inline.
    #[inline(always)]
    pub fn output(&self, o: Output) -> f64 {
        if self.mode == InputMode::Acceleration {
            return self.output_relative(o);
        }
        let (z, u) = (&self.z, &self.u);
        match o {
            Output::A(i) => match self.acc.acceleration(i, z, u) {
                Some(a) => a,
                None => self.system.output(o, z, u),
            },
            Output::X(i) if i < NDOF => z[i],
            Output::V(i) if i < NDOF => z[NDOF + i],
            Output::Ssws => z[0] - u[0],
            _ => self.system.output(o, z, u),
        }
    }

    /// [`Seat::output`] in acceleration mode: the relative state's outputs, the floor's
    /// motion added to the displacements and velocities.
    #[inline(never)]
    fn output_relative(&self, o: Output) -> f64 {
        let (z, f) = (&self.z, &self.floor);
        match o {
            Output::A(i) => match self.acc.acceleration(i, z, &InputVec::zeros()) {
                Some(a) => a,
                None => self.system.output(o, z, &InputVec::zeros()),
            },
            Output::X(i) if i < NDOF => z[i] + f[0],
            Output::V(i) if i < NDOF => z[NDOF + i] + f[1],
            _ => self.system.output(o, z, &InputVec::zeros()),
        }
    }

    /// `order`-th time derivative of an output at the current time.
    pub fn output_derivative(&self, o: Output, order: u32) -> f64 {
        let (u, du) = self.drive();
        let y = self.system.output_derivative(o, order, &self.z, &u, &du);
        if self.mode == InputMode::Displacement {
            return y;
        }
        // The floor's own motion: `x_b, v_b, a_b, ȧ_b, 0, ...` at order 0, 1, 2, ...
        let series = [self.floor[0], self.floor[1], self.a_b, self.da_b];
        let of = |k: u32| series.get(k as usize).copied().unwrap_or(0.0);
        match o {
            Output::X(_) => y + of(order),
            Output::V(_) => y + of(order + 1),
            _ => y,
        }
    }

    /// `∂y/∂w_s`: the output's dependence on the FMU's continuous state `s`,
    /// `w = [x; ẋ; x_b; v_b]` (absolute; the floor's states are read in acceleration mode).
    pub fn output_state_gain(&self, o: Output, s: usize) -> f64 {
        let (c, _) = self.system.output_row(o);
        if s < NSTATE {
            return c[s];
        }
        if self.mode == InputMode::Displacement || s >= NSTATE + NFLOOR {
            return 0.0;
        }
        // `y = c·(w − 1·x_b, w − 1·v_b) + x_b (for x) + v_b (for v)`: as `K·1 = k_se e_se`
        // and `C·1 = c_se e_se`, the floor's states act through the seat suspension alone,
        // as the inputs do in displacement mode (written so, the body's gains are exactly 0).
        let p = &self.params;
        let k = s - NSTATE;
        let (spring, damper) = (p.k_se, p.c_se);
        let by = |x: f64, v: f64| if k == 0 { x } else { v };
        match o {
            Output::A(0) => by(1.0 / p.m_se * spring, 1.0 / p.m_se * damper),
            Output::Ssws => by(-1.0, 0.0),
            Output::Fb | Output::Ftotal => by(-spring, -damper),
            _ => 0.0,
        }
    }

    /// `∂y/∂u_j`: the output's direct dependence on FMU input `j` (0 `x_b`, 1 `v_b`, 2
    /// `a_b`). While `settled` (before the simulation starts, the state follows the floor as
    /// [`Seat::settle`] puts it), moving `x_b` moves every mass with it (and, in acceleration
    /// mode, `x_b`, `v_b` are the floor's start).
    pub fn output_gain(&self, o: Output, j: usize, settled: bool) -> f64 {
        let (c, d) = self.system.output_row(o);
        match (self.mode, j) {
            (_, j) if j >= NFMU_INPUT => 0.0,
            (InputMode::Displacement, 2) => 0.0,
            (InputMode::Displacement, 0) if settled => c.rows(0, NDOF).sum() + d[0],
            (InputMode::Displacement, j) => d[j],
            (InputMode::Acceleration, 2) => d[0],
            (InputMode::Acceleration, j) if settled => {
                // The masses at rest at `x_b` and the floor's states `[x_b, v_b]`.
                let rest: f64 = if j == 0 { c.rows(0, NDOF).sum() } else { 0.0 };
                rest + self.output_state_gain(o, NSTATE + j)
            }
            (InputMode::Acceleration, _) => 0.0,
        }
    }

    /// `∂q/∂w_s` of the floor's quantity `k` (0 `x_b`, 1 `v_b`, 2 `a_b` as the floor's
    /// states see it) on the FMU's continuous state `s`.
    pub fn floor_state_gain(&self, k: usize, s: usize) -> f64 {
        f64::from(k < NFLOOR && s == NSTATE + k)
    }

    /// `∂q/∂u_j` of the floor's quantity `k` on FMU input `j` (see [`Seat::output_gain`]).
    pub fn floor_gain(&self, k: usize, j: usize, settled: bool) -> f64 {
        let driven = match self.mode {
            InputMode::Displacement => false,
            InputMode::Acceleration => (k == 2 && j == 2) || (settled && k < NFLOOR && k == j),
        };
        f64::from(driven)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distinct values of realistic size (kg, N/m, N·s/m).
    fn params() -> Params {
        Params {
            m_se: 11.3,
            m1: 4.9,
            m2: 1.7,
            m3: 8.4,
            m4: 11.1,
            m5: 7.6,
            m6: 13.2,
            m7: 21.9,
            k_se: 31200.0,
            k1: 41700.0,
            k2: 93100.0,
            k3: 12800.0,
            k4: 66300.0,
            k5: 17700.0,
            k6: 84200.0,
            k7: 52400.0,
            k8: 23900.0,
            c_se: 812.0,
            c1: 417.0,
            c2: 1310.0,
            c3: 263.0,
            c4: 944.0,
            c5: 188.0,
            c6: 1570.0,
            c7: 702.0,
            c8: 355.0,
        }
    }

    /// The accelerations computed from the stored rows agree with the system's own output
    /// (the same linear map), to rounding.
    #[test]
    fn accelerations_agree_with_the_system() {
        let mut seat = Seat::new(params()).unwrap();
        seat.set_input(0, 0.013);
        seat.set_input(1, -0.21);
        seat.set_input_derivative(1, 3.1);
        for _ in 0..37 {
            seat.step(1e-3).unwrap();
        }
        let (z, u) = (*seat.state(), *seat.inputs());
        for i in 0..NDOF {
            let ours = seat.output(Output::A(i));
            let theirs = seat.system.output(Output::A(i), &z, &u);
            let (c, d) = seat.system.output_row(Output::A(i));
            let scale: f64 = c
                .iter()
                .zip(z.iter())
                .map(|(c, z)| (c * z).abs())
                .sum::<f64>()
                + d.iter()
                    .zip(u.iter())
                    .map(|(d, u)| (d * u).abs())
                    .sum::<f64>();
            assert!(scale > 0.0);
            assert!(
                (ours - theirs).abs() <= 1e-15 * scale,
                "a{i}: {ours} vs {theirs}"
            );
        }
    }

    /// A step size whose exponential is out of reach is refused with the discretisation's
    /// reason; nothing changes and the instance keeps stepping normally.
    #[test]
    fn an_impossible_step_size_is_an_error_not_a_hang() {
        let mut seat = Seat::new(params()).unwrap();
        seat.set_input(0, 0.01);
        seat.step(1e-3).unwrap();
        let z = *seat.state();
        for (h, why_not) in [(1e30, "squarings"), (f64::MAX, "non-finite")] {
            let t = std::time::Instant::now();
            match seat.step(h) {
                Err(StepError::Discretisation(why)) => {
                    assert!(why.contains(&format!("h = {h:e} s")), "{why}");
                    assert!(why.contains(why_not), "{why}");
                }
                other => panic!("h = {h}: {other:?}"),
            }
            assert!(t.elapsed().as_millis() < 100, "h = {h}: {:?}", t.elapsed());
            assert_eq!(seat.state(), &z);
            assert_eq!(seat.cache.len(), 1);
        }
        seat.step(1e-3).unwrap();
        assert_ne!(seat.state(), &z);
    }

    /// Inputs so large the state overflows: the step is refused, the state kept.
    #[test]
    fn a_non_finite_step_is_refused() {
        let mut seat = Seat::new(params()).unwrap();
        seat.set_input(0, -1e308);
        seat.set_input(1, 1e308);
        let z = *seat.state();
        assert_eq!(seat.step(1e-3), Err(StepError::NonFinite));
        assert_eq!(seat.state(), &z);
    }

    /// `acceleration` gives the bits of its documented order computed one scalar at a time.
    #[test]
    fn acceleration_follows_its_documented_order() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((seed % 13) as i32 - 6)
        };
        for _ in 0..500 {
            let c: [f64; NSTATE] = std::array::from_fn(|_| next());
            let z: [f64; NSTATE] = std::array::from_fn(|_| next());
            let (d, u) = ([next(), next()], [next(), next()]);
            let t: [f64; 8] = std::array::from_fn(|k| c[k] * z[k] + c[k + 8] * z[k + 8]);
            let want = ((t[0] + t[4]) + (t[2] + t[6])) + ((t[1] + t[5]) + (t[3] + t[7]));
            let want = want + d[0] * u[0] + d[1] * u[1];
            assert_eq!(acceleration(&c, &d, &z, &u).to_bits(), want.to_bits());
        }
    }
}

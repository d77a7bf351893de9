//! `Seat`: one simulation of the model: parameters, state, held inputs and the cache of
//! exact step maps. The FMU instance wraps one of these.

use super::{
    Discrete, InputVec, Output, ParamError, Params, StateVec, System, NDOF, NINPUT, NSTATE,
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

#[derive(Clone, Debug)]
pub struct Seat {
    params: Params,
    system: System,
    acc: AccRows,
    cache: Vec<Discrete>,
    /// `[x_se, x1..x7, v_se, v1..v7]` (m, m/s), from static equilibrium.
    z: StateVec,
    /// `[x_b, v_b]` (m, m/s) at the current time.
    u: InputVec,
    /// `[ẋ_b, v̇_b]` over the next step (first-order hold); zero means zero-order hold.
    du: InputVec,
}

impl Seat {
    /// At rest at static equilibrium, floor at 0.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let system = System::new(&params);
        Ok(Seat {
            acc: AccRows::new(&system),
            system,
            params,
            cache: Vec::with_capacity(CACHE),
            z: StateVec::zeros(),
            u: InputVec::zeros(),
            du: InputVec::zeros(),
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
            self.system = System::new(&params);
            self.acc = AccRows::new(&self.system);
            self.cache.clear();
        }
        Ok(())
    }

    pub fn state(&self) -> &StateVec {
        &self.z
    }

    pub fn set_state(&mut self, z: StateVec) {
        self.z = z;
    }

    pub fn inputs(&self) -> &InputVec {
        &self.u
    }

    pub fn input_derivatives(&self) -> &InputVec {
        &self.du
    }

    /// Sets input `j` (0 `x_b` in m, 1 `v_b` in m/s); its derivative goes back to zero
    /// until the master sets one again.
    pub fn set_input(&mut self, j: usize, value: f64) {
        self.u[j] = value;
        self.du[j] = 0.0;
    }

    /// Puts back inputs and their derivatives as [`Seat::inputs`] and
    /// [`Seat::input_derivatives`] gave them.
    pub fn restore_inputs(&mut self, u: InputVec, du: InputVec) {
        self.u = u;
        self.du = du;
    }

    /// Sets the rate of change of input `j` over the coming steps (m/s or m/s²).
    pub fn set_input_derivative(&mut self, j: usize, value: f64) {
        self.du[j] = value;
    }

    /// Puts every mass at rest at the static equilibrium for the current floor position:
    /// `x_i = x_b`, `ẋ_i = 0`.
    pub fn settle(&mut self) {
        self.z = StateVec::zeros();
        for i in 0..NDOF {
            self.z[i] = self.u[0];
        }
    }

    /// Advances by `h` (s, > 0) exactly; the inputs follow their derivatives over the step.
    /// A step whose map cannot be computed, or whose result is not finite (inputs of absurd
    /// size), is not taken.
    #[inline]
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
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

    /// `order`-th time derivative of an output at the current time.
    pub fn output_derivative(&self, o: Output, order: u32) -> f64 {
        self.system
            .output_derivative(o, order, &self.z, &self.u, &self.du)
    }

    /// `∂y/∂z_s`: the output's dependence on state `s` (`c[s]` of `y = c·z + d·u`).
    pub fn output_state_gain(&self, o: Output, s: usize) -> f64 {
        self.system.output_row(o).0[s]
    }

    /// `∂y/∂u_j`: the output's direct dependence on input `j`. While `settled` (before the
    /// simulation starts, the state follows the floor as [`Seat::settle`] puts it), moving
    /// `x_b` moves every mass with it.
    pub fn output_gain(&self, o: Output, j: usize, settled: bool) -> f64 {
        let (c, d) = self.system.output_row(o);
        if settled && j == 0 {
            c.rows(0, NDOF).sum() + d[0]
        } else {
            d[j]
        }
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

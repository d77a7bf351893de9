//! The first-order state-space form `ż = A z + B u`, `z = [x; ẋ]`, `u = [x_b; ẋ_b]`, and the
//! outputs `y = c·z + d·u` that the FMU publishes; in acceleration mode the same `A` with
//! `z` relative to the floor and `u = [a_b; 0]` (see [`InputMode`]).

use super::{
    damping_matrix, input_matrix, mass_matrix, stiffness_matrix, InputMode, InputVec, Params,
    StateVec, NDOF, NINPUT, NSTATE,
};
use nalgebra::SMatrix;

/// One published output. Indices are degrees of freedom (0 = seat, `i` = segment `xi`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// Displacement `x_se`, `x1`..`x7` (m).
    X(usize),
    /// Velocity `v_se`, `v1`..`v7` (m/s).
    V(usize),
    /// Acceleration `a_se`, `a1`..`a7` (m/s²).
    A(usize),
    /// Seat suspension working space `ssws = x_se - x_b` (m).
    Ssws,
    /// Force of the seat suspension on the floor `F_b = k_se (x_se - x_b) + c_se (ẋ_se - ẋ_b)` (N).
    Fb,
    /// Total force of the seat on the floor, positive up, static weight included:
    /// `F_total = F_b - m_susp g` (N).
    Ftotal,
}

impl Output {
    /// Number of outputs the model has: x, v, a of every mass, `ssws`, `F_b` and `F_total`.
    pub const COUNT: usize = 3 * NDOF + 3;
}

/// `a·b` summed in four interleaved lanes: a short dependency chain, so it takes a few
/// cycles rather than one floating-point add latency per term.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert!(a.len().is_multiple_of(4) && a.len() == b.len());
    let mut lanes = [0.0; 4];
    for (ca, cb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for k in 0..4 {
            lanes[k] += ca[k] * cb[k];
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

/// The continuous-time system matrices for one set of parameters and one input mode.
///
/// In acceleration mode, `z` is relative to the floor (`z = x − 1·x_b`), `u = [a_b; 0]`, and
/// the displacements and velocities this gives are relative too: [`super::Seat`] adds the
/// floor's own motion. The accelerations are absolute (`z̈ + 1·a_b`, in which `a_b` cancels).
#[derive(Clone, Debug)]
pub struct System {
    pub mode: InputMode,
    pub a: SMatrix<f64, NSTATE, NSTATE>,
    pub b: SMatrix<f64, NSTATE, NINPUT>,
    /// Column `i`: the row of `[A B]` giving acceleration `i`, stored contiguously because
    /// masters read accelerations at every step.
    acc: SMatrix<f64, { NSTATE + NINPUT }, NDOF>,
    k_se: f64,
    c_se: f64,
    /// The static weight the seat suspension carries, `m_susp g` (N).
    weight: f64,
}

impl System {
    /// Displacement mode: `A = [0 I; -M⁻¹K -M⁻¹C]`, `B = [0; M⁻¹F]`. Parameters must be
    /// valid (masses > 0).
    pub fn new(p: &Params) -> Self {
        Self::with_mode(p, InputMode::Displacement)
    }

    /// The system for `mode`: in acceleration mode the same `A` and `B = [0 0; −1 0]`
    /// (`z̈ = −M⁻¹K z − M⁻¹C ż − 1·a_b`).
    pub fn with_mode(p: &Params, mode: InputMode) -> Self {
        let m_inv = mass_matrix(p).map_diagonal(|m| 1.0 / m);
        let m_inv = SMatrix::<f64, NDOF, NDOF>::from_diagonal(&m_inv);
        let mut a = SMatrix::<f64, NSTATE, NSTATE>::zeros();
        a.fixed_view_mut::<NDOF, NDOF>(0, NDOF)
            .copy_from(&SMatrix::<f64, NDOF, NDOF>::identity());
        a.fixed_view_mut::<NDOF, NDOF>(NDOF, 0)
            .copy_from(&(-m_inv * stiffness_matrix(p)));
        a.fixed_view_mut::<NDOF, NDOF>(NDOF, NDOF)
            .copy_from(&(-m_inv * damping_matrix(p)));
        let mut b = SMatrix::<f64, NSTATE, NINPUT>::zeros();
        match mode {
            InputMode::Displacement => b
                .fixed_view_mut::<NDOF, NINPUT>(NDOF, 0)
                .copy_from(&(m_inv * input_matrix(p))),
            InputMode::Acceleration => {
                for i in 0..NDOF {
                    b[(NDOF + i, 0)] = -1.0;
                }
            }
        }
        let mut acc = SMatrix::<f64, { NSTATE + NINPUT }, NDOF>::zeros();
        for i in 0..NDOF {
            acc.fixed_view_mut::<NSTATE, 1>(0, i)
                .copy_from(&a.row(NDOF + i).transpose());
            // Absolute accelerations: `z̈ + a_b` has no direct feed of `a_b`.
            if mode == InputMode::Displacement {
                acc.fixed_view_mut::<NINPUT, 1>(NSTATE, i)
                    .copy_from(&b.row(NDOF + i).transpose());
            }
        }
        System {
            mode,
            a,
            b,
            acc,
            k_se: p.k_se,
            c_se: p.c_se,
            weight: p.m_susp() * super::G,
        }
    }

    /// `ż` for state `z` and input `u`.
    pub fn derivative(&self, z: &StateVec, u: &InputVec) -> StateVec {
        self.a * z + self.b * u
    }

    /// The output as a linear map of state and input: `y = c·z + d·u` (for `F_total`, the
    /// map of its varying part `F_b`: the weight is constant, so it has no derivatives).
    pub fn output_row(&self, o: Output) -> (StateVec, InputVec) {
        let mut c = StateVec::zeros();
        let mut d = InputVec::zeros();
        match o {
            Output::X(i) => c[i] = 1.0,
            Output::V(i) => c[NDOF + i] = 1.0,
            Output::A(i) => {
                c = self.acc.fixed_view::<NSTATE, 1>(0, i).into_owned();
                d = self.acc.fixed_view::<NINPUT, 1>(NSTATE, i).into_owned();
            }
            Output::Ssws => {
                c[0] = 1.0;
                d[0] = -1.0;
            }
            Output::Fb | Output::Ftotal => {
                c[0] = self.k_se;
                c[NDOF] = self.c_se;
                d = InputVec::new(-self.k_se, -self.c_se);
            }
        }
        if self.mode == InputMode::Acceleration && !matches!(o, Output::A(_)) {
            // Relative to the floor already: `ssws = z_se`, `F_b = k_se z_se + c_se ż_se`.
            d = InputVec::zeros();
        }
        (c, d)
    }

    /// The output's value for state `z` and input `u`.
    #[inline]
    pub fn output(&self, o: Output, z: &StateVec, u: &InputVec) -> f64 {
        match o {
            Output::X(i) => z[i],
            Output::V(i) => z[NDOF + i],
            Output::A(i) => {
                let row = self.acc.column(i);
                let (c, d) = row.as_slice().split_at(NSTATE);
                dot(c, z.as_slice()) + d[0] * u[0] + d[1] * u[1]
            }
            Output::Ssws if self.mode == InputMode::Acceleration => z[0],
            Output::Fb if self.mode == InputMode::Acceleration => {
                self.k_se * z[0] + self.c_se * z[NDOF]
            }
            Output::Ssws => z[0] - u[0],
            Output::Fb => self.k_se * (z[0] - u[0]) + self.c_se * (z[NDOF] - u[1]),
            Output::Ftotal => self.output(Output::Fb, z, u) - self.weight,
        }
    }

    /// The `order`-th time derivative of the output, the inputs changing as `u + du·t`:
    /// `y⁽ⁿ⁾ = c·wₙ + d·u⁽ⁿ⁾` with `w₀ = z`, `wₙ₊₁ = A wₙ + B u⁽ⁿ⁾`.
    pub fn output_derivative(
        &self,
        o: Output,
        order: u32,
        z: &StateVec,
        u: &InputVec,
        du: &InputVec,
    ) -> f64 {
        let u_n = |n: u32| match n {
            0 => *u,
            1 => *du,
            _ => InputVec::zeros(),
        };
        let mut w = *z;
        for n in 0..order {
            w = self.a * w + self.b * u_n(n);
        }
        let (c, d) = self.output_row(o);
        c.dot(&w) + d.dot(&u_n(order))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// splitmix64 in `[lo, hi)`: distinct, reproducible values without a dependency.
    struct Rng(u64);
    impl Rng {
        fn in_range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
            z ^= z >> 31;
            lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// Every parameter its own value (seed 12), so no two links look alike.
    fn distinct(rng: &mut Rng) -> Params {
        let mut m = || rng.in_range(2.0, 40.0);
        let (m_se, m1, m2, m3, m4, m5, m6, m7) = (m(), m(), m(), m(), m(), m(), m(), m());
        let mut k = || rng.in_range(1e4, 3e5);
        let (k_se, k1, k2, k3, k4, k5, k6, k7, k8) = (k(), k(), k(), k(), k(), k(), k(), k(), k());
        let mut c = || rng.in_range(50.0, 3000.0);
        let (c_se, c1, c2, c3, c4, c5, c6, c7, c8) = (c(), c(), c(), c(), c(), c(), c(), c(), c());
        Params {
            m_se,
            m1,
            m2,
            m3,
            m4,
            m5,
            m6,
            m7,
            k_se,
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            k7,
            k8,
            c_se,
            c1,
            c2,
            c3,
            c4,
            c5,
            c6,
            c7,
            c8,
        }
    }

    fn every_output() -> Vec<Output> {
        let mut all: Vec<Output> = (0..NDOF)
            .flat_map(|i| [Output::X(i), Output::V(i), Output::A(i)])
            .collect();
        all.extend([Output::Ssws, Output::Fb, Output::Ftotal]);
        all
    }

    /// With the inputs ramping (`u + du·t`), each output's first and second time derivatives
    /// are, by the chain rule on the linear output map, the output of the state's
    /// derivatives: `y' = y(ż, du) − y(0, 0)`, `y'' = y(z̈, 0) − y(0, 0)` with `ż = A z + B u`,
    /// `z̈ = A ż + B du` (the `− y(0, 0)` removes `F_total`'s constant weight). `output` reads
    /// `[A B]`'s rows, `output_derivative` the output rows, so a sign or a term lost in
    /// either shows.
    #[test]
    fn output_derivatives_with_ramping_inputs_follow_the_chain_rule() {
        let mut rng = Rng(12);
        for _ in 0..3 {
            let p = distinct(&mut rng);
            let sys = System::new(&p);
            let z = StateVec::from_fn(|i, _| rng.in_range(-0.05, 0.05) * (1.0 + i as f64));
            let u = InputVec::new(rng.in_range(-0.03, 0.03), rng.in_range(-0.5, 0.5));
            let du = InputVec::new(rng.in_range(-0.5, 0.5), rng.in_range(-20.0, 20.0));
            let zd = sys.a * z + sys.b * u;
            let zdd = sys.a * zd + sys.b * du;
            let zero = (StateVec::zeros(), InputVec::zeros());
            for o in every_output() {
                let base = sys.output(o, &zero.0, &zero.1);
                let d1 = sys.output(o, &zd, &du) - base;
                let d2 = sys.output(o, &zdd, &zero.1) - base;
                for (order, want) in [(1, d1), (2, d2)] {
                    let got = sys.output_derivative(o, order, &z, &u, &du);
                    let scale = want.abs().max(1e-300);
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "{o:?}, order {order}: {got} against {want}"
                    );
                }
            }
            // F_b written out: k_se (ẋ_se − ẋ_b) + c_se (ẍ_se − ẍ_b), ẍ_b = du[1].
            let fb = p.k_se * (zd[0] - du[0]) + p.c_se * (zd[NDOF] - du[1]);
            let got = sys.output_derivative(Output::Fb, 1, &z, &u, &du);
            assert!((got - fb).abs() <= 1e-12 * fb.abs(), "{got} against {fb}");
        }
    }
}

//! Exact discretisation over one step `h` of `ż = A z + B₀ u + B₁ u̇`, by the block matrix
//! exponential of the augmented system (Van Loan, "Computing integrals involving the matrix
//! exponential", IEEE Trans. Automatic Control 23(3), 1978):
//!
//! - zero-order hold (`u` constant over the step): `exp([[A, B₀], [0, 0]] h) = [[Φ, Γ], [0, I]]`,
//!   so `z(h) = Φ z(0) + Γ u`;
//! - first-order hold (`u(t) = u(0) + t u̇` over the step, `u̇` given): with `u̇ = w`, `ẇ = 0`,
//!   `exp([[A, B₀, B₁], [0, 0, I], [0, 0, 0]] h) = [[Φ, Γ₀, Γ₁], [0, I, hI], [0, 0, I]]`, so
//!   `z(h) = Φ z(0) + Γ₀ u(0) + Γ₁ u̇`. `B₁` is the direct feed of `u̇` into `ż` (a damper
//!   driven by a displacement input); `Γ₁` is then the response to both.
//!
//! `Φ = e^{Ah}`, `Γ₀ = ∫₀ʰ e^{As} ds B₀`, `Γ₁ = ∫₀ʰ e^{As} (h − s) ds B₀ + ∫₀ʰ e^{As} ds B₁`.

use crate::expm::{expm, norm1, ExpmError};
use nalgebra::{Const, DimMin, SMatrix, SVector};
use std::fmt;

/// The step map could not be computed for this `h` and this system.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscretisationError {
    /// Step size (s).
    pub h: f64,
    /// 1-norm of the augmented matrix times `h`.
    pub norm: f64,
    pub cause: ExpmError,
}

impl fmt::Display for DiscretisationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot discretise the model over h = {:e} s: the matrix exponential of A·h \
             (1-norm {:e}) failed: {}",
            self.h, self.norm, self.cause
        )
    }
}

impl std::error::Error for DiscretisationError {}

/// The exact step map for inputs held over a step of `h` (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Zoh<const N: usize, const M: usize> {
    pub h: f64,
    /// `Φ = e^{Ah}`.
    pub phi: SMatrix<f64, N, N>,
    /// `Γ`: the response to the held input.
    pub gamma: SMatrix<f64, N, M>,
}

impl<const N: usize, const M: usize> Zoh<N, M> {
    /// `Φ z + Γ u`.
    pub fn step(&self, z: &SVector<f64, N>, u: &SVector<f64, M>) -> SVector<f64, N> {
        self.phi * z + self.gamma * u
    }
}

/// The exact step map for inputs changing linearly over a step of `h` (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Foh<const N: usize, const M: usize> {
    pub h: f64,
    /// `Φ = e^{Ah}`.
    pub phi: SMatrix<f64, N, N>,
    /// `Γ₀`: the response to the input's value at the step's start (as if held).
    pub gamma0: SMatrix<f64, N, M>,
    /// `Γ₁`: the response to the input changing at a unit rate over the step.
    pub gamma1: SMatrix<f64, N, M>,
}

impl<const N: usize, const M: usize> Foh<N, M> {
    /// `Φ z + Γ₀ u + Γ₁ u̇`, with `u` the input at the step's start and `u̇` its rate.
    pub fn step(
        &self,
        z: &SVector<f64, N>,
        u: &SVector<f64, M>,
        du: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.phi * z + self.gamma0 * u + self.gamma1 * du
    }
}

/// `e^X` of the augmented matrix `X`, the error carrying `h` and `‖X‖₁`.
fn exp_aug<const K: usize>(
    x: &SMatrix<f64, K, K>,
    h: f64,
) -> Result<SMatrix<f64, K, K>, DiscretisationError>
where
    Const<K>: DimMin<Const<K>, Output = Const<K>>,
{
    expm(x).map_err(|cause| DiscretisationError {
        h,
        norm: norm1(x),
        cause,
    })
}

/// The zero-order-hold map of `ż = A z + B u` over `h`; `K` must be `N + M`.
pub fn zoh<const N: usize, const M: usize, const K: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    h: f64,
) -> Result<Zoh<N, M>, DiscretisationError>
where
    Const<K>: DimMin<Const<K>, Output = Const<K>>,
{
    const { assert!(K == N + M, "the augmented size K must be N + M") };
    let mut e = SMatrix::<f64, K, K>::zeros();
    e.fixed_view_mut::<N, N>(0, 0).copy_from(&(a * h));
    e.fixed_view_mut::<N, M>(0, N).copy_from(&(b * h));
    let x = exp_aug(&e, h)?;
    Ok(Zoh {
        h,
        phi: x.fixed_view::<N, N>(0, 0).into_owned(),
        gamma: x.fixed_view::<N, M>(0, N).into_owned(),
    })
}

/// The first-order-hold map of `ż = A z + B₀ u + B₁ u̇` over `h` (`b1: None` for no direct
/// feed of `u̇`, an exact zero block); `K` must be `N + 2M`.
pub fn foh<const N: usize, const M: usize, const K: usize>(
    a: &SMatrix<f64, N, N>,
    b0: &SMatrix<f64, N, M>,
    b1: Option<&SMatrix<f64, N, M>>,
    h: f64,
) -> Result<Foh<N, M>, DiscretisationError>
where
    Const<K>: DimMin<Const<K>, Output = Const<K>>,
{
    const { assert!(K == N + 2 * M, "the augmented size K must be N + 2M") };
    let mut e = SMatrix::<f64, K, K>::zeros();
    e.fixed_view_mut::<N, N>(0, 0).copy_from(&(a * h));
    e.fixed_view_mut::<N, M>(0, N).copy_from(&(b0 * h));
    if let Some(b1) = b1 {
        e.fixed_view_mut::<N, M>(0, N + M).copy_from(&(b1 * h));
    }
    e.fixed_view_mut::<M, M>(N, N + M)
        .copy_from(&(SMatrix::<f64, M, M>::identity() * h));
    let x = exp_aug(&e, h)?;
    Ok(Foh {
        h,
        phi: x.fixed_view::<N, N>(0, 0).into_owned(),
        gamma0: x.fixed_view::<N, M>(0, N).into_owned(),
        gamma1: x.fixed_view::<N, M>(0, N + M).into_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use nalgebra::{Matrix1, Matrix2, Vector2};

    fn close(got: f64, want: f64, tol: f64) -> bool {
        (got - want).abs() <= tol * want.abs().max(1e-300)
    }

    /// `ż = a z + b₀ u + b₁ u̇`, scalar: `Φ = e^{ah}`, `Γ₀ = b₀ (e^{ah} − 1)/a`,
    /// `Γ₁ = b₀ (e^{ah} − 1 − ah)/a² + b₁ (e^{ah} − 1)/a`, evaluated with `exp_m1` so that
    /// the closed form itself keeps its digits at small `ah`.
    #[test]
    fn scalar_system_matches_closed_form() {
        let mut rng = Rng(31);
        for _ in 0..40 {
            let a = 30.0 * rng.next();
            let (b0, b1) = (5.0 * rng.next(), 3.0 * rng.next());
            let h = 10f64.powf(-3.0 + 2.5 * (rng.next() + 1.0) / 2.0);
            let ah = a * h;
            let em1 = ah.exp_m1();
            // (e^x − 1 − x)/x² by its series where cancellation would eat the digits.
            let e2 = if ah.abs() < 1e-2 {
                0.5 + ah / 6.0 + ah * ah / 24.0 + ah.powi(3) / 120.0
            } else {
                (em1 - ah) / (ah * ah)
            };
            let g0 = b0 * h * em1 / ah;
            let g1 = b0 * h * h * e2 + b1 * h * em1 / ah;
            let m = |x: f64| Matrix1::new(x);
            let f = foh::<1, 1, 3>(&m(a), &m(b0), Some(&m(b1)), h).unwrap();
            let z = zoh::<1, 1, 2>(&m(a), &m(b0), h).unwrap();
            let what = format!("a = {a}, b = ({b0}, {b1}), h = {h}");
            assert!(close(f.phi[0], ah.exp(), 1e-14), "Φ, {what}");
            assert!(close(f.gamma0[0], g0, 1e-13), "Γ₀, {what}");
            assert!(close(f.gamma1[0], g1, 1e-12), "Γ₁, {what}");
            assert!(close(z.phi[0], ah.exp(), 1e-14), "zoh Φ, {what}");
            assert!(close(z.gamma[0], g0, 1e-13), "zoh Γ, {what}");
            assert_eq!((f.h, z.h), (h, h));
        }
    }

    /// `ẍ = u`: `Φ = [[1, h], [0, 1]]`, `Γ₀ = [h²/2, h]`, `Γ₁ = [h³/6, h²/2]`.
    #[test]
    fn double_integrator_matches_closed_form() {
        let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let b = Vector2::new(0.0, 1.0);
        for h in [1e-4, 1e-3, 0.037, 0.5, 2.0, 13.0] {
            let f = foh::<2, 1, 4>(&a, &b, None, h).unwrap();
            let z = zoh::<2, 1, 3>(&a, &b, h).unwrap();
            let phi = Matrix2::new(1.0, h, 0.0, 1.0);
            assert!((f.phi - phi).abs().max() <= 1e-15 * h.max(1.0), "h = {h}");
            assert!((z.phi - phi).abs().max() <= 1e-15 * h.max(1.0), "h = {h}");
            for (got, want) in [
                (f.gamma0[0], h * h / 2.0),
                (f.gamma0[1], h),
                (f.gamma1[0], h.powi(3) / 6.0),
                (f.gamma1[1], h * h / 2.0),
                (z.gamma[0], h * h / 2.0),
                (z.gamma[1], h),
            ] {
                assert!(close(got, want, 1e-14), "h = {h}: {got} vs {want}");
            }
        }
    }

    /// `ẍ = −ω² x − 2ζω ẋ + u` against the closed-form responses of the damped oscillator
    /// to a step and to a ramp of the force (the Duhamel integrals done by hand), and the
    /// direct feed `B₁` of a base-driven damper: `Γ₁` gains `∫₀ʰ e^{As} ds B₁`, the `Γ₀` of
    /// the same system driven by `B₁`.
    #[test]
    fn damped_oscillator_matches_closed_form() {
        for (w, zeta, h) in [
            (37.0f64, 0.13f64, 1e-3),
            (6.3, 0.41, 0.05),
            (120.0, 0.02, 0.2),
        ] {
            let (s, wd) = (zeta * w, w * (1.0 - zeta * zeta).sqrt());
            let a = Matrix2::new(0.0, 1.0, -w * w, -2.0 * s);
            let b0 = Vector2::new(0.0, 1.0);
            let b1 = Vector2::new(0.0, 0.7);
            // Unit impulse response x(t), its integral (step response) and double integral
            // (ramp response), in closed form.
            let imp = |t: f64| (-s * t).exp() * (wd * t).sin() / wd;
            let step = |t: f64| {
                (1.0 - (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin())) / (w * w)
            };
            let ramp = |t: f64| {
                (t - 2.0 * s / (w * w)
                    + (-s * t).exp()
                        * ((2.0 * s / (w * w)) * (wd * t).cos()
                            + ((s * s - wd * wd) / (w * w * wd)) * (wd * t).sin()))
                    / (w * w)
            };
            let f = foh::<2, 1, 4>(&a, &b0, Some(&b1), h).unwrap();
            let what = format!("ω = {w}, ζ = {zeta}, h = {h}");
            let scale = 1.0 / (w * w);
            for (got, want, tol) in [
                (f.gamma0[0], step(h), 1e-12 * scale),
                (f.gamma0[1], imp(h), 1e-12 * scale * w),
                (
                    f.gamma1[0],
                    ramp(h) + 0.7 * step(h),
                    1e-12 * scale * h.max(scale),
                ),
                (f.gamma1[1], step(h) + 0.7 * imp(h), 1e-12 * scale * w),
            ] {
                assert!((got - want).abs() <= tol, "{what}: {got} vs {want}");
            }
        }
    }

    /// The maps compose: two half steps, the input ramp continuing across the middle, are
    /// one whole step; and the zero-order hold's `Γ` is the first-order hold's `Γ₀`. On
    /// random dense systems, a check independent of any closed form.
    #[test]
    fn half_steps_compose_to_a_whole_step() {
        let mut rng = Rng(8608);
        for _ in 0..20 {
            let a = SMatrix::<f64, 5, 5>::from_fn(|_, _| 20.0 * rng.next());
            let b0 = SMatrix::<f64, 5, 2>::from_fn(|_, _| rng.next());
            let b1 = SMatrix::<f64, 5, 2>::from_fn(|_, _| rng.next());
            let z0 = SVector::<f64, 5>::from_fn(|_, _| rng.next());
            let (u, du) = (
                SVector::<f64, 2>::from_fn(|_, _| rng.next()),
                SVector::<f64, 2>::from_fn(|_, _| 10.0 * rng.next()),
            );
            let h = 0.02;
            let one = foh::<5, 2, 9>(&a, &b0, Some(&b1), h).unwrap();
            let half = foh::<5, 2, 9>(&a, &b0, Some(&b1), h / 2.0).unwrap();
            let whole = one.step(&z0, &u, &du);
            let mid = half.step(&z0, &u, &du);
            let two = half.step(&mid, &(u + du * (h / 2.0)), &du);
            let err = (whole - two).abs().max();
            assert!(err <= 1e-12 * whole.abs().max().max(1.0), "{err}");
            let z = zoh::<5, 2, 7>(&a, &b0, h).unwrap();
            assert!((z.phi - one.phi).abs().max() <= 1e-13 * one.phi.abs().max());
            assert!((z.gamma - one.gamma0).abs().max() <= 1e-13 * one.gamma0.abs().max());
            let held = z.step(&z0, &u);
            let held2 = one.step(&z0, &u, &SVector::zeros());
            assert!((held - held2).abs().max() <= 1e-13 * held.abs().max().max(1.0));
        }
    }

    #[test]
    fn a_bad_system_is_an_error_naming_the_step() {
        let a = Matrix2::new(0.0, f64::NAN, 0.0, 0.0);
        let b = Vector2::new(0.0, 1.0);
        let err = foh::<2, 1, 4>(&a, &b, None, 1e-3).unwrap_err();
        assert_eq!(err.cause, ExpmError::NonFinite);
        assert!(err.to_string().contains("h = 1e-3 s"), "{err}");
        let a = Matrix2::new(-1e300, 0.0, 0.0, 0.0);
        let err = zoh::<2, 1, 3>(&a, &b, 0.5).unwrap_err();
        assert!(matches!(err.cause, ExpmError::TooLarge { .. }), "{err:?}");
        assert_eq!((err.h, err.norm), (0.5, 0.5e300));
    }
}

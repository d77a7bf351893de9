//! Local refinement of a GA's optimum by the Nelder–Mead simplex method, for a smooth
//! objective (a fit to measured data, say) where the GA's last digits are slow to come.
//!
//! The method as J. C. Lagarias, J. A. Reeds, M. H. Wright, P. E. Wright, "Convergence
//! properties of the Nelder–Mead simplex method in low dimensions", SIAM J. Optim. 9(1),
//! 1998, with the standard coefficients (reflection 1, expansion 2, contraction 1/2, shrink
//! 1/2), every point clamped into the bounds. Written here rather than taken from `argmin`
//! because the initial simplex and each shrink are batches that the study's workers
//! evaluate in parallel, which a cost function called one point at a time cannot give.
//! Knows nothing of FMUs: it sees a batch evaluator of numbers (+inf for a failed or
//! infeasible point).

/// Why the refinement stopped, and what it spent.
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    pub x: Vec<f64>,
    pub value: f64,
    pub iterations: usize,
    pub evaluations: usize,
    /// The simplex's spread of values fell below the tolerance (else: the iteration limit).
    pub converged: bool,
}

/// Minimises from `x0` (value `f0`) inside `lo..hi`, the first simplex spanning `scale`
/// of each bound range; stops when the values of the simplex agree within `tol`
/// (relative) and its points within `tol` of each range, or after `max_iter` iterations.
#[allow(clippy::too_many_arguments)]
pub fn nelder_mead(
    x0: &[f64],
    f0: f64,
    lo: &[f64],
    hi: &[f64],
    scale: f64,
    tol: f64,
    max_iter: usize,
    mut eval: impl FnMut(&[Vec<f64>]) -> Vec<f64>,
) -> Refined {
    let n = x0.len();
    let clamp = |x: Vec<f64>| -> Vec<f64> {
        x.iter()
            .zip(lo.iter().zip(hi))
            .map(|(v, (l, h))| v.clamp(*l, *h))
            .collect()
    };
    let mut evaluations = 0;
    let mut batch = |xs: &[Vec<f64>], count: &mut usize| -> Vec<f64> {
        *count += xs.len();
        eval(xs)
            .into_iter()
            .map(|v| if v.is_nan() { f64::INFINITY } else { v })
            .collect()
    };
    // The first simplex: x0 and a step along each axis (away from the nearer bound).
    let mut others = vec![];
    for i in 0..n {
        let mut x = x0.to_vec();
        let step = scale * (hi[i] - lo[i]);
        x[i] = if x[i] + step <= hi[i] {
            x[i] + step
        } else {
            x[i] - step
        };
        others.push(clamp(x));
    }
    let values = batch(&others, &mut evaluations);
    let mut simplex: Vec<(Vec<f64>, f64)> = std::iter::once((x0.to_vec(), f0))
        .chain(others.into_iter().zip(values))
        .collect();
    let mut iterations = 0;
    let mut converged = false;
    while iterations < max_iter {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (best, worst) = (simplex[0].1, simplex[n].1);
        let spread_x = (0..n).all(|i| {
            simplex
                .iter()
                .all(|(x, _)| (x[i] - simplex[0].0[i]).abs() <= tol * (hi[i] - lo[i]))
        });
        if (worst - best).abs() <= tol * best.abs().max(f64::MIN_POSITIVE) && spread_x {
            converged = true;
            break;
        }
        iterations += 1;
        let centroid: Vec<f64> = (0..n)
            .map(|i| simplex[..n].iter().map(|(x, _)| x[i]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            clamp(
                centroid
                    .iter()
                    .zip(&simplex[n].0)
                    .map(|(c, w)| c + t * (c - w))
                    .collect(),
            )
        };
        let xr = along(1.0);
        let fr = batch(std::slice::from_ref(&xr), &mut evaluations)[0];
        let second_worst = simplex[n - 1].1;
        if fr < best {
            let xe = along(2.0);
            let fe = batch(std::slice::from_ref(&xe), &mut evaluations)[0];
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
            continue;
        }
        if fr < second_worst {
            simplex[n] = (xr, fr);
            continue;
        }
        // Contraction: outside when the reflection beat the worst, else inside.
        let (xc, fc) = if fr < worst {
            let xc = along(0.5);
            let fc = batch(std::slice::from_ref(&xc), &mut evaluations)[0];
            (xc, fc)
        } else {
            let xc = along(-0.5);
            let fc = batch(std::slice::from_ref(&xc), &mut evaluations)[0];
            (xc, fc)
        };
        if fc < fr.min(worst) {
            simplex[n] = (xc, fc);
            continue;
        }
        // Shrink towards the best point, the new points in one batch.
        let b = simplex[0].0.clone();
        let shrunk: Vec<Vec<f64>> = simplex[1..]
            .iter()
            .map(|(x, _)| clamp(b.iter().zip(x).map(|(b, x)| b + 0.5 * (x - b)).collect()))
            .collect();
        let values = batch(&shrunk, &mut evaluations);
        for (slot, (x, v)) in simplex[1..].iter_mut().zip(shrunk.into_iter().zip(values)) {
            *slot = (x, v);
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (x, value) = simplex.swap_remove(0);
    Refined {
        x,
        value,
        iterations,
        evaluations,
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_rosenbrock_and_of_a_bounded_quadratic() {
        let rosen = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let eval = |xs: &[Vec<f64>]| xs.iter().map(|x| rosen(x)).collect();
        let x0 = [-1.2, 1.0];
        let r = nelder_mead(
            &x0,
            rosen(&x0),
            &[-2.0, -2.0],
            &[2.0, 2.0],
            0.05,
            1e-10,
            2000,
            eval,
        );
        assert!(r.converged, "{r:?}");
        assert!(
            (r.x[0] - 1.0).abs() < 1e-4 && (r.x[1] - 1.0).abs() < 1e-4,
            "{r:?}"
        );
        // A minimum outside the bounds: the refinement ends on the bound.
        let q = |x: &[f64]| (x[0] - 3.0).powi(2) + (x[1] + 0.5).powi(2) + 2.0 * x[2] * x[2];
        let eval = |xs: &[Vec<f64>]| xs.iter().map(|x| q(x)).collect();
        let x0 = [0.2, 0.3, 0.4];
        let r = nelder_mead(&x0, q(&x0), &[-1.0; 3], &[1.0; 3], 0.1, 1e-12, 5000, eval);
        assert!((r.x[0] - 1.0).abs() < 1e-6, "{r:?}");
        assert!((r.x[1] + 0.5).abs() < 1e-5 && r.x[2].abs() < 1e-5, "{r:?}");
    }
}

//! Heuristic crossover (MATLAB `crossoverheuristic`): the child lies on the line through the
//! two parents, past the better one by `ratio`: `child = worse + ratio·(better − worse)`.
//! Genes that land outside the bounds are clamped to them, so optima on a bound are reachable.

use super::Bounds;

pub fn heuristic(
    a: &[f64],
    score_a: f64,
    b: &[f64],
    score_b: f64,
    ratio: f64,
    bounds: &Bounds,
) -> Vec<f64> {
    let (better, worse) = if score_a <= score_b { (a, b) } else { (b, a) };
    let child: Vec<f64> = better
        .iter()
        .zip(worse)
        .map(|(g, w)| w + ratio * (g - w))
        .collect();
    bounds.clamp(child)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn child_is_beyond_the_better_parent_by_the_ratio() {
        let bounds = Bounds::new(vec![-10.0, -10.0], vec![10.0, 10.0]).unwrap();
        let better = [1.0, 2.0];
        let worse = [0.0, 0.0];
        for (a, sa, b, sb) in [(&better, 1.0, &worse, 2.0), (&worse, 2.0, &better, 1.0)] {
            let c = heuristic(a, sa, b, sb, 1.2, &bounds);
            assert_eq!(c, vec![1.2, 2.4]);
            // On the line through the parents: c - worse = 1.2 (better - worse).
            for k in 0..2 {
                assert!((c[k] - worse[k] - 1.2 * (better[k] - worse[k])).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn child_stays_inside_the_bounds() {
        let bounds = Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        let c = heuristic(&[0.05, 0.9], 1.0, &[0.5, 0.5], 2.0, 1.2, &bounds);
        assert_eq!(c[0], 0.0);
        assert!((c[1] - 0.98).abs() < 1e-12);
    }
}

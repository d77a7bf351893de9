//! Uniform mutation (MATLAB `mutationuniform`): each gene, with probability `rate`, is
//! replaced by a value drawn uniformly between its bounds.

use super::{rng::Rng, Bounds};

pub fn uniform(parent: &[f64], rate: f64, bounds: &Bounds, rng: &mut Rng) -> Vec<f64> {
    parent
        .iter()
        .enumerate()
        .map(|(k, &g)| {
            if rng.unit() < rate {
                rng.uniform(bounds.lo[k], bounds.hi[k])
            } else {
                g
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_zero_copies_rate_one_redraws_within_bounds() {
        let bounds = Bounds::new(vec![10.0, -1.0], vec![20.0, 1.0]).unwrap();
        let mut rng = Rng::seeded(1);
        let p = [15.0, 0.5];
        assert_eq!(uniform(&p, 0.0, &bounds, &mut rng), p.to_vec());
        let mut changed = 0;
        for _ in 0..1000 {
            let c = uniform(&p, 1.0, &bounds, &mut rng);
            assert!(bounds.contains(&c));
            changed += (c[0] != p[0]) as usize;
        }
        assert_eq!(changed, 1000);
        // Rate 0.3: about 30 % of genes change.
        let n: usize = (0..2000)
            .map(|_| (uniform(&p, 0.3, &bounds, &mut rng)[0] != p[0]) as usize)
            .sum();
        assert!((500..700).contains(&n), "{n}");
    }
}

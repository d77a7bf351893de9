//! Stochastic uniform selection (MATLAB `selectionstochunif`): the expectations laid end to
//! end on a line, walked with equal steps from one random start; each step lands on a parent.

use super::rng::Rng;

pub fn stochastic_uniform(expectation: &[f64], n_parents: usize, rng: &mut Rng) -> Vec<usize> {
    let total: f64 = expectation.iter().sum();
    let step = total / n_parents as f64;
    let mut position = rng.unit() * step;
    let mut parents = Vec::with_capacity(n_parents);
    let (mut i, mut edge) = (0, expectation[0]);
    for _ in 0..n_parents {
        while position >= edge && i + 1 < expectation.len() {
            i += 1;
            edge += expectation[i];
        }
        parents.push(i);
        position += step;
    }
    parents
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_individual_is_picked_about_its_expectation() {
        let e = [4.0, 2.0, 1.0, 1.0, 0.0];
        let mut rng = Rng::seeded(3);
        for _ in 0..50 {
            let p = stochastic_uniform(&e, 8, &mut rng);
            assert_eq!(p.len(), 8);
            for (i, &ei) in e.iter().enumerate() {
                let n = p.iter().filter(|&&j| j == i).count() as f64;
                // Stochastic universal sampling never strays more than one from the expectation.
                assert!(
                    (n - ei).abs() < 1.0 + 1e-9,
                    "individual {i}: {n} picks, expected {ei}"
                );
            }
        }
    }
}

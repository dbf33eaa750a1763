//! The cases of a sweep: full grids (Cartesian products) and Latin hypercube samples.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::spec::Variable;
use crate::SweepError;

/// How the cases are chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Sampling {
    /// Every combination of every variable's grid values; the first variable varies slowest.
    Grid,
    /// A Latin hypercube of `samples` cases: each variable's range is cut into `samples`
    /// strata of equal width (in log space for `:log`) and each stratum is used exactly once,
    /// at a uniformly random point inside it. ChaCha8 seeded by `seed`: the same seed gives
    /// the same cases on every machine.
    Lhs {
        /// Number of cases.
        samples: usize,
        /// Seed of the random generator.
        seed: u64,
    },
}

/// One case: its number and the value of each variable \[SI\].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Case number, from 0, in generation order.
    pub index: usize,
    /// One value per variable \[SI\].
    pub values: Vec<f64>,
}

/// The largest sweep accepted (a typo such as `:1000000` would otherwise queue years of work).
pub const MAX_CASES: usize = 10_000_000;

/// Generates the cases.
pub fn generate(vars: &[Variable], sampling: &Sampling) -> Result<Vec<Case>, SweepError> {
    if vars.is_empty() {
        return Err(SweepError::Options(
            "nothing to vary: give at least one --vary PATH=START..END:STEPS".into(),
        ));
    }
    match sampling {
        Sampling::Grid => {
            let mut total: usize = 1;
            for v in vars {
                let n = v.steps.ok_or_else(|| SweepError::Vary {
                    text: v.describe(),
                    reason: "a full grid needs :STEPS on every --vary (or sample with --lhs N)"
                        .into(),
                })?;
                total = total.saturating_mul(n);
            }
            if total > MAX_CASES {
                return Err(SweepError::Options(format!(
                    "the grid has {total} cases, more than the {MAX_CASES} allowed; use fewer steps or --lhs N"
                )));
            }
            let grids: Vec<Vec<f64>> = vars.iter().map(Variable::grid).collect();
            let mut cases = Vec::with_capacity(total);
            let mut idx = vec![0usize; vars.len()];
            for index in 0..total {
                cases.push(Case {
                    index,
                    values: idx.iter().zip(&grids).map(|(&i, g)| g[i]).collect(),
                });
                // odometer: the last variable varies fastest
                for k in (0..idx.len()).rev() {
                    idx[k] += 1;
                    if idx[k] < grids[k].len() {
                        break;
                    }
                    idx[k] = 0;
                }
            }
            Ok(cases)
        }
        Sampling::Lhs { samples, seed } => {
            let n = *samples;
            if n == 0 || n > MAX_CASES {
                return Err(SweepError::Options(format!(
                    "--lhs = {n}: must lie between 1 and {MAX_CASES} (the number of samples)"
                )));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(*seed);
            let columns: Vec<Vec<f64>> = vars
                .iter()
                .map(|v| {
                    let mut strata: Vec<usize> = (0..n).collect();
                    strata.shuffle(&mut rng);
                    strata
                        .into_iter()
                        .map(|s| {
                            let u = (s as f64 + rng.random::<f64>()) / n as f64;
                            v.at(u)
                        })
                        .collect()
                })
                .collect();
            Ok((0..n)
                .map(|index| Case {
                    index,
                    values: columns.iter().map(|c| c[index]).collect(),
                })
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::parse_vary;

    #[test]
    fn grid_is_the_cartesian_product_first_variable_slowest() {
        let vars = vec![
            parse_vary("a.x=1..3:3", true).unwrap(),
            parse_vary("a.y=10..20:2", true).unwrap(),
        ];
        let c = generate(&vars, &Sampling::Grid).unwrap();
        let v: Vec<Vec<f64>> = c.iter().map(|c| c.values.clone()).collect();
        assert_eq!(
            v,
            vec![
                vec![1.0, 10.0],
                vec![1.0, 20.0],
                vec![2.0, 10.0],
                vec![2.0, 20.0],
                vec![3.0, 10.0],
                vec![3.0, 20.0]
            ]
        );
        assert!(c.iter().enumerate().all(|(i, c)| c.index == i));
        let e = generate(&[parse_vary("a.x=1..3", false).unwrap()], &Sampling::Grid)
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs :STEPS"), "{e}");
        assert!(generate(&[], &Sampling::Grid).is_err());
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once_and_is_reproducible() {
        let vars = vec![
            parse_vary("a.x=0..1", false).unwrap(),
            parse_vary("a.y=1..100:log", false).unwrap(),
        ];
        let s = Sampling::Lhs {
            samples: 20,
            seed: 7,
        };
        let c = generate(&vars, &s).unwrap();
        assert_eq!(c.len(), 20);
        for (k, to_unit) in [
            (0, Box::new(|x: f64| x) as Box<dyn Fn(f64) -> f64>),
            (1, Box::new(|y: f64| y.log10() / 2.0)),
        ] {
            let mut strata: Vec<usize> = c
                .iter()
                .map(|c| (to_unit(c.values[k]) * 20.0).floor() as usize)
                .collect();
            strata.sort();
            assert_eq!(strata, (0..20).collect::<Vec<_>>(), "variable {k}");
        }
        assert_eq!(c, generate(&vars, &s).unwrap());
        let other = generate(
            &vars,
            &Sampling::Lhs {
                samples: 20,
                seed: 8,
            },
        )
        .unwrap();
        assert_ne!(c, other);
        assert!(generate(
            &vars,
            &Sampling::Lhs {
                samples: 0,
                seed: 1
            }
        )
        .is_err());
    }
}

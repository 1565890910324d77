//! The NAC configurations of `aibo-nav train --config`: the thesis's three (chapter 4:
//! (λ, γ, α, ε) = (0.2, 0.99, 0.1, π/180), (0.1, 0.99, 0.2, π/180), (0.1, 0.8, 0.3, π/180)) with
//! the corrected softmax score and the ridge solve — the "faithful" mode of nac.md §5.6 — and
//! `robust`, ours.
//!
//! Why `robust` differs (nac.md §1.5, §5.3): with β = 0 and n ≈ 5(d+1) samples per update, a
//! run of at most 2,000 actions allows about a dozen actor updates, each from one policy's
//! data alone. `robust` keeps half of the statistics after an update (β = 0.5), updates after as
//! many fresh samples as the critic has unknowns, normalises the step (α w / max(1, ‖w‖)) so
//! that the reward's scale cannot throw θ far, uses λ = 0.9 (under aliased camera states the
//! gradient of small λ depends on a Markov value fit, and is flipped at λ = 0 in Bartlett's
//! counterexample), γ = 0.95, and places 12 kernels on states the robot has seen (σ by the
//! median heuristic) instead of random unit vectors, whose activations on 53 dimensions are
//! nearly constant. Every preset starts from θ = 0 and knows nothing of the maze.

use std::f64::consts::PI;

use super::agents::{BasisKind, NacConfig};
use super::nac::{NacParams, StepRule};

/// The thesis presets' number of kernels d (the thesis does not print its d).
pub const THESIS_KERNELS: usize = 20;

/// The thesis's σ = 0.75·√2 = 1.06 (§3.5).
pub const THESIS_SIGMA: f64 = 1.06;

/// The preset names, in order.
pub const PRESETS: [&str; 4] = ["1", "2", "3", "robust"];

/// The configuration of `NAME[:KEY=VALUE,…]`: a preset (`1`, `2`, `3`, `robust`) with
/// overrides, for sweeps: `lambda`, `gamma`, `alpha`, `epsilon_deg`, `beta`, `ridge`,
/// `min_samples` and `max_samples` (multiples of the critic's dimension), `step`
/// (`plain`|`normalised`), `d` (kernels), `warmup` (actions before visited centres are placed)
/// and `sigma` (random centres). `None` for an unknown name, key or value.
pub fn preset(spec: &str) -> Option<NacConfig> {
    let (name, overrides) = match spec.split_once(':') {
        Some((n, o)) => (n, o),
        None => (spec, ""),
    };
    let mut c = base_preset(name)?;
    for kv in overrides.split(',').filter(|s| !s.is_empty()) {
        let (k, v) = kv.split_once('=')?;
        let x: Option<f64> = v.parse().ok();
        match k {
            "lambda" => c.nac.lambda = x.filter(|x| (0.0..=1.0).contains(x))?,
            "gamma" => c.nac.gamma = x.filter(|x| (0.0..1.0).contains(x))?,
            "alpha" => c.nac.alpha = x.filter(|x| *x > 0.0)?,
            "epsilon_deg" => c.nac.epsilon_rad = x.filter(|x| *x > 0.0)?.to_radians(),
            "beta" => c.nac.beta = x.filter(|x| (0.0..=1.0).contains(x))?,
            "ridge" => c.nac.ridge = x.filter(|x| *x >= 0.0)?,
            "min_samples" => c.nac.min_samples_factor = x.filter(|x| *x > 0.0)?,
            "max_samples" => c.nac.max_samples_factor = x.filter(|x| *x > 0.0)?,
            "step" => {
                c.nac.step = match v {
                    "plain" => StepRule::Plain,
                    "normalised" => StepRule::Normalised,
                    "unit" => StepRule::Unit,
                    _ => return None,
                }
            }
            "d" | "warmup" | "sigma" => {
                let n = x.filter(|x| *x > 0.0)?;
                c.basis = match (c.basis, k) {
                    (BasisKind::Random { sigma, .. }, "d") => BasisKind::Random {
                        d: n as usize,
                        sigma,
                    },
                    (BasisKind::Random { d, .. }, "sigma") => BasisKind::Random { d, sigma: n },
                    (BasisKind::Visited { warmup_actions, .. }, "d") => BasisKind::Visited {
                        d: n as usize,
                        warmup_actions,
                    },
                    (BasisKind::Visited { d, .. }, "warmup") => BasisKind::Visited {
                        d,
                        warmup_actions: n as usize,
                    },
                    _ => return None,
                }
            }
            _ => return None,
        }
    }
    Some(c)
}

fn base_preset(name: &str) -> Option<NacConfig> {
    let thesis = |lambda, gamma, alpha| NacConfig {
        nac: NacParams::thesis(lambda, gamma, alpha),
        basis: BasisKind::Random {
            d: THESIS_KERNELS,
            sigma: THESIS_SIGMA,
        },
    };
    Some(match name {
        "1" => thesis(0.2, 0.99, 0.1),
        "2" => thesis(0.1, 0.99, 0.2),
        "3" => thesis(0.1, 0.8, 0.3),
        "robust" => NacConfig {
            nac: NacParams {
                lambda: 0.9,
                gamma: 0.95,
                alpha: 1.0,
                epsilon_rad: 5.0 * PI / 180.0,
                beta: 0.5,
                ridge: 1e-4,
                min_samples_factor: 0.5,
                max_samples_factor: 1.5,
                step: StepRule::Normalised,
            },
            basis: BasisKind::Visited {
                d: 12,
                warmup_actions: 40,
            },
        },
        _ => return None,
    })
}

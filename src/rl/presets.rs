//! The NAC configurations of `aibo-nav train --config`: the thesis's three (chapter 4:
//! (λ, γ, α, ε) = (0.2, 0.99, 0.1, π/180), (0.1, 0.99, 0.2, π/180), (0.1, 0.8, 0.3, π/180)) with
//! the corrected softmax score and the ridge solve — the "faithful" mode of nac.md §5.6 — and
//! `robust`, ours.
//!
//! Why `robust` differs (nac.md §1.5, §5.3), each choice measured in open loop on the tuning
//! seeds (`experiments::learning::TUNING_SEEDS`, 900–903, and 904–911 for the kernel sweep; README, "Learning"):
//! the memory first (the newest choice); every choice below it was measured without the memory,
//! with the preset that is now `robust:memory=0`.
//!
//! - **Kernels on visited states**: 12 centres by farthest-point sampling among the states of
//!   the first 40 actions, σ by the median heuristic, instead of random unit vectors, whose
//!   activations on 53 dimensions are nearly constant (the thesis presets' policy stays
//!   uniform). A linear policy on the whole state (`basis=linear`, 270 critic unknowns) never
//!   got enough samples per update and did not learn; 8 principal components
//!   (`basis=principal`) learned on some seeds only.
//! - **Memory** (`memory=1`, `super::memory`): the last action one-hot, whether it failed
//!   (vetoed, timed out, lost its lock) and whether the view changed, as linear features
//!   beside the kernels. Without it the greedy policy repeated a vetoed FORWARD at the
//!   junction's wall until the time limit (the state does not change, so neither does the
//!   choice). On the 12 tuning seeds in open loop (10 fresh starts each, seeds 1 000 900–
//!   1 000 911): learned in 10 of 12 runs against 6, the final policies' greedy episodes
//!   reached the goal in 78 of 120 against 31, sampled in 86 against 52. With the KL step
//!   damped as well (`damping=0.01`) it did worse (README, "The learning").
//! - **A KL trust region for the step** (`step=kl`, α = 0.05 nats per update, nac.md §5.3 (b)):
//!   the shaped rewards are small, so `α w` barely moved θ and `α w/‖w‖` moved it by amounts
//!   that meant different things in different directions; a bounded change of the policy per
//!   update is what makes a few dozen updates in 2,000 actions enough.
//! - **An exploration floor** (`floor`: 20 % of the choices uniform): without it the policy
//!   became deterministic in a state before the critic had seen the other actions there, and
//!   stayed so (a run walked FORWARD into a wall 99 times an experiment, every one vetoed, ψ ≈ 0,
//!   nothing left to learn from). Evaluation is greedy and does not see the floor.
//! - **λ = 0.2, γ = 0.95**: with the shaped reward most of the signal is one step away, and a
//!   bootstrapped critic estimates it with far less variance than λ = 0.9 (which did not learn).
//! - **β = 0.5**: half of the statistics kept after an update (with β = 0 and n ≈ 5(d+1)
//!   samples per update, 2,000 actions allow about a dozen updates, each from one policy's data
//!   alone); updates after half as many fresh samples as the critic has unknowns, forced at
//!   1.5 times as many.
//!
//! - **No online growth** (`grow`, off): the closed-loop runs' visited centres come from the
//!   lower stem only (the first 40 actions never reach the junction), so growing kernels where
//!   the robot goes later looked like the cure for a run that walked into the junction's wall.
//!   It is not: σ by the median heuristic (≈ 1.0 for these histograms) makes every kernel
//!   broad, every state has a kernel above e⁻¹, and `grow=24` added one kernel in 480
//!   closed-loop actions (tuning seed 900), the run identical to the plain one until then.
//!   Narrower kernels with growth (`sigma_scale=0.25,grow=24`) did worse in closed loop: seed
//!   900 `spent_all_time` (4 goals) where the plain preset learned after 9 experiments, 901
//!   learned after 9 where the plain one did after 5.
//!
//! - **Raw kernels at the visited σ** (`normalised`, `sigma_scale`: off and 1): on the 12
//!   tuning seeds in open loop, normalised kernels learned in 9 runs against the plain
//!   preset's 6, narrower ones (σ × 0.1, 0.25, 0.5, normalised or not) in 6–7; 12 seeds cannot
//!   tell 9 from 6 (Fisher's exact p ≈ 0.4), so the preset stays as measured in closed loop.
//!
//! - **No bound on θ** (`cap`, `damping`: off): the greedy policies are saturated (FORWARD at
//!   π ≈ 0.85 everywhere, ‖θ‖ 119–3,459 after training), because the KL step √(2α/wᵀF̂w)·w
//!   grows as F̂ vanishes along the actions a saturating softmax no longer takes. Bounding ‖θ‖
//!   (CNAC, `cap` = 2, 4, 20) stopped the learning (0 of 12 tuning seeds learned: a step tens of
//!   units long, rescaled onto the bound, replaces θ by its own direction); `cap=100` and
//!   damping the metric (F̂ + δI, `damping=0.01`) learned as the preset does (5 and 7 of 12
//!   against 6; 10 of 60 fresh greedy goals against 9), stronger damping less (2 and 0 of 12).
//! - **No IR features** (`sensors`: off): the IR readings as linear features learned in 5 of
//!   12 (9 with normalised kernels), the greedy episode after training 4 of 12 against 3.
//!
//! Every preset starts from θ = 0 and knows nothing of the maze.

use std::f64::consts::PI;

use super::agents::{BasisKind, NacConfig};
use super::nac::{NacParams, StepRule};

/// The thesis presets' number of kernels d (the thesis does not print its d).
pub const THESIS_KERNELS: usize = 20;

/// The thesis's σ = 0.75·√2 = 1.06 (§3.5).
pub const THESIS_SIGMA: f64 = 1.06;

/// The strongest kernel's activation below which `grow` adds a state as a centre, unless
/// `novelty` says otherwise: e^(−1), a state farther from every centre than the median spacing
/// of the visited centres (σ's median heuristic).
pub const DEFAULT_NOVELTY: f64 = 0.367_879_441_171_442_33;

/// The preset names, in order.
pub const PRESETS: [&str; 4] = ["1", "2", "3", "robust"];

/// The configuration of `NAME[:KEY=VALUE,…]`: a preset (`1`, `2`, `3`, `robust`) with
/// overrides, for sweeps: `lambda`, `gamma`, `alpha`, `epsilon_deg`, `beta`, `ridge`,
/// `min_samples` and `max_samples` (multiples of the critic's dimension), `step`
/// (`plain`|`normalised`|`unit`|`kl`, whose α is the KL bound), `basis` (`random`|`visited`|`principal`|`linear`), `d` (kernels, or principal components), `bias` (`0`|`1`: principal components only), `floor` (the exploration floor ε), `warmup` (actions before visited centres are placed), `grow` (kernels grown online up to this many, 0 off) `novelty` (the activation below which a state is new) and `sigma_scale` (a factor on the visited kernels' σ)
/// and `sigma` (random centres), `normalised` (`0`|`1`: kernels divided by their sum; not
/// with `grow`) and `sensors` (the state's last components beside the kernels, 3 = the IR
/// readings; not with `basis=linear`, which has them), `cap` (the bound on ‖θ‖, CNAC; 0 off), `damping` (δ of the KL step's metric F̂ + δI; 0 off) and `memory` (`0`|`1`: the last step's memory features beside the kernels, `super::memory`). `None` for an unknown name, key or value.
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
            "basis" => {
                c.basis = match v {
                    "linear" => BasisKind::Linear,
                    "visited" => BasisKind::Visited {
                        d: 12,
                        warmup_actions: 40,
                    },
                    "principal" => BasisKind::Principal {
                        k: 8,
                        warmup_actions: 40,
                        bias: true,
                    },
                    "random" => BasisKind::Random {
                        d: THESIS_KERNELS,
                        sigma: THESIS_SIGMA,
                    },
                    _ => return None,
                }
            }
            "step" => {
                c.nac.step = match v {
                    "plain" => StepRule::Plain,
                    "normalised" => StepRule::Normalised,
                    "unit" => StepRule::Unit,
                    "kl" => StepRule::Kl,
                    _ => return None,
                }
            }
            "floor" => c.floor = x.filter(|x| (0.0..1.0).contains(x))?,
            "grow" => {
                c.grow = x.filter(|x| *x >= 0.0 && x.fract() == 0.0)? as usize;
                if c.novelty == 0.0 {
                    c.novelty = DEFAULT_NOVELTY;
                }
            }
            "novelty" => c.novelty = x.filter(|x| *x > 0.0 && *x < 1.0)?,
            "sigma_scale" => c.sigma_scale = x.filter(|x| *x > 0.0)?,
            "damping" => c.nac.kl_damping = x.filter(|x| *x >= 0.0 && x.is_finite())?,
            "cap" => c.theta_cap = x.filter(|x| *x >= 0.0 && x.is_finite())?,
            "sensors" => {
                c.sensors = x.filter(|x| (0.0..=16.0).contains(x) && x.fract() == 0.0)? as usize
            }
            "normalised" => match v {
                "0" | "1" => c.normalised = v == "1",
                _ => return None,
            },
            "memory" => match v {
                "0" | "1" => c.memory = v == "1",
                _ => return None,
            },
            "bias" => match (&mut c.basis, v) {
                (BasisKind::Principal { bias, .. }, "0" | "1") => *bias = v == "1",
                _ => return None,
            },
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
                    (
                        BasisKind::Principal {
                            warmup_actions,
                            bias,
                            ..
                        },
                        "d",
                    ) => BasisKind::Principal {
                        k: n as usize,
                        warmup_actions,
                        bias,
                    },
                    (BasisKind::Principal { k, bias, .. }, "warmup") => BasisKind::Principal {
                        k,
                        warmup_actions: n as usize,
                        bias,
                    },
                    _ => return None,
                }
            }
            _ => return None,
        }
    }
    // A grown centre would change every normalised feature: the two do not go together.
    if c.normalised && c.grow > 0 {
        return None;
    }
    // The linear basis has the whole state already.
    if c.sensors > 0 && c.basis == BasisKind::Linear {
        return None;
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
        floor: 0.0,
        grow: 0,
        novelty: 0.0,
        sigma_scale: 1.0,
        normalised: false,
        sensors: 0,
        theta_cap: 0.0,
        memory: false,
    };
    Some(match name {
        "1" => thesis(0.2, 0.99, 0.1),
        "2" => thesis(0.1, 0.99, 0.2),
        "3" => thesis(0.1, 0.8, 0.3),
        "robust" => NacConfig {
            nac: NacParams {
                lambda: 0.2,
                gamma: 0.95,
                alpha: 0.05,
                epsilon_rad: 5.0 * PI / 180.0,
                beta: 0.5,
                ridge: 1e-4,
                min_samples_factor: 0.5,
                max_samples_factor: 1.5,
                step: StepRule::Kl,
                kl_damping: 0.0,
            },
            basis: BasisKind::Visited {
                d: 12,
                warmup_actions: 40,
            },
            floor: 0.2,
            grow: 0,
            novelty: 0.0,
            sigma_scale: 1.0,
            normalised: false,
            sensors: 0,
            theta_cap: 0.0,
            memory: true,
        },
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_presets_and_their_overrides_parse_and_bad_ones_are_refused() {
        for name in PRESETS {
            assert!(preset(name).is_some(), "{name}");
        }
        let robust = preset("robust").unwrap();
        assert_eq!(robust.nac.step, StepRule::Kl);
        assert!(robust.floor > 0.0);
        let thesis = preset("1").unwrap();
        assert_eq!((thesis.nac.lambda, thesis.nac.gamma), (0.2, 0.99));
        assert_eq!((thesis.nac.step, thesis.floor), (StepRule::Plain, 0.0));
        // The thesis's ε = π/180 (one degree), β = 0 (the reset), for all three.
        for name in ["1", "2", "3"] {
            let c = preset(name).unwrap();
            assert!(
                (c.nac.epsilon_rad - 1f64.to_radians()).abs() < 1e-15,
                "{name}"
            );
            assert_eq!(c.nac.beta, 0.0, "{name}");
        }
        let (t2, t3) = (preset("2").unwrap().nac, preset("3").unwrap().nac);
        assert_eq!((t2.lambda, t2.gamma, t2.alpha), (0.1, 0.99, 0.2));
        assert_eq!((t3.lambda, t3.gamma, t3.alpha), (0.1, 0.8, 0.3));
        assert_eq!(thesis.nac.alpha, 0.1);
        let c = preset("robust:basis=principal,d=6,bias=0,floor=0.1,step=unit,lambda=1").unwrap();
        assert_eq!(
            c.basis,
            BasisKind::Principal {
                k: 6,
                warmup_actions: 40,
                bias: false
            }
        );
        assert_eq!(
            (c.floor, c.nac.step, c.nac.lambda),
            (0.1, StepRule::Unit, 1.0)
        );
        assert_eq!(preset("2:basis=linear").unwrap().basis, BasisKind::Linear);
        assert_eq!(robust.sigma_scale, 1.0);
        assert_eq!(preset("robust:sigma_scale=0.25").unwrap().sigma_scale, 0.25);
        assert!(!robust.normalised);
        assert!(preset("robust:normalised=1").unwrap().normalised);
        for bad in [
            "4",
            "robust:floor=1",
            "robust:bias=0",
            "robust:basis=grid",
            "robust:step=huge",
            "robust:lambda=2",
            "robust:nonsense=1",
            "robust:alpha",
            "robust:sigma_scale=0",
            "robust:grow=-1",
            "robust:normalised=yes",
            "robust:normalised=1,grow=24",
        ] {
            assert!(preset(bad).is_none(), "{bad} is refused");
        }
    }
}

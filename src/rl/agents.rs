//! The learners that run on the environment: NAC (thesis §2.6 corrected), and the baselines
//! of the learning experiment on the same actions, rewards and episode rules — `random`
//! (uniform), `sarsa_lambda` (linear SARSA(λ) on the same state vector) and `oracle_q`
//! (tabular Q-learning on a grid of ground-truth poses: an upper bound that cheats, and says
//! so). All serialisable, so that a checkpoint holds the whole learner.

use serde::{Deserialize, Serialize};

use super::memory::MEMORY_LEN;
use super::nac::{Nac, NacParams, UpdateReason};
use super::policy::{ACTIONS, RbfBasis, SoftmaxPolicy, argmax, uniform_action};
use crate::robot::GroundTruth;

/// What an agent sees at a step: the state vector, its memory of the last step and, for the
/// oracle alone, ground truth.
#[derive(Debug, Clone, Copy)]
pub struct AgentObs<'a> {
    /// The state vector (R^(words+3)).
    pub state: &'a [f32],
    /// The memory features (`super::memory::Memory`; read only by learners configured with
    /// `memory=1`; empty or all zero at an episode's first step).
    pub memory: &'a [f32],
    /// Ground truth (simulation only); only [`OracleQ`] reads it.
    pub truth: Option<GroundTruth>,
}

/// One transition for learning.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// Before the action.
    pub obs: AgentObs<'a>,
    /// The action (0..4).
    pub action: usize,
    /// Its reward.
    pub reward: f64,
    /// After the action.
    pub next: AgentObs<'a>,
    /// The goal was reached or the workspace left (no bootstrap).
    pub terminated: bool,
    /// The episode was cut off (bootstrap, but the episode ends).
    pub truncated: bool,
}

/// How NAC's kernels are placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BasisKind {
    /// The thesis: `d` random unit vectors, σ fixed.
    Random {
        /// Kernels.
        d: usize,
        /// σ.
        sigma: f64,
    },
    /// Centres among the states of the first `warmup_actions` actions (farthest-point
    /// sampling), σ by the median heuristic; until then the policy is uniform (θ = 0) and the
    /// transitions are kept, then fed to the critic (nac.md §1.6 item 9).
    Visited {
        /// Kernels.
        d: usize,
        /// Actions before the centres are chosen.
        warmup_actions: usize,
    },
    /// No kernels: `f(x) = [1, x]`, the state itself (nac.md §2.4's structure with the
    /// identity for the kernels): nothing to place, so no warm-up, and every weight
    /// generalises over the whole maze.
    Linear,
    /// `f(x) = [1, z(x)]`, z the `k` whitened principal components of the states of the first
    /// `warmup_actions` actions (uniform policy until then, as for `Visited`): a linear policy
    /// on the directions in which the views differ most, with a critic of 5(k + 1) unknowns
    /// instead of the linear basis's 5·54.
    Principal {
        /// Components.
        k: usize,
        /// Actions before the projection is fitted.
        warmup_actions: usize,
        /// Whether the policy learns a bias per action (`false`: the bias weights stay 0,
        /// `SoftmaxPolicy::fixed_bias`; the critic's value basis keeps its constant).
        #[serde(default)]
        bias: bool,
    },
}

/// A NAC configuration: the critic's hyperparameters and the kernels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NacConfig {
    /// λ, γ, α, ε, β and the safeguards.
    pub nac: NacParams,
    /// The kernels.
    pub basis: BasisKind,
    /// The policy's exploration floor ε (`SoftmaxPolicy::floor`; 0: the plain softmax).
    #[serde(default)]
    pub floor: f64,
    /// Kernels grown online (0: off): a state whose strongest kernel is below `novelty`
    /// becomes a new centre, up to `grow` kernels in all; θ and the critic's statistics gain
    /// zero coordinates for it (see [`SoftmaxPolicy::add_centre`], [`Nac::insert_feature`]).
    /// Visited centres are chosen from the first actions' states, which in closed loop never
    /// reach the junction: its views then have no kernel, their features vanish and the policy
    /// there is the bias alone, the action that pays elsewhere (FORWARD into the wall).
    #[serde(default)]
    pub grow: usize,
    /// The strongest kernel's activation below which a state is new (with `grow`).
    #[serde(default)]
    pub novelty: f64,
    /// A factor on the visited kernels' σ (the median heuristic's): below 1, narrower kernels
    /// that tell nearer views apart.
    #[serde(default = "one")]
    pub sigma_scale: f64,
    /// Normalised kernels (`RbfBasis::normalised`): each state's kernel features divided by
    /// their sum. Not with `grow` (a new centre would change every other feature).
    #[serde(default)]
    pub normalised: bool,
    /// The state's last components given to the policy as they are, beside the kernels
    /// (`RbfBasis::sensors`; 3: the IR readings; 0: none).
    #[serde(default)]
    pub sensors: usize,
    /// The bound on ‖θ‖ (`SoftmaxPolicy::theta_cap`; 0: none).
    #[serde(default)]
    pub theta_cap: f64,
    /// The memory features (`super::memory`) beside the kernels (`RbfBasis::memory`): the last
    /// action, whether it failed, whether the view changed. Off: the memoryless policy.
    #[serde(default)]
    pub memory: bool,
}

fn one() -> f64 {
    1.0
}

/// A transition kept for later (the warm-up of [`BasisKind::Visited`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredTransition {
    state: Vec<f64>,
    action: usize,
    reward: f64,
    next: Vec<f64>,
    terminated: bool,
    ended: bool,
    /// The memory features before and after (empty without `NacConfig::memory`).
    #[serde(default)]
    memory: Vec<f64>,
    #[serde(default)]
    next_memory: Vec<f64>,
}

/// NAC with a softmax RBF policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NacAgent {
    config: NacConfig,
    /// The policy (`None` during the warm-up of visited centres: uniform).
    pub policy: Option<SoftmaxPolicy>,
    /// The critic.
    pub critic: Option<Nac>,
    warmup: Vec<StoredTransition>,
    /// Actor updates that converged / were forced.
    pub converged_updates: u32,
    /// Forced updates.
    pub forced_updates: u32,
    /// Kernels added online (`NacConfig::grow`).
    #[serde(default)]
    pub grown: u32,
}

fn to_f64(state: &[f32]) -> Vec<f64> {
    state.iter().map(|&v| f64::from(v)).collect()
}

impl NacAgent {
    /// A learner for states of `state_len`; `centres_rng` draws the random centres.
    pub fn new(
        config: NacConfig,
        state_len: usize,
        centres_rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Self {
        let mut agent = Self {
            config,
            policy: None,
            critic: None,
            warmup: Vec::new(),
            converged_updates: 0,
            forced_updates: 0,
            grown: 0,
        };
        match config.basis {
            BasisKind::Random { d, sigma } => agent.install(RbfBasis {
                normalised: config.normalised,
                ..RbfBasis::random(d, state_len, sigma, centres_rng)
            }),
            BasisKind::Linear => agent.install(RbfBasis::linear(state_len)),
            BasisKind::Visited { .. } | BasisKind::Principal { .. } => {}
        }
        agent
    }

    fn install(&mut self, basis: RbfBasis) {
        let mut policy = SoftmaxPolicy::new(RbfBasis {
            sensors: self.config.sensors,
            memory: if self.config.memory { MEMORY_LEN } else { 0 },
            ..basis
        });
        if let BasisKind::Principal { bias: false, .. } = self.config.basis {
            policy = policy.without_bias();
        }
        policy = policy.with_floor(self.config.floor);
        policy.theta_cap = self.config.theta_cap;
        let n = policy.basis.len();
        self.critic = Some(
            Nac::new(self.config.nac, n, policy.parameter_len())
                .with_action_blocks(super::policy::ACTIONS),
        );
        self.policy = Some(policy);
    }

    /// π(·|x, memory) (uniform during a warm-up; the memory is read with `memory=1` only).
    pub fn probabilities(&self, state: &[f32], memory: &[f32]) -> [f64; ACTIONS] {
        match &self.policy {
            Some(p) => p.probabilities(&p.basis.features_with(&to_f64(state), &to_f64(memory))),
            None => [1.0 / ACTIONS as f64; ACTIONS],
        }
    }

    /// The memory features as this agent keeps them (none without `NacConfig::memory`).
    fn memory_of(&self, memory: &[f32]) -> Vec<f64> {
        if self.config.memory {
            to_f64(memory)
        } else {
            Vec::new()
        }
    }

    /// Adds `x` as a kernel centre where no kernel covers it (see `NacConfig::grow`).
    fn grow_at(&mut self, x: &[f64]) {
        let (grow, novelty) = (self.config.grow, self.config.novelty);
        let (Some(policy), Some(critic)) = (self.policy.as_mut(), self.critic.as_mut()) else {
            return;
        };
        if grow == 0 || policy.basis.centres.len() >= grow || policy.basis.centres.is_empty() {
            return;
        }
        let strongest = policy
            .basis
            .kernels(x)
            .fold(0.0f64, |m, g| if g > m { g } else { m });
        if strongest < novelty {
            policy.add_centre(x.to_vec());
            critic.insert_feature();
            self.grown += 1;
        }
    }

    fn feed(&mut self, t: &StoredTransition) -> Option<UpdateReason> {
        self.grow_at(&t.state);
        if !t.terminated {
            self.grow_at(&t.next);
        }
        let (policy, critic) = (self.policy.as_mut()?, self.critic.as_mut()?);
        let f = policy.basis.features_with(&t.state, &t.memory);
        let psi = policy.score(&f, t.action);
        let next = (!t.terminated).then(|| policy.basis.features_with(&t.next, &t.next_memory));
        critic.observe(&f, &psi, t.reward, next.as_ref());
        let update = critic.actor_step();
        if t.ended {
            critic.end_episode();
        }
        let (step, reason) = update?;
        policy.add(&step);
        match reason {
            UpdateReason::Converged => self.converged_updates += 1,
            UpdateReason::Forced => self.forced_updates += 1,
        }
        Some(reason)
    }

    fn learn(&mut self, t: StoredTransition) -> Option<UpdateReason> {
        if self.policy.is_some() {
            return self.feed(&t);
        }
        let warmup_actions = match self.config.basis {
            BasisKind::Visited { warmup_actions, .. }
            | BasisKind::Principal { warmup_actions, .. } => warmup_actions,
            _ => return None,
        };
        self.warmup.push(t);
        if self.warmup.len() < warmup_actions {
            return None;
        }
        let mut states: Vec<Vec<f64>> = Vec::new();
        for s in &self.warmup {
            states.push(s.state.clone());
            if !s.terminated {
                states.push(s.next.clone());
            }
        }
        self.install(match self.config.basis {
            BasisKind::Principal { k, .. } => RbfBasis::principal(&states, k),
            BasisKind::Visited { d, .. } => {
                let mut basis = RbfBasis::from_visited(&states, d);
                basis.sigma *= self.config.sigma_scale;
                basis.normalised = self.config.normalised;
                basis
            }
            _ => return None,
        });
        // The warm-up ran the uniform policy, which θ = 0 is: its transitions are on-policy.
        let kept = std::mem::take(&mut self.warmup);
        let mut last = None;
        let (policy, critic) = (self.policy.as_ref()?, self.critic.as_mut()?);
        for s in &kept {
            let f = policy.basis.features_with(&s.state, &s.memory);
            let psi = policy.score(&f, s.action);
            let next = (!s.terminated).then(|| policy.basis.features_with(&s.next, &s.next_memory));
            critic.observe(&f, &psi, s.reward, next.as_ref());
            if s.ended {
                critic.end_episode();
            }
        }
        if let Some((step, reason)) = critic.actor_step() {
            if let Some(p) = self.policy.as_mut() {
                p.add(&step);
            }
            last = Some(reason);
        }
        last
    }
}

/// Linear SARSA(λ) on `[1, x]` with ε-greedy exploration and replacing traces: does NAC beat
/// plain TD on the same features?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SarsaLambda {
    /// Weights, action-major (ACTIONS × (1 + state length)).
    pub weights: Vec<f64>,
    trace: Vec<f64>,
    /// Step size, divided by ‖[1, x]‖² (default 0.2).
    pub alpha: f64,
    /// γ (default 0.95).
    pub gamma: f64,
    /// λ (default 0.9).
    pub lambda: f64,
    /// ε of ε-greedy (default 0.1).
    pub epsilon: f64,
    /// The action chosen for the next state (SARSA's a′), drawn when it was seen.
    next_action: Option<usize>,
    /// Whether the memory features (`super::memory`) follow the state in the input:
    /// `[1, x, m]` instead of `[1, x]`.
    #[serde(default)]
    pub memory: bool,
}

impl SarsaLambda {
    /// Zero weights for states of `state_len`.
    pub fn new(state_len: usize) -> Self {
        let n = ACTIONS * (state_len + 1);
        Self {
            weights: vec![0.0; n],
            trace: vec![0.0; n],
            alpha: 0.2,
            gamma: 0.95,
            lambda: 0.9,
            epsilon: 0.1,
            next_action: None,
            memory: false,
        }
    }

    /// Zero weights for states of `state_len` followed by the memory features: `[1, x, m]`.
    pub fn with_memory(state_len: usize) -> Self {
        Self {
            memory: true,
            ..Self::new(state_len + MEMORY_LEN)
        }
    }

    /// The input the weights apply to after the bias: the state, and the memory (padded to
    /// `MEMORY_LEN` with zeros) if configured.
    fn input(&self, state: &[f32], memory: &[f32]) -> Vec<f32> {
        let mut x = state.to_vec();
        if self.memory {
            x.extend((0..MEMORY_LEN).map(|i| memory.get(i).copied().unwrap_or(0.0)));
        }
        x
    }

    fn q(&self, state: &[f32]) -> [f64; ACTIONS] {
        let n = state.len() + 1;
        let mut q = [0.0; ACTIONS];
        for (k, qk) in q.iter_mut().enumerate() {
            let w = &self.weights[k * n..(k + 1) * n];
            *qk = w[0]
                + state
                    .iter()
                    .zip(&w[1..])
                    .map(|(x, w)| f64::from(*x) * w)
                    .sum::<f64>();
        }
        q
    }

    fn epsilon_greedy(&self, state: &[f32], u1: f64, u2: f64) -> usize {
        if u1 < self.epsilon {
            uniform_action(u2)
        } else {
            argmax(&self.q(state))
        }
    }
}

/// Tabular Q-learning on (0.3 m cell, heading quadrant) from GROUND TRUTH: the oracle upper
/// bound of the learning experiment. It cheats by design and is labelled so in every output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OracleQ {
    /// Q, keyed by the cell index and the action (BTreeMap: a deterministic order; stored as
    /// a list of `[key, values]` pairs, since JSON keys must be strings).
    #[serde(with = "cell_table")]
    pub q: std::collections::BTreeMap<(i32, i32, u8), [f64; ACTIONS]>,
    /// Step size (default 0.5).
    pub alpha: f64,
    /// γ (default 0.95).
    pub gamma: f64,
    /// ε of ε-greedy (default 0.1).
    pub epsilon: f64,
    /// Cell size (metres; default 0.3, one FORWARD).
    pub cell_m: f64,
}

/// (De)serialises the oracle's table as a list of pairs (JSON object keys must be strings).
mod cell_table {
    use std::collections::BTreeMap;

    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::ACTIONS;

    type Table = BTreeMap<(i32, i32, u8), [f64; ACTIONS]>;

    pub fn serialize<S: Serializer>(table: &Table, s: S) -> Result<S::Ok, S::Error> {
        table.iter().collect::<Vec<_>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Table, D::Error> {
        Ok(Vec::<((i32, i32, u8), [f64; ACTIONS])>::deserialize(d)?
            .into_iter()
            .collect())
    }
}

impl Default for OracleQ {
    fn default() -> Self {
        Self {
            q: Default::default(),
            alpha: 0.5,
            gamma: 0.95,
            epsilon: 0.1,
            cell_m: 0.3,
        }
    }
}

impl OracleQ {
    fn key(&self, truth: Option<GroundTruth>) -> (i32, i32, u8) {
        let Some(t) = truth else {
            return (i32::MIN, i32::MIN, 0);
        };
        let q = ((t.yaw_rad + std::f64::consts::FRAC_PI_4).rem_euclid(std::f64::consts::TAU)
            / std::f64::consts::FRAC_PI_2) as u8;
        (
            (t.x_m / self.cell_m).floor() as i32,
            (t.y_m / self.cell_m).floor() as i32,
            q % 4,
        )
    }

    fn values(&self, truth: Option<GroundTruth>) -> [f64; ACTIONS] {
        self.q
            .get(&self.key(truth))
            .copied()
            .unwrap_or([0.0; ACTIONS])
    }
}

/// Any learner of the experiment, as one serialisable value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Learner {
    /// The Natural Actor-Critic (boxed: its statistics are large beside the baselines).
    Nac(Box<NacAgent>),
    /// Uniformly random actions.
    Random,
    /// Linear SARSA(λ).
    SarsaLambda(SarsaLambda),
    /// Tabular Q-learning on ground truth (an oracle).
    OracleQ(OracleQ),
}

impl Learner {
    /// The action for `obs`, exploring; `u1`, `u2` are uniform draws in [0, 1) from the run's
    /// policy stream (two per action whatever the learner, so streams never shift).
    pub fn act(&mut self, obs: AgentObs<'_>, u1: f64, u2: f64) -> usize {
        match self {
            Learner::Nac(agent) => match &agent.policy {
                Some(p) => p.sample_with(
                    &p.basis
                        .features_with(&to_f64(obs.state), &agent.memory_of(obs.memory)),
                    u1,
                ),
                None => uniform_action(u1),
            },
            Learner::Random => uniform_action(u1),
            Learner::SarsaLambda(s) => match s.next_action.take() {
                Some(a) => a,
                None => s.epsilon_greedy(&s.input(obs.state, obs.memory), u1, u2),
            },
            Learner::OracleQ(o) => {
                if u1 < o.epsilon {
                    uniform_action(u2)
                } else {
                    argmax(&o.values(obs.truth))
                }
            }
        }
    }

    /// π(·|state, memory) of a learner with a policy (NAC, uniform during its warm-up;
    /// `random`); `None` for the value-based baselines, whose greedy action is an argmax of
    /// values.
    pub fn probabilities(&self, state: &[f32], memory: &[f32]) -> Option<[f64; ACTIONS]> {
        match self {
            Learner::Nac(agent) => Some(agent.probabilities(state, memory)),
            Learner::Random => Some([1.0 / ACTIONS as f64; ACTIONS]),
            Learner::SarsaLambda(_) | Learner::OracleQ(_) => None,
        }
    }

    /// The greedy action (evaluation).
    pub fn greedy(&self, obs: AgentObs<'_>) -> usize {
        match self {
            Learner::Nac(agent) => argmax(&agent.probabilities(obs.state, obs.memory)),
            Learner::Random => 0,
            Learner::SarsaLambda(s) => argmax(&s.q(&s.input(obs.state, obs.memory))),
            Learner::OracleQ(o) => argmax(&o.values(obs.truth)),
        }
    }

    /// Whether this learner reads ground truth (only the oracle baseline). Callers hand ground
    /// truth to a learner only when this says so, so no camera learner can ever see it.
    pub fn reads_ground_truth(&self) -> bool {
        matches!(self, Learner::OracleQ(_))
    }

    /// Ground truth as this learner may see it: the oracle's, `None` for every other learner.
    pub fn visible_truth(&self, truth: Option<GroundTruth>) -> Option<GroundTruth> {
        truth.filter(|_| self.reads_ground_truth())
    }

    /// Whether the greedy action is meaningful (not for `random`, which is evaluated as it
    /// runs: uniformly).
    pub fn has_greedy(&self) -> bool {
        !matches!(self, Learner::Random)
    }

    /// Learns from a transition; `u1`, `u2` are the draws for SARSA's next action. Returns
    /// whether NAC's actor moved.
    pub fn learn(&mut self, t: Transition<'_>, u1: f64, u2: f64) -> Option<UpdateReason> {
        let ended = t.terminated || t.truncated;
        match self {
            Learner::Nac(agent) => {
                let (memory, next_memory) = (
                    agent.memory_of(t.obs.memory),
                    agent.memory_of(t.next.memory),
                );
                agent.learn(StoredTransition {
                    state: to_f64(t.obs.state),
                    action: t.action,
                    reward: t.reward,
                    next: to_f64(t.next.state),
                    terminated: t.terminated,
                    ended,
                    memory,
                    next_memory,
                })
            }
            Learner::Random => None,
            Learner::SarsaLambda(s) => {
                let (x, x_next) = (
                    s.input(t.obs.state, t.obs.memory),
                    s.input(t.next.state, t.next.memory),
                );
                let n = x.len() + 1;
                let q = s.q(&x)[t.action];
                let (target, next_a) = if t.terminated {
                    (t.reward, None)
                } else {
                    let a2 = s.epsilon_greedy(&x_next, u1, u2);
                    (t.reward + s.gamma * s.q(&x_next)[a2], Some(a2))
                };
                let delta = target - q;
                let norm2 = 1.0 + x.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>();
                let decay = s.gamma * s.lambda;
                s.trace.iter_mut().for_each(|e| *e *= decay);
                let block = t.action * n;
                s.trace[block] = 1.0;
                for (i, v) in x.iter().enumerate() {
                    s.trace[block + 1 + i] = f64::from(*v);
                }
                let step = s.alpha / norm2 * delta;
                for (w, e) in s.weights.iter_mut().zip(&s.trace) {
                    *w += step * e;
                }
                if ended {
                    s.trace.iter_mut().for_each(|e| *e = 0.0);
                    s.next_action = None;
                } else {
                    s.next_action = next_a;
                }
                None
            }
            Learner::OracleQ(o) => {
                let key = o.key(t.obs.truth);
                let next_max = if t.terminated {
                    0.0
                } else {
                    o.values(t.next.truth)
                        .iter()
                        .copied()
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                let (alpha, gamma) = (o.alpha, o.gamma);
                let entry = o.q.entry(key).or_insert([0.0; ACTIONS]);
                entry[t.action] += alpha * (t.reward + gamma * next_max - entry[t.action]);
                None
            }
        }
    }

    /// The NAC policy, if this is NAC and its kernels are placed.
    pub fn policy(&self) -> Option<&SoftmaxPolicy> {
        match self {
            Learner::Nac(agent) => agent.policy.as_ref(),
            _ => None,
        }
    }

    /// Actor updates (NAC) so far.
    pub fn updates(&self) -> u32 {
        match self {
            Learner::Nac(agent) => agent.critic.as_ref().map_or(0, |c| c.updates),
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_oracle_is_handed_ground_truth() {
        let truth = Some(GroundTruth {
            x_m: 1.0,
            y_m: 0.5,
            yaw_rad: 0.3,
            in_contact: false,
            contact_onsets: 0,
        });
        assert!(
            Learner::OracleQ(OracleQ::default())
                .visible_truth(truth)
                .is_some()
        );
        assert!(Learner::Random.visible_truth(truth).is_none());
        assert!(
            Learner::SarsaLambda(SarsaLambda::new(4))
                .visible_truth(truth)
                .is_none()
        );
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        let nac = NacAgent::new(crate::rl::preset("1").unwrap(), 4, &mut rng);
        assert!(Learner::Nac(Box::new(nac)).visible_truth(truth).is_none());
    }

    #[test]
    fn a_learned_oracle_survives_a_checkpoint() {
        let mut oracle = OracleQ::default();
        oracle.q.insert((-4, 0, 0), [0.5, -0.25, 0.0, 1.0]);
        oracle.q.insert((3, 2, 1), [0.0, 0.0, -1.0, 0.125]);
        let learner = Learner::OracleQ(oracle);
        let json = serde_json::to_string(&learner).expect("the oracle serialises to JSON");
        let back: Learner = serde_json::from_str(&json).expect("and back");
        assert_eq!(back, learner);
    }
}

//! The Natural Actor-Critic with LSTD-Q(λ), as Peters & Schaal publish it (Neurocomputing 71,
//! 2008, Table 1), with the safeguards of `../shared/reference/nac.md` §5; thesis §2.6,
//! Table 2.3.
//!
//! ```text
//!   4.1  φ̃_t = [φ(x_{t+1}); 0]   φ̂_t = [φ(x_t); ∇θ log π(u_t|x_t)]     (terminal: φ̃_t = 0)
//!   4.2  z ← γλ z + φ̂_t;   A ← A + z (φ̂_t − γ φ̃_t)ᵀ;   b ← b + z r_t
//!   4.3  [v; w] = (A + ρ s I)⁻¹ b     (v FIRST, as in φ̂; an LU solve, never an inverse)
//!   5    if angle(w, w_prev) ≤ ε (and n ≥ n_min), or n ≥ n_max:
//!   5.1      θ ← θ + α w            (or α w / max(1, ‖w‖): StepRule::Normalised)
//!   5.2      A ← βA, b ← βb, z ← βz (β = 0: the thesis's "reset A, b, z to 0")
//! ```
//!
//! Departures from the thesis's transcription, each for a reason nac.md gives: the solution is
//! read v first, w second (the thesis prints `[w, v]`, which would step along the value
//! weights); the trace decays by γλ, so λ = 1 is Monte Carlo (the paper prints λz; with
//! γ = 0.99 the difference is small); the solve is ridge-regularised by ρ times the mean
//! |diag A| (the softmax's A is singular along a policy-neutral direction); no solve before
//! `n_min` fresh samples; `w_prev` is cleared after each update so the angle test compares two
//! estimates of the same policy; a non-finite solution is discarded.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How the actor moves θ along the natural gradient w.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepRule {
    /// θ ← θ + α w (Table 1, 5.1; the thesis's presets).
    Plain,
    /// θ ← θ + α w / max(1, ‖w‖): LSTD is linear in r and scales w with 1/(1 − γ); this bounds
    /// the step whatever the reward's scale (nac.md §5.3 (a)).
    Normalised,
    /// θ ← θ + α w / ‖w‖: a step of length α along the natural gradient's direction whatever its
    /// size (the small shaped rewards give small w, which `Normalised` would leave small).
    Unit,
    /// θ ← θ + √(2α / wᵀF̂w) w: a trust region of α in KL divergence between the policy before
    /// and after the step (to second order), F̂ the mean ψψᵀ over the critic's samples
    /// (forgotten with β as A is): nac.md §5.3 (b). The step is the same policy change whatever
    /// the features' or the reward's scale.
    Kl,
}

/// NAC's hyperparameters (Table 2.3's λ, γ, α, ε plus the safeguards).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NacParams {
    /// λ: the eligibility trace's decay, applied as γλ (doc alias: lambda).
    pub lambda: f64,
    /// γ: the discount (doc alias: gamma).
    pub gamma: f64,
    /// α: the actor's learning rate (doc alias: alpha).
    pub alpha: f64,
    /// ε: the largest angle between successive w that counts as converged (radians; thesis:
    /// π/180) (doc alias: epsilon).
    #[doc(alias = "epsilon")]
    pub epsilon_rad: f64,
    /// β: the forgetting factor after an update (0: reset, the thesis) (doc alias: beta).
    pub beta: f64,
    /// ρ: the ridge, relative to the mean |diag A| (default 1e-6).
    pub ridge: f64,
    /// No solve before this many samples since the last update, as a multiple of the critic's
    /// dimension (default 1: at least as many samples as unknowns).
    pub min_samples_factor: f64,
    /// Force an update after this many samples since the last one, as a multiple of the critic's
    /// dimension, so the actor cannot stall when w never settles (default 5).
    pub max_samples_factor: f64,
    /// The actor's step rule.
    pub step: StepRule,
    /// δ, a damping of the KL step's metric: `wᵀ(F̂ + δ I)w` in place of `wᵀF̂w`, so a step
    /// moves θ by at most √(2α/δ) however flat the policy is along w (0: none, the published
    /// rule). Without it a saturated softmax, whose F̂ vanishes along the actions it no longer
    /// takes, lets a step of a few hundredths of a nat move θ by tens (measured: ‖θ‖ in the
    /// thousands after 50 updates), which saturates it further.
    #[serde(default)]
    pub kl_damping: f64,
}

impl NacParams {
    /// A thesis configuration (λ, γ, α, ε) with the plain step and the reset (β = 0).
    pub fn thesis(lambda: f64, gamma: f64, alpha: f64) -> Self {
        Self {
            lambda,
            gamma,
            alpha,
            epsilon_rad: std::f64::consts::PI / 180.0,
            beta: 0.0,
            ridge: 1e-6,
            min_samples_factor: 1.0,
            max_samples_factor: 5.0,
            step: StepRule::Plain,
            kl_damping: 0.0,
        }
    }
}

/// Why the critic updated the actor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpdateReason {
    /// Successive w agreed within ε.
    Converged,
    /// `max_samples` passed without agreement.
    Forced,
}

/// The critic's sufficient statistics and the actor's bookkeeping: everything NAC carries from
/// one step to the next (serialisable, for checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nac {
    /// The hyperparameters.
    pub params: NacParams,
    /// Length of φ(x), the value basis.
    pub value_len: usize,
    /// Length of ψ, the compatible features (θ's length).
    pub advantage_len: usize,
    /// A (n × n, n = value_len + advantage_len), row-major.
    pub a: Vec<f64>,
    /// b (n).
    pub b: Vec<f64>,
    /// z (n).
    pub z: Vec<f64>,
    /// The last w since the last update (`None` right after one).
    pub w_prev: Option<Vec<f64>>,
    /// Samples since the last update.
    pub samples: usize,
    /// Actor updates so far.
    pub updates: u32,
    /// Samples in all.
    pub total_samples: u64,
    /// When ψ is a softmax score of this many action blocks (0: not), w is centred across the
    /// blocks before the angle test and the step: adding one vector to every action's weights
    /// leaves a softmax unchanged, so that part of w (the Fisher matrix's null space, which the
    /// ridge solve leaves at an arbitrary size) moves nothing but θ's norm (nac.md §5.4, item 4:
    /// the projected w).
    #[serde(default)]
    pub action_blocks: usize,
    /// Σ ψψᵀ over the samples (advantage_len², row-major), forgotten with β: F̂'s numerator for
    /// [`StepRule::Kl`] (empty for the other rules).
    #[serde(default)]
    pub fisher: Vec<f64>,
    /// F̂'s denominator: the samples' count, forgotten with β.
    #[serde(default)]
    pub fisher_weight: f64,
}

impl Nac {
    /// Empty statistics for a critic of `value_len` + `advantage_len` unknowns.
    pub fn new(params: NacParams, value_len: usize, advantage_len: usize) -> Self {
        let n = value_len + advantage_len;
        Self {
            params,
            value_len,
            advantage_len,
            a: vec![0.0; n * n],
            b: vec![0.0; n],
            z: vec![0.0; n],
            w_prev: None,
            samples: 0,
            updates: 0,
            total_samples: 0,
            action_blocks: 0,
            fisher: if params.step == StepRule::Kl {
                vec![0.0; advantage_len * advantage_len]
            } else {
                Vec::new()
            },
            fisher_weight: 0.0,
        }
    }

    /// wᵀF̂w, F̂ the mean ψψᵀ over the samples; `None` without samples or statistics.
    pub fn fisher_quadratic(&self, w: &DVector<f64>) -> Option<f64> {
        let m = self.advantage_len;
        if self.fisher.len() != m * m || self.fisher_weight <= 0.0 || w.len() != m {
            return None;
        }
        let mut q = 0.0;
        for i in 0..m {
            let row = &self.fisher[i * m..(i + 1) * m];
            q += w[i] * row.iter().zip(w.iter()).map(|(f, wj)| f * wj).sum::<f64>();
        }
        Some(q / self.fisher_weight)
    }

    /// The same statistics for a softmax score over `blocks` actions (see `action_blocks`).
    pub fn with_action_blocks(mut self, blocks: usize) -> Self {
        self.action_blocks = blocks;
        self
    }

    /// w without its component along the softmax's null space (each feature's mean over the
    /// action blocks removed).
    pub fn project(&self, mut w: DVector<f64>) -> DVector<f64> {
        let k = self.action_blocks;
        if k > 1 && w.len().is_multiple_of(k) {
            let n = w.len() / k;
            for i in 0..n {
                let mean = (0..k).map(|j| w[j * n + i]).sum::<f64>() / k as f64;
                for j in 0..k {
                    w[j * n + i] -= mean;
                }
            }
        }
        w
    }

    /// Makes room for a new last feature of φ (the value basis) and of each of the
    /// `action_blocks` blocks of ψ (a kernel added to a softmax policy): every statistic gains
    /// zero rows and columns there, which is what it would hold had the feature been 0 in every
    /// sample so far. Panics unless ψ is `action_blocks` blocks of φ's length.
    pub fn insert_feature(&mut self) {
        let (n, k) = (self.value_len, self.action_blocks.max(1));
        assert_eq!(self.advantage_len, k * n, "ψ is {k} blocks of φ's length");
        // Old coordinate → new: the value block then each action block gains one at its end.
        let map = |i: usize| if i < n { i } else { i + 1 + (i - n) / n };
        let amap = |i: usize| i + i / n;
        let (old, new) = (self.dim(), self.dim() + 1 + k);
        let mut a = vec![0.0; new * new];
        for i in 0..old {
            for j in 0..old {
                a[map(i) * new + map(j)] = self.a[i * old + j];
            }
        }
        let grow = |v: &[f64], m: &dyn Fn(usize) -> usize, len: usize| {
            let mut out = vec![0.0; len];
            for (i, x) in v.iter().enumerate() {
                out[m(i)] = *x;
            }
            out
        };
        self.a = a;
        self.b = grow(&self.b, &map, new);
        self.z = grow(&self.z, &map, new);
        let m_new = k * (n + 1);
        self.w_prev = self.w_prev.as_ref().map(|w| grow(w, &amap, m_new));
        if !self.fisher.is_empty() {
            let m = self.advantage_len;
            let mut f = vec![0.0; m_new * m_new];
            for i in 0..m {
                for j in 0..m {
                    f[amap(i) * m_new + amap(j)] = self.fisher[i * m + j];
                }
            }
            self.fisher = f;
        }
        self.value_len = n + 1;
        self.advantage_len = m_new;
    }

    /// The critic's dimension n.
    pub fn dim(&self) -> usize {
        self.value_len + self.advantage_len
    }

    /// The samples needed before a solve.
    pub fn min_samples(&self) -> usize {
        (self.params.min_samples_factor * self.dim() as f64).ceil() as usize
    }

    /// The samples after which an update is forced.
    pub fn max_samples(&self) -> usize {
        (self.params.max_samples_factor * self.dim() as f64).ceil() as usize
    }

    /// Steps 4.1–4.2 for one transition (x_t, u_t, r_t, x_{t+1}): `phi` = φ(x_t), `psi` =
    /// ∇θ log π(u_t|x_t), `next_phi` = φ(x_{t+1}), `None` at a true terminal state (the goal,
    /// leaving the workspace), where φ̃ = 0. A time-limit cut-off still passes φ(x_{t+1}) (it
    /// bootstraps) and then calls [`end_episode`](Self::end_episode).
    pub fn observe(
        &mut self,
        phi: &DVector<f64>,
        psi: &DVector<f64>,
        reward: f64,
        next_phi: Option<&DVector<f64>>,
    ) {
        assert_eq!(
            phi.len(),
            self.value_len,
            "φ(x) has the value basis's length"
        );
        assert_eq!(psi.len(), self.advantage_len, "ψ has θ's length");
        let n = self.dim();
        let (gamma, lambda) = (self.params.gamma, self.params.lambda);
        // φ̂_t = [φ(x_t); ψ];  d = φ̂_t − γ φ̃_t.
        let hat: Vec<f64> = phi.iter().chain(psi.iter()).copied().collect();
        let mut d = hat.clone();
        if let Some(next) = next_phi {
            for (di, ni) in d.iter_mut().zip(next.iter()) {
                *di -= gamma * ni;
            }
        }
        // 4.2: z ← γλ z + φ̂;  A ← A + z dᵀ;  b ← b + z r.
        for (zi, hi) in self.z.iter_mut().zip(&hat) {
            *zi = gamma * lambda * *zi + hi;
        }
        for i in 0..n {
            let zi = self.z[i];
            if zi != 0.0 {
                let row = &mut self.a[i * n..(i + 1) * n];
                for (aij, dj) in row.iter_mut().zip(&d) {
                    *aij += zi * dj;
                }
            }
            self.b[i] += zi * reward;
        }
        let m = self.advantage_len;
        if self.fisher.len() == m * m {
            for (i, pi) in psi.iter().enumerate() {
                if *pi != 0.0 {
                    let row = &mut self.fisher[i * m..(i + 1) * m];
                    for (fij, pj) in row.iter_mut().zip(psi.iter()) {
                        *fij += pi * pj;
                    }
                }
            }
            self.fisher_weight += 1.0;
        }
        self.samples += 1;
        self.total_samples += 1;
    }

    /// The episode ended (terminal or cut off): the trace restarts.
    pub fn end_episode(&mut self) {
        self.z.iter_mut().for_each(|z| *z = 0.0);
    }

    /// Step 4.3: `[v; w]` from `(A + ρ s I) x = b` with s = mean |diag A|, by LU; `None` if
    /// singular or not finite.
    pub fn solve(&self) -> Option<(DVector<f64>, DVector<f64>)> {
        let n = self.dim();
        let mut m = DMatrix::from_row_slice(n, n, &self.a);
        let s = (0..n).map(|i| m[(i, i)].abs()).sum::<f64>() / n as f64;
        let ridge = (self.params.ridge * s).max(1e-12);
        for i in 0..n {
            m[(i, i)] += ridge;
        }
        let x = m.lu().solve(&DVector::from_column_slice(&self.b))?;
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        // v first (the positions of φ(x) in φ̂), w second (the positions of ψ).
        let v = x.rows(0, self.value_len).into_owned();
        let w = x.rows(self.value_len, self.advantage_len).into_owned();
        Some((v, w))
    }

    /// Step 5: after a sample, whether to move the actor; returns the step for θ and why, and
    /// forgets (5.2). Call once per [`observe`](Self::observe).
    pub fn actor_step(&mut self) -> Option<(DVector<f64>, UpdateReason)> {
        if self.samples < self.min_samples() {
            return None;
        }
        let (_, w) = self.solve()?;
        let w = self.project(w);
        let forced = self.samples >= self.max_samples();
        let converged = match &self.w_prev {
            Some(prev) => angle_within(
                &w,
                &DVector::from_column_slice(prev),
                self.params.epsilon_rad,
            ),
            None => false,
        };
        if !(converged || forced) {
            self.w_prev = Some(w.iter().copied().collect());
            return None;
        }
        let step = match self.params.step {
            StepRule::Plain => w * self.params.alpha,
            StepRule::Normalised => {
                let norm = w.norm();
                w * (self.params.alpha / norm.max(1.0))
            }
            StepRule::Unit => {
                let norm = w.norm();
                if norm <= 1e-12 {
                    return None;
                }
                w * (self.params.alpha / norm)
            }
            StepRule::Kl => {
                let q = self.fisher_quadratic(&w)? + self.params.kl_damping * w.norm_squared();
                if q <= 1e-18 || !q.is_finite() {
                    return None;
                }
                let scale = (2.0 * self.params.alpha / q).sqrt();
                w * scale
            }
        };
        let beta = self.params.beta;
        self.fisher.iter_mut().for_each(|v| *v *= beta);
        self.fisher_weight *= beta;
        self.a.iter_mut().for_each(|v| *v *= beta);
        self.b.iter_mut().for_each(|v| *v *= beta);
        self.z.iter_mut().for_each(|v| *v *= beta);
        self.samples = 0;
        self.w_prev = None;
        self.updates += 1;
        let reason = if converged {
            UpdateReason::Converged
        } else {
            UpdateReason::Forced
        };
        Some((step, reason))
    }
}

/// Whether the angle between two vectors is at most `eps` (a zero vector agrees with nothing).
pub fn angle_within(a: &DVector<f64>, b: &DVector<f64>, eps: f64) -> bool {
    let (na, nb) = (a.norm(), b.norm());
    if na <= 0.0 || nb <= 0.0 || !na.is_finite() || !nb.is_finite() {
        return false;
    }
    a.dot(b) / (na * nb) >= eps.cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_test_passes_identical_and_fails_orthogonal_and_zero() {
        let a = DVector::from_vec(vec![1.0, 2.0, 3.0]);
        assert!(angle_within(&a, &a.clone(), 1e-3));
        let b = DVector::from_vec(vec![-2.0, 1.0, 0.0]);
        assert!(!angle_within(&a, &b, 1e-3));
        assert!(!angle_within(&DVector::zeros(3), &a, 1.0));
    }

    #[test]
    fn statistics_after_two_transitions_are_the_hand_computed_ones() {
        let mut p = NacParams::thesis(0.5, 0.9, 0.1);
        p.min_samples_factor = 100.0;
        let mut nac = Nac::new(p, 1, 1);
        let (phi0, psi0) = (DVector::from_vec(vec![1.0]), DVector::from_vec(vec![0.5]));
        let (phi1, psi1) = (DVector::from_vec(vec![2.0]), DVector::from_vec(vec![-1.0]));
        nac.observe(&phi0, &psi0, 1.0, Some(&phi1));
        // z = [1, .5]; d = [1 − .9·2, .5] = [−.8, .5]
        assert_eq!(nac.z, vec![1.0, 0.5]);
        let a1 = [-0.8, 0.5, -0.4, 0.25];
        for (x, y) in nac.a.iter().zip(a1) {
            assert!((x - y).abs() < 1e-12);
        }
        nac.observe(&phi1, &psi1, 2.0, None);
        // z = .45·[1, .5] + [2, −1] = [2.45, −.775]; d = [2, −1]
        let z = [2.45, -0.775];
        for (x, y) in nac.z.iter().zip(z) {
            assert!((x - y).abs() < 1e-12);
        }
        let a2 = [-0.8 + 4.9, 0.5 - 2.45, -0.4 - 1.55, 0.25 + 0.775];
        for (x, y) in nac.a.iter().zip(a2) {
            assert!((x - y).abs() < 1e-12, "{:?}", nac.a);
        }
        let b = [1.0 + 4.9, 0.5 - 1.55];
        for (x, y) in nac.b.iter().zip(b) {
            assert!((x - y).abs() < 1e-12);
        }
        nac.end_episode();
        assert_eq!(nac.z, vec![0.0, 0.0]);
    }

    #[test]
    fn forgetting_multiplies_the_statistics_by_beta() {
        let mut p = NacParams::thesis(0.0, 0.9, 1.0);
        p.beta = 0.5;
        p.min_samples_factor = 0.5;
        p.max_samples_factor = 0.5;
        let mut nac = Nac::new(p, 1, 1);
        nac.observe(
            &DVector::from_vec(vec![1.0]),
            &DVector::from_vec(vec![1.0]),
            1.0,
            None,
        );
        let (a, b, z) = (nac.a.clone(), nac.b.clone(), nac.z.clone());
        let step = nac.actor_step();
        assert!(matches!(step, Some((_, UpdateReason::Forced))));
        for (x, y) in nac.a.iter().zip(&a) {
            assert_eq!(*x, 0.5 * y);
        }
        assert_eq!(nac.b[0], 0.5 * b[0]);
        assert_eq!(nac.z[0], 0.5 * z[0]);
        assert_eq!(nac.samples, 0);
        assert!(nac.w_prev.is_none());
    }
}

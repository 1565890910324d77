//! The policy of thesis §3.5, corrected: d Gaussian RBF kernels with centres shared by the four
//! actions, per-action weights, and a softmax (Gibbs) over the per-action scores, with the exact
//! score ∇θ log π (`../shared/reference/nac.md` §2).
//!
//! ```text
//!   x ∈ R^53 ─▶ f(x) = [1, G_1(x), …, G_d(x)],  G_i(x) = exp(−‖x − x⁽ⁱ⁾‖² / σ)
//!            ─▶ π(k|x) = exp(θ_kᵀ f) / Σ_j exp(θ_jᵀ f)          (max-subtracted)
//!            ─▶ ψ(x, u) = ∇θ log π(u|x) = (e_u − π(·|x)) ⊗ f(x)  (block j: (1[j=u] − π_j) f)
//! ```
//!
//! The thesis samples with a probability *proportional to* the kernel sums and takes the kernel
//! vector as the gradient; those two do not fit together (the critic's matrix is singular in a
//! direction that mixes value and advantage, nac.md §2.3). The softmax keeps the thesis's
//! structure — shared centres, per-action weights, "kernel vector" gradients, scaled per block —
//! with a gradient that is exact. θ starts at 0: the uniform policy, no knowledge of the maze.

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The number of actions (FORWARD, BACKWARD, LEFT, RIGHT).
pub const ACTIONS: usize = 4;

/// Shared Gaussian kernels: `f(x) = [1, G_1(x), …, G_d(x)]` (thesis Eq. 3.1's G, plus a bias),
/// optionally with the state itself beside them: `f(x) = [1, x_1, …, x_m, G_1(x), …, G_d(x)]`
/// (`linear` = m > 0; m = the state's length and no kernels is the linear softmax policy).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RbfBasis {
    /// The kernels' centres x⁽ⁱ⁾, each of the state's length.
    pub centres: Vec<Vec<f64>>,
    /// σ in `exp(−‖x − x⁽ⁱ⁾‖² / σ)` (thesis: 0.75·√2 = 1.06; it plays the role of 2s²).
    pub sigma: f64,
    /// How many of the state's first components enter f(x) as they are, after the bias (0: the
    /// thesis's kernels alone).
    #[serde(default)]
    pub linear: usize,
    /// Whitened principal components of visited states, after the linear part and before the
    /// kernels: `z_i = a_iᵀ(x − mean)` (`None`: none).
    #[serde(default)]
    pub projection: Option<Projection>,
    /// Normalised kernels in f(x): `G_i(x) / Σ_j G_j(x)` (a soft assignment of the state to its
    /// nearest centres, whose contrast σ sets and whose scale does not shrink with σ, as raw
    /// narrow kernels' does far from every centre). `kernels` stays raw (novelty reads it).
    #[serde(default)]
    pub normalised: bool,
    /// How many of the state's last components enter f(x) as they are, after the linear part
    /// (3: the IR readings of `../shared/CONVENTIONS.md`'s state, `[…, ir_near, ir_far,
    /// ir_chest]`): one weight per action and sensor that holds in every state, where a kernel
    /// holds near its centre only, so "FORWARD with a wall close ahead" is one thing to learn,
    /// not one per view. 0: none.
    #[serde(default)]
    pub sensors: usize,
    /// How many memory features (`super::memory`: the last action and how it went) enter f(x)
    /// after the sensors, from the caller (`features_with`); 0: none, the policy memoryless.
    #[serde(default)]
    pub memory: usize,
}

/// A whitened principal-component projection `z = A (x − mean)`, fitted on visited states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Projection {
    /// The states' mean.
    pub mean: Vec<f64>,
    /// The axes, each an eigenvector of the states' covariance divided by the square root of
    /// its eigenvalue (so each z_i has unit variance on the fitted states), largest first.
    pub axes: Vec<Vec<f64>>,
}

impl Projection {
    /// The `k` leading whitened principal components of `states` (fewer where the states
    /// span fewer directions). Deterministic: the eigenvectors' signs are fixed so that each
    /// axis's largest component is positive.
    pub fn fit(states: &[Vec<f64>], k: usize) -> Self {
        let dim = states.first().map_or(0, Vec::len);
        if dim == 0 {
            // No states (or states of no components): nothing to project on (and nalgebra's
            // eigensolver refuses an empty matrix).
            return Self {
                mean: Vec::new(),
                axes: Vec::new(),
            };
        }
        let n = states.len().max(1) as f64;
        let mut mean = vec![0.0; dim];
        for s in states {
            for (m, v) in mean.iter_mut().zip(s) {
                *m += v / n;
            }
        }
        let mut cov = DMatrix::<f64>::zeros(dim, dim);
        for s in states {
            let c: Vec<f64> = s.iter().zip(&mean).map(|(v, m)| v - m).collect();
            for i in 0..dim {
                for j in 0..dim {
                    cov[(i, j)] += c[i] * c[j] / n;
                }
            }
        }
        let eig = nalgebra::SymmetricEigen::new(cov);
        let mut order: Vec<usize> = (0..dim).collect();
        order.sort_by(|&a, &b| {
            eig.eigenvalues[b]
                .total_cmp(&eig.eigenvalues[a])
                .then(a.cmp(&b))
        });
        let top = order.first().map_or(0.0, |&i| eig.eigenvalues[i]);
        let axes = order
            .into_iter()
            .filter(|&i| eig.eigenvalues[i] > 1e-9 * top.max(1e-12))
            .take(k)
            .map(|i| {
                let col = eig.eigenvectors.column(i);
                let (mut big, mut sign) = (0.0_f64, 1.0);
                for v in col.iter() {
                    if v.abs() > big {
                        (big, sign) = (v.abs(), v.signum());
                    }
                }
                let scale = sign / eig.eigenvalues[i].sqrt();
                col.iter().map(|v| v * scale).collect()
            })
            .collect();
        Self { mean, axes }
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.axes.len()
    }

    /// Whether there are no components.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// z = A (x − mean).
    pub fn project(&self, x: &[f64]) -> impl Iterator<Item = f64> + '_ {
        let centred: Vec<f64> = x.iter().zip(&self.mean).map(|(v, m)| v - m).collect();
        self.axes
            .iter()
            .map(move |a| a.iter().zip(&centred).map(|(ai, ci)| ai * ci).sum())
    }
}

impl RbfBasis {
    /// The thesis's random centres: `d` points drawn uniformly in [0, 1]^dim and normalised to
    /// unit length, as the state vectors are (thesis §3.5: "random x⁽ⁱ⁾ are used").
    pub fn random(d: usize, dim: usize, sigma: f64, rng: &mut ChaCha8Rng) -> Self {
        let centres = (0..d)
            .map(|_| {
                let mut c: Vec<f64> = (0..dim).map(|_| rng.random::<f64>()).collect();
                let norm = c.iter().map(|v| v * v).sum::<f64>().sqrt();
                if norm > 0.0 {
                    c.iter_mut().for_each(|v| *v /= norm);
                }
                c
            })
            .collect();
        Self {
            centres,
            sigma,
            linear: 0,
            projection: None,
            normalised: false,
            sensors: 0,
            memory: 0,
        }
    }

    /// The basis `f(x) = [1, z(x)]` of `k` whitened principal components of visited states: a
    /// linear policy on the few directions in which the robot's views differ most.
    pub fn principal(states: &[Vec<f64>], k: usize) -> Self {
        Self {
            centres: Vec::new(),
            sigma: 1.0,
            linear: 0,
            projection: Some(Projection::fit(states, k)),
            normalised: false,
            sensors: 0,
            memory: 0,
        }
    }

    /// The linear basis `f(x) = [1, x]` for states of length `dim`: no kernels, so no centres
    /// to place and nothing local: every weight generalises over the whole state space.
    pub fn linear(dim: usize) -> Self {
        Self {
            centres: Vec::new(),
            sigma: 1.0,
            linear: dim,
            projection: None,
            normalised: false,
            sensors: 0,
            memory: 0,
        }
    }

    /// Centres chosen among visited states by farthest-point sampling (the first state first,
    /// then each time the state farthest from every centre chosen so far), and σ by the median
    /// heuristic: the median squared distance between the chosen centres (nac.md §1.6, item 9).
    /// Deterministic: no random draw, ties to the earliest state. Fewer distinct states than
    /// `d` give fewer centres.
    pub fn from_visited(states: &[Vec<f64>], d: usize) -> Self {
        let mut centres: Vec<Vec<f64>> = Vec::new();
        if let Some(first) = states.first() {
            centres.push(first.clone());
            let mut nearest: Vec<f64> = states.iter().map(|s| squared_distance(s, first)).collect();
            while centres.len() < d {
                let (best, dist) =
                    nearest
                        .iter()
                        .enumerate()
                        .fold(
                            (0, -1.0),
                            |(bi, bd), (i, &v)| if v > bd { (i, v) } else { (bi, bd) },
                        );
                if dist <= 1e-12 {
                    break;
                }
                let chosen = states[best].clone();
                for (n, s) in nearest.iter_mut().zip(states) {
                    *n = n.min(squared_distance(s, &chosen));
                }
                centres.push(chosen);
            }
        }
        let mut pairs: Vec<f64> = Vec::new();
        for i in 0..centres.len() {
            for j in i + 1..centres.len() {
                pairs.push(squared_distance(&centres[i], &centres[j]));
            }
        }
        pairs.sort_by(f64::total_cmp);
        let sigma = if pairs.is_empty() {
            1.06
        } else {
            pairs[pairs.len() / 2].max(1e-3)
        };
        Self {
            centres,
            sigma,
            linear: 0,
            projection: None,
            normalised: false,
            sensors: 0,
            memory: 0,
        }
    }

    /// The kernels' activations G_i(x), in centre order.
    pub fn kernels<'a>(&'a self, x: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.centres
            .iter()
            .map(move |c| (-squared_distance(x, c) / self.sigma).exp())
    }

    /// Length of f(x): the bias, the linear part, the sensors, the memory, the projection and
    /// the kernels.
    pub fn len(&self) -> usize {
        1 + self.linear
            + self.sensors
            + self.memory
            + self.projection.as_ref().map_or(0, Projection::len)
            + self.centres.len()
    }

    /// Whether f(x) is the bias alone (no linear part, no kernels).
    pub fn is_empty(&self) -> bool {
        self.len() == 1
    }

    /// `f(x) = [1, x_1, …, x_m, x_(n−s+1), …, x_n, z_1(x), …, z_p(x), G_1(x), …, G_d(x)]`
    /// (m = `linear`, s = `sensors`, n the state's length, z the projection's components; a
    /// shorter state pads the linear part and the sensors with zeros), with the memory's
    /// slots zero (`features_with` fills them).
    pub fn features(&self, x: &[f64]) -> DVector<f64> {
        self.features_with(x, &[])
    }

    /// f(x) with the memory features `m` after the sensors (the first `memory` of them; missing
    /// ones are zero, as at an episode's first step).
    pub fn features_with(&self, x: &[f64], m: &[f64]) -> DVector<f64> {
        let mut f = DVector::zeros(self.len());
        f[0] = 1.0;
        for (i, v) in x.iter().take(self.linear).enumerate() {
            f[1 + i] = *v;
        }
        let mut k0 = 1 + self.linear;
        let tail = &x[x.len().saturating_sub(self.sensors)..];
        for (i, v) in tail.iter().enumerate() {
            f[k0 + self.sensors - tail.len() + i] = *v;
        }
        k0 += self.sensors;
        for (i, v) in m.iter().take(self.memory).enumerate() {
            f[k0 + i] = *v;
        }
        k0 += self.memory;
        if let Some(p) = &self.projection {
            for (i, z) in p.project(x).enumerate() {
                f[k0 + i] = z;
            }
            k0 += p.len();
        }
        if self.normalised && !self.centres.is_empty() {
            // exp(−(d_i − d_min)/σ) / Σ_j exp(−(d_j − d_min)/σ): the same ratios as the raw
            // kernels', without their underflow far from every centre.
            let mut kernels = f.rows_mut(k0, self.centres.len());
            for (k, c) in kernels.iter_mut().zip(&self.centres) {
                *k = squared_distance(x, c);
            }
            let nearest = kernels.min();
            kernels.apply(|d| *d = (-(*d - nearest) / self.sigma).exp());
            let sum = kernels.sum();
            kernels /= sum;
        } else {
            for (i, g) in self.kernels(x).enumerate() {
                f[k0 + i] = g;
            }
        }
        f
    }
}

/// ‖a − b‖² over the shorter of the two (the state and the centres have one length).
pub fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The Gibbs policy over [`ACTIONS`] actions on the features of a [`RbfBasis`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoftmaxPolicy {
    /// The shared kernels.
    pub basis: RbfBasis,
    /// θ, action-major: θ_k is `theta[k·f_len .. (k+1)·f_len]` (length ACTIONS × f_len).
    pub theta: Vec<f64>,
    /// The bias weights stay at 0 (their score is 0, so neither the critic nor the actor moves
    /// them): no action can be preferred everywhere, only where the features say so. With
    /// centred features (principal components) the policy then averages to uniform over the
    /// states the features were fitted on, and cannot collapse onto one action in every state.
    #[serde(default)]
    pub fixed_bias: bool,
    /// ε of the exploration floor: the policy is (1 − ε)·softmax + ε/4, so every action keeps a
    /// probability of at least ε/4 in every state and the critic keeps seeing them all (0: the
    /// plain softmax). The score stays exact: ψ = ((1 − ε)σ_u/π_u)·ψ_softmax.
    #[serde(default)]
    pub floor: f64,
    /// CNAC's bound on ‖θ‖ (Wagner 2013; nac.md §2.4, "keeping exploration"): a step that
    /// would take ‖θ‖ beyond it is followed by a rescaling of θ onto the bound, so the softmax
    /// cannot saturate. A saturated softmax has a vanishing score ψ in the actions it no longer
    /// takes: the compatible critic can then not represent their advantage, and the policy can
    /// never learn to take them (measured: a policy that walked FORWARD with σ ≈ 1 in every
    /// state, into the junction's wall, and left it only by the floor's draws). Measured on the
    /// tuning seeds, a tight bound stops the learning instead (README, "The learning"). 0: no
    /// bound.
    #[serde(default)]
    pub theta_cap: f64,
}

impl SoftmaxPolicy {
    /// θ = 0: the uniform policy.
    pub fn new(basis: RbfBasis) -> Self {
        let n = ACTIONS * basis.len();
        Self {
            basis,
            theta: vec![0.0; n],
            fixed_bias: false,
            floor: 0.0,
            theta_cap: 0.0,
        }
    }

    /// The same policy with an exploration floor ε ∈ [0, 1) (see `floor`).
    pub fn with_floor(mut self, floor: f64) -> Self {
        self.floor = floor.clamp(0.0, 0.999);
        self
    }

    /// The same policy with its bias weights fixed at 0 (see `fixed_bias`).
    pub fn without_bias(mut self) -> Self {
        self.fixed_bias = true;
        self
    }

    /// Length of θ (and of the score ψ).
    pub fn parameter_len(&self) -> usize {
        self.theta.len()
    }

    /// The per-action scores θ_kᵀ f.
    pub fn preferences(&self, f: &DVector<f64>) -> [f64; ACTIONS] {
        let n = f.len();
        let mut p = [0.0; ACTIONS];
        for (k, pk) in p.iter_mut().enumerate() {
            *pk = self.theta[k * n..(k + 1) * n]
                .iter()
                .zip(f.iter())
                .map(|(t, x)| t * x)
                .sum();
        }
        p
    }

    /// π(·|x) from the features: positive, summing to one, finite at any score (the largest
    /// score is subtracted before the exponential).
    pub fn probabilities(&self, f: &DVector<f64>) -> [f64; ACTIONS] {
        let sigma = softmax(self.preferences(f));
        if self.floor == 0.0 {
            return sigma;
        }
        sigma.map(|p| (1.0 - self.floor) * p + self.floor / ACTIONS as f64)
    }

    /// log π(u|x).
    pub fn log_probability(&self, f: &DVector<f64>, u: usize) -> f64 {
        if self.floor > 0.0 {
            return self.probabilities(f)[u].ln();
        }
        let p = self.preferences(f);
        let max = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let log_sum = p.iter().map(|v| (v - max).exp()).sum::<f64>().ln() + max;
        p[u] - log_sum
    }

    /// The exact score ψ(x, u) = ∇θ log π(u|x): block j is (1[j = u] − σ_j(x)) f(x), σ the
    /// softmax, times (1 − ε)σ_u/π_u with a floor ε (its bias entry 0 when the bias is fixed).
    pub fn score(&self, f: &DVector<f64>, u: usize) -> DVector<f64> {
        let n = f.len();
        let pi = softmax(self.preferences(f));
        // With the floor, d log π_u = ((1 − ε)σ_u / π_u) d log σ_u.
        let scale = if self.floor > 0.0 {
            let mixed = (1.0 - self.floor) * pi[u] + self.floor / ACTIONS as f64;
            (1.0 - self.floor) * pi[u] / mixed
        } else {
            1.0
        };
        let mut psi = DVector::zeros(ACTIONS * n);
        for j in 0..ACTIONS {
            let c = scale * (f64::from(u8::from(j == u)) - pi[j]);
            for i in usize::from(self.fixed_bias)..n {
                psi[j * n + i] = c * f[i];
            }
        }
        psi
    }

    /// Draws an action from π(·|x) with a uniform number in [0, 1).
    pub fn sample_with(&self, f: &DVector<f64>, uniform: f64) -> usize {
        let pi = self.probabilities(f);
        let mut acc = 0.0;
        for (k, p) in pi.iter().enumerate() {
            acc += p;
            if uniform < acc {
                return k;
            }
        }
        ACTIONS - 1
    }

    /// The most probable action (ties to the lowest number).
    pub fn greedy(&self, f: &DVector<f64>) -> usize {
        argmax(&self.preferences(f))
    }

    /// A new kernel at `centre`, last in f(x), with weight 0 for every action: the policy is
    /// unchanged wherever the new kernel is 0, and each action's block of θ grows by one.
    pub fn add_centre(&mut self, centre: Vec<f64>) {
        let n = self.basis.len();
        let mut theta = Vec::with_capacity(ACTIONS * (n + 1));
        for block in self.theta.chunks(n) {
            theta.extend_from_slice(block);
            theta.push(0.0);
        }
        self.theta = theta;
        self.basis.centres.push(centre);
    }

    /// θ ← θ + step (the bias weights left at 0 when fixed), then back onto ‖θ‖ = `theta_cap`
    /// if beyond it.
    pub fn add(&mut self, step: &DVector<f64>) {
        let n = self.basis.len();
        for (i, (t, s)) in self.theta.iter_mut().zip(step.iter()).enumerate() {
            if !(self.fixed_bias && i % n == 0) {
                *t += s;
            }
        }
        if self.theta_cap > 0.0 {
            let norm = self.theta.iter().map(|t| t * t).sum::<f64>().sqrt();
            if norm > self.theta_cap {
                let scale = self.theta_cap / norm;
                self.theta.iter_mut().for_each(|t| *t *= scale);
            }
        }
    }
}

/// The softmax of scores, max-subtracted.
pub fn softmax(p: [f64; ACTIONS]) -> [f64; ACTIONS] {
    let max = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut e = p.map(|v| (v - max).exp());
    let sum: f64 = e.iter().sum();
    e.iter_mut().for_each(|v| *v /= sum);
    e
}

/// The action a uniform draw `u` in [0, 1) picks: each of the four with probability 1/4. A
/// draw of exactly 1 (a caller's, never `rand`'s half-open `random`) picks the last action.
pub fn uniform_action(u: f64) -> usize {
    ((u * ACTIONS as f64) as usize).min(ACTIONS - 1)
}

/// The index of the largest value (ties to the lowest index).
pub fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, v) in values.iter().enumerate() {
        if *v > values[best] {
            best = i;
        }
    }
    best
}

/// A matrix of the per-state Fisher information `(diag π − π πᵀ) ⊗ f fᵀ` (tests, diagnostics).
pub fn fisher(policy: &SoftmaxPolicy, f: &DVector<f64>) -> DMatrix<f64> {
    let n = f.len();
    let pi = policy.probabilities(f);
    let mut m = DMatrix::zeros(ACTIONS * n, ACTIONS * n);
    for a in 0..ACTIONS {
        for b in 0..ACTIONS {
            let c = if a == b {
                pi[a] - pi[a] * pi[b]
            } else {
                -pi[a] * pi[b]
            };
            for i in 0..n {
                for j in 0..n {
                    m[(a * n + i, b * n + j)] = c * f[i] * f[j];
                }
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_uniform_draw_picks_each_quarter_and_a_draw_of_one_the_last_action() {
        let picks: Vec<usize> = [0.0, 0.2499, 0.25, 0.5, 0.7499, 0.75, 0.9999, 1.0]
            .iter()
            .map(|&u| uniform_action(u))
            .collect();
        assert_eq!(picks, [0, 0, 1, 2, 2, 3, 3, 3]);
    }

    fn policy() -> (SoftmaxPolicy, DVector<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let basis = RbfBasis::random(5, 7, 1.06, &mut rng);
        let mut p = SoftmaxPolicy::new(basis);
        for (i, t) in p.theta.iter_mut().enumerate() {
            *t = ((i * 37 % 11) as f64 - 5.0) * 0.3;
        }
        let x: Vec<f64> = (0..7).map(|i| (i as f64 * 0.7).sin().abs()).collect();
        let f = p.basis.features(&x);
        (p, f)
    }

    #[test]
    fn probabilities_sum_to_one_and_survive_extreme_scores() {
        let (mut p, f) = policy();
        let s: f64 = p.probabilities(&f).iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
        p.theta
            .iter_mut()
            .enumerate()
            .for_each(|(i, t)| *t = if i % 2 == 0 { 1e3 } else { -1e3 });
        let pi = p.probabilities(&f);
        assert!(pi.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!((pi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(p.log_probability(&f, 1).is_finite());
    }

    #[test]
    fn score_matches_finite_differences_with_and_without_the_floor() {
        let (plain, f) = policy();
        for p in [plain.clone(), plain.with_floor(0.2)] {
            score_matches_finite_differences_of(&p, &f);
        }
    }

    fn score_matches_finite_differences_of(p: &SoftmaxPolicy, f: &DVector<f64>) {
        for u in 0..ACTIONS {
            let psi = p.score(f, u);
            for i in 0..p.parameter_len() {
                let h = 1e-6;
                let mut a = p.clone();
                a.theta[i] += h;
                let mut b = p.clone();
                b.theta[i] -= h;
                let fd = (a.log_probability(f, u) - b.log_probability(f, u)) / (2.0 * h);
                assert!(
                    (fd - psi[i]).abs() < 1e-6,
                    "floor {} u {u} i {i}: {fd} vs {}",
                    p.floor,
                    psi[i]
                );
            }
        }
    }

    #[test]
    fn score_is_mean_zero_and_its_blocks_sum_to_zero() {
        let (p, f) = policy();
        let pi = p.probabilities(&f);
        let n = f.len();
        let mut mean = DVector::zeros(p.parameter_len());
        for (u, pu) in pi.iter().enumerate() {
            let psi = p.score(&f, u);
            mean += psi.clone() * *pu;
            for i in 0..n {
                let s: f64 = (0..ACTIONS).map(|j| psi[j * n + i]).sum();
                assert!(s.abs() < 1e-12);
            }
        }
        assert!(mean.amax() < 1e-12);
    }

    #[test]
    fn adding_a_constant_to_every_preference_changes_nothing() {
        let (p, f) = policy();
        let mut q = p.clone();
        let n = f.len();
        for k in 0..ACTIONS {
            q.theta[k * n] += 5.0; // the bias feature is 1
        }
        let (a, b) = (p.probabilities(&f), q.probabilities(&f));
        for k in 0..ACTIONS {
            assert!((a[k] - b[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn kernel_activations_spread_over_the_unit_interval_for_visited_centres() {
        let states: Vec<Vec<f64>> = (0..40)
            .map(|i| {
                let mut v: Vec<f64> = (0..10).map(|j| ((i * 7 + j * 3) % 5) as f64).collect();
                let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                v.iter_mut().for_each(|x| *x /= n);
                v
            })
            .collect();
        let basis = RbfBasis::from_visited(&states, 6);
        assert!(basis.centres.len() >= 2);
        let f = basis.features(&states[3]);
        let g: Vec<f64> = f.iter().skip(1).copied().collect();
        assert!(g.iter().all(|v| (0.0..=1.0).contains(v)));
        let (lo, hi) = g
            .iter()
            .fold((1.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(hi - lo > 0.2, "activations {g:?}");
    }

    #[test]
    fn uniform_at_theta_zero_and_sampling_follows_the_cumulative_distribution() {
        let (p, f) = policy();
        let u = SoftmaxPolicy::new(p.basis.clone());
        assert_eq!(u.probabilities(&f), [0.25; 4]);
        assert_eq!(u.sample_with(&f, 0.1), 0);
        assert_eq!(u.sample_with(&f, 0.3), 1);
        assert_eq!(u.sample_with(&f, 0.6), 2);
        assert_eq!(u.sample_with(&f, 0.99), 3);
        assert_eq!(u.greedy(&f), 0);
    }
}

//! The agent's memory of its last step, as features beside the state: an option of NAC
//! (`robust:memory=1`) and SARSA(λ) (`sarsa_lambda:memory=1`).
//!
//! A memoryless policy on an aliased state repeats itself where its one action fails: a vetoed
//! FORWARD leaves the robot where it was, so the state and the greedy choice repeat until the
//! time limit (README, "The learning": greedy evaluation cost every learner 20–35 points, the
//! ground-truth oracle included). The memory tells such a place apart from the same view
//! reached by walking: what the robot did last, whether the action runner completed it, and
//! whether the camera's view changed. All of it comes from the robot's own commands and
//! sensors (the veto is the IR's, the view the camera's), never from ground truth.
//!
//! The features, in order: the previous action one-hot (FORWARD, BACKWARD, LEFT, RIGHT); 1 when
//! it did not complete (vetoed, timed out, lost its visual lock); and how unchanged the state
//! is, `exp(−‖x_t − x_(t−1)‖² / UNCHANGED_SCALE)` (1 for the same view; the states are unit
//! vectors, so two views of different places are ≈ 1 apart and give ≈ 0). All zero at an
//! episode's first step.

use super::policy::ACTIONS;
use crate::control::Outcome;

/// How many memory features there are.
pub const MEMORY_LEN: usize = ACTIONS + 2;

/// The scale of the "view unchanged" feature (squared distance between unit state vectors).
pub const UNCHANGED_SCALE: f64 = 0.05;

/// The memory features of one step, updated after each action.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Memory {
    features: [f32; MEMORY_LEN],
}

impl Memory {
    /// An episode's start: nothing remembered (all zero).
    pub fn new() -> Self {
        Self::default()
    }

    /// After `action` ended with `outcome`, the state going from `before` to `after`.
    pub fn after(
        &mut self,
        action: usize,
        outcome: Option<Outcome>,
        before: &[f32],
        after: &[f32],
    ) {
        let mut f = [0.0f32; MEMORY_LEN];
        if let Some(slot) = f[..ACTIONS].get_mut(action) {
            *slot = 1.0;
        }
        let failed = matches!(
            outcome,
            Some(Outcome::Vetoed | Outcome::TimedOut | Outcome::LostLock)
        );
        f[ACTIONS] = if failed { 1.0 } else { 0.0 };
        let d2: f64 = before
            .iter()
            .zip(after)
            .map(|(a, b)| (f64::from(*a) - f64::from(*b)).powi(2))
            .sum();
        f[ACTIONS + 1] = if before.len() == after.len() && !before.is_empty() {
            (-d2 / UNCHANGED_SCALE).exp() as f32
        } else {
            0.0
        };
        self.features = f;
    }

    /// The features (`MEMORY_LEN` of them).
    pub fn features(&self) -> &[f32] {
        &self.features
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memory_says_what_was_done_whether_it_failed_and_whether_the_view_changed() {
        let mut m = Memory::new();
        assert_eq!(m.features(), &[0.0; MEMORY_LEN]);
        let a = [0.6f32, 0.8, 0.0];
        let b = [0.0f32, 0.6, 0.8];
        m.after(0, Some(Outcome::Vetoed), &a, &a);
        assert_eq!(m.features(), &[1.0, 0.0, 0.0, 0.0, 1.0, 1.0]);
        m.after(3, Some(Outcome::Completed), &a, &b);
        let f = m.features();
        assert_eq!(&f[..5], &[0.0, 0.0, 0.0, 1.0, 0.0]);
        // ‖a − b‖² = 0.36 + 0.04 + 0.64 = 1.04: a changed view, exp(−1.04 / 0.05) ≈ 1e-9.
        assert!(f[5] < 1e-6, "{f:?}");
        m.after(1, None, &a, &[0.6, 0.8, 0.1]);
        let f = m.features();
        assert_eq!(&f[..5], &[0.0, 1.0, 0.0, 0.0, 0.0]);
        assert!((f[5] - (-0.01f32 / 0.05).exp()).abs() < 1e-6, "{f:?}");
        // No state to compare (or two of different lengths): nothing is known to be unchanged.
        m.after(0, None, &[], &[]);
        assert_eq!(m.features(), &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        m.after(0, None, &a, &a[..2]);
        assert_eq!(m.features()[5], 0.0);
        // Not an action (0..4): no one-hot, the failure slot untouched by it.
        m.after(ACTIONS, None, &a, &b);
        assert_eq!(&m.features()[..5], &[0.0; 5]);
        for outcome in [Outcome::TimedOut, Outcome::LostLock] {
            m.after(2, Some(outcome), &a, &b);
            assert_eq!(&m.features()[..5], &[0.0, 0.0, 1.0, 0.0, 1.0]);
        }
    }
}

//! The trot's body motion: the head bob, sway and roll a walking ERS-7 shows its camera.
//!
//! Tekkotsu's stock ERS-7 walk trots (diagonal leg pairs half a period apart) with a period of
//! 670 ms (walk.prm). Each period has two footfalls, so the body bobs twice per period; it sways
//! and rolls once per period, towards the side whose diagonal pair is on the ground:
//!
//! ```text
//!   bob  (z, up)      = bob_m  · g · sin(4π φ)      two bobs per period
//!   sway (body y)     = sway_m · g · sin(2π φ)      left while the left fore leg supports
//!   roll (+ left up)  = roll   · g · sin(2π φ)      the body leans away from the sway
//! ```
//!
//! φ is the gait phase in cycles; it advances only while the walk moves. g ∈ [0, 1] scales the
//! motion with the walk's activity (the largest of |forward|, |strafe|, |turn| as fractions of
//! their maxima), reaching full amplitude at a fifth of full speed: a slow walk takes full steps
//! but a standing robot does not bob. The motion is deterministic: `--no-noise` keeps it.

use crate::world::WalkParams;

/// Activity at which the gait's motion reaches its full amplitude.
const FULL_AMPLITUDE_ACTIVITY: f64 = 0.2;

/// The gait's phase and amplitude.
#[derive(Debug, Clone, Default)]
pub struct Gait {
    /// Phase in cycles, in [0, 1).
    phase_cycles: f64,
    /// Amplitude factor g in [0, 1].
    amplitude: f64,
}

/// The gait's displacement of the body frame (body axes) and its acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GaitOffset {
    /// Vertical bob (metres, up).
    pub bob_m: f64,
    /// Lateral sway (metres, body +y = left).
    pub sway_m: f64,
    /// Roll (radians, > 0 lifts the left side).
    pub roll_rad: f64,
    /// Vertical acceleration of the bob (m/s²).
    pub bob_accel_m_per_s2: f64,
    /// Lateral acceleration of the sway (m/s², body +y).
    pub sway_accel_m_per_s2: f64,
}

impl Gait {
    /// Advances the phase by `dt_s` at the given activity (0 = standing); returns whether a
    /// footfall (phase 0 or ½) was crossed, i.e. a new step begins.
    pub fn advance(&mut self, dt_s: f64, activity: f64, period_s: f64) -> bool {
        self.amplitude = (activity / FULL_AMPLITUDE_ACTIVITY).clamp(0.0, 1.0);
        if activity <= 0.0 {
            return false;
        }
        let before = self.phase_cycles;
        let after = before + dt_s / period_s;
        let crossed = (before < 0.5 && after >= 0.5) || after >= 1.0;
        self.phase_cycles = after - libm::floor(after);
        crossed
    }

    /// Phase in cycles, in [0, 1).
    pub fn phase_cycles(&self) -> f64 {
        self.phase_cycles
    }

    /// Amplitude factor in [0, 1].
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// The body's displacement now.
    pub fn offset(&self, p: &WalkParams) -> GaitOffset {
        let g = self.amplitude;
        if g == 0.0 {
            return GaitOffset::default();
        }
        let a1 = std::f64::consts::TAU * self.phase_cycles;
        let (s1, s2) = (libm::sin(a1), libm::sin(2.0 * a1));
        let w1 = std::f64::consts::TAU / p.gait_period_s;
        let w2 = 2.0 * w1;
        GaitOffset {
            bob_m: p.bob_m * g * s2,
            sway_m: p.sway_m * g * s1,
            roll_rad: -p.roll_rad * g * s1,
            bob_accel_m_per_s2: -p.bob_m * g * w2 * w2 * s2,
            sway_accel_m_per_s2: -p.sway_m * g * w1 * w1 * s1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_standing_robot_does_not_bob() {
        let p = WalkParams::default();
        let mut g = Gait::default();
        for _ in 0..100 {
            assert!(!g.advance(1.0 / 240.0, 0.0, p.gait_period_s));
        }
        assert_eq!(g.offset(&p), GaitOffset::default());
    }

    #[test]
    fn a_walking_robot_takes_two_steps_per_period_within_the_amplitudes() {
        let p = WalkParams::default();
        let mut g = Gait::default();
        let dt = 1.0 / 240.0;
        let steps = (10.0 * p.gait_period_s / dt).round() as usize;
        let mut footfalls = 0;
        let (mut max_bob, mut max_sway, mut max_roll) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..steps {
            footfalls += g.advance(dt, 1.0, p.gait_period_s) as usize;
            let o = g.offset(&p);
            max_bob = max_bob.max(o.bob_m.abs());
            max_sway = max_sway.max(o.sway_m.abs());
            max_roll = max_roll.max(o.roll_rad.abs());
        }
        assert!((19..=21).contains(&footfalls), "{footfalls} footfalls");
        assert!(max_bob <= p.bob_m + 1e-12 && max_bob > 0.99 * p.bob_m);
        assert!(max_sway <= p.sway_m + 1e-12 && max_sway > 0.99 * p.sway_m);
        assert!(max_roll <= p.roll_rad + 1e-12 && max_roll > 0.99 * p.roll_rad);
    }
}

//! Forward (and backward) control by the vanishing point, thesis Table 3.2 ("Control thread for
//! forward navigation").
//!
//! ```text
//!   if a new error ex is ready:            (ex in degrees, > 0 right of the image centre)
//!     eN = ex / 90
//!     da = ± vdaMAX · (k0 · eN + ki·∫eN dt)   + walking forward, − walking backward
//!     dx = vdxMAX · k0 · (1 − |eN|)        (then clamped to the walk's [−1, 1])
//!   else: keep the last command
//! ```
//!
//! Signs, from the geometry under CONVENTIONS.md (the thesis writes its table in its own): the
//! flow of a camera walking forward and yawing slightly is close to f(p) = s·(p − c) + r (s > 0
//! the expansion, r the rotational shift). Its flow lines meet at p* = c − r/s. A left
//! (counter-clockwise) yaw moves the scene right (r > 0), so the vanishing point moves left
//! (ex < 0) and the correction is a right turn (da < 0): da = +vdaMAX·k0·eN. Walking backward
//! the flow contracts (s < 0), p* = c + r/|s|: the same left yaw moves the vanishing point right,
//! and da = −vdaMAX·k0·eN. `tests/control_signs.rs` checks both in simulation.
//!
//! What the loop corrects is the *rotation*: the vanishing point's offset is about
//! atan(ω·Z/v) (ω the yaw rate, Z the scene's depth, v the speed), so a yaw rate of 5.8°/s
//! shows as ex ≈ −20° down the stem (measured), and a heading error without rotation shows as
//! nothing at all. The loop gain is large (dω_cmd/dω ≈ 2.03 rad/s · k0 · 3.4 °/(°/s) / 90°,
//! about 4.4·k0): with the average of the last h = 20 points (one gait period, a moving
//! average that lags h/2 frames) k0 = 2.5 already rings, and a proportional loop leaves a
//! residual rotation ω_b/(1 + K) of the walk's yaw bias ω_b, which over a 1.5 m walk left
//! heading errors of about 1.9·ω_b·(1 s): 3 of 20 runs beyond 5° (up to 6.5°) at k0 = 1.
//!
//! This departs from Table 3.2 by an integral term: da = vdaMAX·(k0·eN + ki·∫eN dt). The
//! integral cancels the bias's residual rotation, and since ∫ex dt ≈ (Z/v)·Δheading it also
//! winds back most of the heading lost before the loop closed; with ki = 0 the controller is
//! the thesis's. An integral needs an unbiased error, which set the walking head pose
//! ([`super::ViewingPose::walking`]): with the camera levelled, the gait's roll biased ex by
//! +3° and the integral turned that into a steady left turn. Tuning (20 runs of 1.5 m each,
//! README "Closed-loop control"): k0 = 1, ki = 1/s gave heading errors within ±2.3° and
//! lateral errors within 4 cm (in the 50 runs of the experiment: ±3.3°, 7 cm); ki = 2.5/s
//! starts to overshoot, ki = 0.3/s is too slow.
//!
//! The error is clamped to the image's half-width (28.45°), as the thesis's vanishing point is
//! inside the image, and the speed dx = vdxMAX·k0·(1 − |eN|) is clamped to [0, vdxMAX].

use crate::robot::WalkCommand;

/// Parameters of Table 3.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardParams {
    /// The factor of control action k0 (default: 1). |ex| ≤ 28.45° (half the field of view)
    /// caps |eN| at 0.32, so the strongest proportional correction is a turn of 0.32
    /// (0.64 rad/s), ten times the walk's yaw bias (σ 2°/s), and the forward command
    /// k0·(1 − |eN|) stays above 0.68 of full speed. Tuned in simulation (module docs): 1 to
    /// 1.5 work, 2.5 rings against the averaging lag.
    pub k0: f32,
    /// vdxMAX, the largest forward command (normalised; default: 1, the walk's maximum).
    pub max_forward: f32,
    /// vdaMAX, the largest turn command (normalised; default: 1, the walk's maximum).
    pub max_turn: f32,
    /// |ex| is clamped to this before normalising (default: 28.45°, half the ERS-7's
    /// horizontal field of view). The thesis's vanishing point lies in the image, so
    /// |eN| ≤ 0.32; a focus of expansion estimated outside it (RANSAC can) would otherwise slow
    /// the walk through (1 − |eN|), which raises atan(ω·Z/v) further: positive feedback.
    pub max_error_rad: f32,
    /// Integral gain ki (per second) on eN (default: 1/s; 0 is Table 3.2 exactly; module
    /// docs).
    pub ki_per_s: f32,
    /// Bound on the integral's share of the turn command (default: 0.3, 0.6 rad/s: several
    /// times any yaw bias the walk has, so the integral cannot wind up far).
    pub integral_limit: f32,
}

impl Default for ForwardParams {
    fn default() -> Self {
        Self {
            k0: 1.0,
            max_forward: 1.0,
            max_turn: 1.0,
            max_error_rad: 28.45f32.to_radians(),
            ki_per_s: 1.0,
            integral_limit: 0.3,
        }
    }
}

/// Which way the robot walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WalkSense {
    /// Forward (the image expands).
    Forward,
    /// Backward (the image contracts).
    Backward,
}

/// The control thread of Table 3.2: the last command, updated when a new error is ready.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardController {
    params: ForwardParams,
    sense: WalkSense,
    command: WalkCommand,
    /// ki·∫eN dt, the integral's share of the turn (before the sense's sign).
    integral: f32,
}

impl ForwardController {
    /// A controller that starts by walking straight at full speed (eN = 0).
    pub fn new(params: ForwardParams, sense: WalkSense) -> Self {
        let mut c = Self {
            params,
            sense,
            command: WalkCommand::STOP,
            integral: 0.0,
        };
        c.command = c.command_for(0.0);
        c
    }

    /// The command for a normalised error eN.
    fn command_for(&self, e_n: f32) -> WalkCommand {
        let p = &self.params;
        let sign = match self.sense {
            WalkSense::Forward => 1.0,
            WalkSense::Backward => -1.0,
        };
        let turn = sign * p.max_turn * (p.k0 * e_n + self.integral);
        let speed = (p.max_forward * p.k0 * (1.0 - e_n.abs())).clamp(0.0, p.max_forward);
        WalkCommand::new(sign * speed, 0.0, turn).clamped()
    }

    /// Takes a new error ex (radians, > 0 right of centre), or `None` when none is ready, and
    /// returns the command to send; `dt_s` is the time since the previous update.
    pub fn update(&mut self, ex_rad: Option<f32>, dt_s: f64) -> WalkCommand {
        if let Some(ex) = ex_rad.filter(|e| e.is_finite()) {
            let p = &self.params;
            let limit = p.max_error_rad.abs();
            let e_n = ex.clamp(-limit, limit).to_degrees() / 90.0;
            let bound = p.integral_limit.abs();
            self.integral = (self.integral + p.ki_per_s * e_n * dt_s as f32).clamp(-bound, bound);
            self.command = self.command_for(e_n);
        }
        self.command
    }

    /// The last command.
    pub fn command(&self) -> WalkCommand {
        self.command
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vanishing_point_left_of_centre_turns_right_when_walking_forward() {
        let mut c = ForwardController::new(ForwardParams::default(), WalkSense::Forward);
        let cmd = c.update(Some((-10f32).to_radians()), 1.0 / 30.0);
        assert!(cmd.turn < 0.0 && cmd.forward > 0.0, "{cmd:?}");
        // da = vdaMAX·(k0·eN + ki·∫eN dt), with the integral of one frame.
        let e_n = -10.0 / 90.0;
        assert!((cmd.turn - (e_n + e_n / 30.0)).abs() < 1e-6, "{}", cmd.turn);
    }

    #[test]
    fn walking_backward_reverses_the_turn_and_the_speed() {
        let mut c = ForwardController::new(ForwardParams::default(), WalkSense::Backward);
        let cmd = c.update(Some((-10f32).to_radians()), 1.0 / 30.0);
        assert!(cmd.turn > 0.0 && cmd.forward < 0.0, "{cmd:?}");
    }

    /// Table 3.2 without the integral (ki = 0), so each command is the formula's exactly.
    fn proportional(max_forward: f32, max_turn: f32, k0: f32) -> ForwardParams {
        ForwardParams {
            k0,
            max_forward,
            max_turn,
            ki_per_s: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn the_turn_scales_with_vdamax_and_the_speed_with_vdxmax() {
        let e_n = -10.0f32 / 90.0;
        for (sense, sign) in [(WalkSense::Forward, 1.0f32), (WalkSense::Backward, -1.0)] {
            let mut c = ForwardController::new(proportional(0.6, 0.5, 1.0), sense);
            // Straight at the start: vdxMAX·k0, no turn.
            assert_eq!(c.command(), WalkCommand::new(sign * 0.6, 0.0, 0.0));
            let cmd = c.update(Some((-10f32).to_radians()), 1.0 / 30.0);
            assert!(
                (cmd.turn - sign * 0.5 * e_n).abs() < 1e-6,
                "{sense:?}: {cmd:?}"
            );
            assert!(
                (cmd.forward - sign * 0.6 * (1.0 - e_n.abs())).abs() < 1e-6,
                "{sense:?}: {cmd:?}"
            );
            assert_eq!(cmd.strafe, 0.0);
        }
        // k0 scales both: twice the gain, twice the turn; the speed stays within vdxMAX.
        let mut c = ForwardController::new(proportional(0.6, 0.5, 2.0), WalkSense::Forward);
        let cmd = c.update(Some((-10f32).to_radians()), 1.0 / 30.0);
        assert!((cmd.turn - 0.5 * 2.0 * e_n).abs() < 1e-6, "{cmd:?}");
        assert_eq!(cmd.forward, 0.6, "k0·(1 − |eN|) > 1 is clamped to vdxMAX");
    }

    #[test]
    fn the_error_is_clamped_to_the_half_field_of_view() {
        let params = proportional(1.0, 1.0, 1.0);
        let limit = params.max_error_rad;
        for sign in [1.0f32, -1.0] {
            let mut at_limit = ForwardController::new(params, WalkSense::Forward);
            let mut beyond = ForwardController::new(params, WalkSense::Forward);
            let a = at_limit.update(Some(sign * limit), 1.0 / 30.0);
            let b = beyond.update(Some(sign * 3.0 * limit), 1.0 / 30.0);
            assert_eq!(a, b);
            let e_n = sign * limit.to_degrees() / 90.0;
            assert!((a.turn - e_n).abs() < 1e-6 && (a.forward - (1.0 - e_n.abs())).abs() < 1e-6);
        }
    }

    #[test]
    fn the_integral_accumulates_with_dt_and_stays_within_its_bound() {
        let params = ForwardParams {
            ki_per_s: 2.0,
            integral_limit: 0.1,
            ..Default::default()
        };
        let ex = (-10f32).to_radians();
        let e_n = -10.0f32 / 90.0;
        let mut c = ForwardController::new(params, WalkSense::Forward);
        // ki·eN·dt per update: a longer step integrates more.
        let one = c.update(Some(ex), 0.1);
        assert!((one.turn - (e_n + 2.0 * e_n * 0.1)).abs() < 1e-6, "{one:?}");
        let two = c.update(Some(ex), 0.2);
        assert!((two.turn - (e_n + 2.0 * e_n * 0.3)).abs() < 1e-6, "{two:?}");
        // Held at its bound however long the error lasts, on both sides.
        for _ in 0..100 {
            c.update(Some(ex), 0.1);
        }
        assert!(
            (c.command().turn - (e_n - 0.1)).abs() < 1e-6,
            "{:?}",
            c.command()
        );
        for _ in 0..200 {
            c.update(Some(-ex), 0.1);
        }
        assert!(
            (c.command().turn - (-e_n + 0.1)).abs() < 1e-6,
            "{:?}",
            c.command()
        );
        // Walking backward the integral's share turns the other way, as the proportional one.
        let mut b = ForwardController::new(params, WalkSense::Backward);
        let cmd = b.update(Some(ex), 0.1);
        assert!((cmd.turn + (e_n + 2.0 * e_n * 0.1)).abs() < 1e-6, "{cmd:?}");
    }

    #[test]
    fn without_a_new_error_the_last_command_holds() {
        let params = ForwardParams {
            k0: 0.8,
            ..Default::default()
        };
        let mut c = ForwardController::new(params, WalkSense::Forward);
        assert_eq!(c.command(), WalkCommand::new(0.8, 0.0, 0.0));
        let a = c.update(Some(0.3), 1.0 / 30.0);
        assert_eq!(c.update(None, 1.0 / 30.0), a);
        assert_eq!(c.update(Some(f32::NAN), 1.0 / 30.0), a);
        // Slower for larger errors: dx = vdxMAX·k0·(1 − |eN|).
        let e_n = 0.3f32.to_degrees() / 90.0;
        assert!((a.forward - 0.8 * (1.0 - e_n)).abs() < 1e-6);
    }
}

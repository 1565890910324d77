//! The walk engine: commanded as Tekkotsu's walk server is (aibo-ers7.md §2.4, §1.7), with the
//! errors that make open-loop walking useless (thesis §1, §3.2).
//!
//! ```text
//!  WalkCommand (f32, [−1, 1]) ─clamp─▶ × maxima (160 / 156 mm/s, 103 mm/s, 2.03 rad/s) = target
//!  target ─(dead-man: 0 after 3 s without a command)─▶ acceleration limits ─▶ commanded velocity
//!  commanded ─▶ × episode gains, + yaw-rate bias, + per-step errors ─▶ velocity the body tracks
//! ```
//!
//! Errors, all drawn from the episode's seed (`walk_noise` in the world file):
//! - per episode: a speed gain `1 + N(0, speed_gain)` on forward and strafe, a turn gain
//!   `1 + N(0, turn_gain)`, and a yaw-rate bias `N(0, yaw_rate_bias)` while walking;
//! - per footstep (two per trot period): a factor `1 + N(0, step_speed)` on the step's length
//!   and rotation (forward, strafe and turn alike: a longer step also turns further), a lateral
//!   slip of `N(0, step_lateral_m)` and a yaw error of `N(0, step_yaw)` spread over the step.
//!
//! The bias and the per-step slips scale with the walk's activity (a standing robot does not
//! drift). The acceleration limits (0.5 m/s², 6 rad/s² by default) are assumptions: no source
//! gives them.

use super::gait::Gait;
use super::noise::NoiseStream;
use crate::robot::WalkCommand;
use crate::world::{WalkNoise, WalkParams};

/// A planar velocity in the body frame: forward (x), left (y), counter-clockwise turn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Forward speed (m/s).
    pub forward_m_per_s: f64,
    /// Leftward speed (m/s).
    pub strafe_m_per_s: f64,
    /// Turn rate, counter-clockwise (rad/s).
    pub turn_rad_per_s: f64,
}

/// The per-episode errors of the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeErrors {
    /// Factor on forward and strafe speed.
    pub speed_gain: f64,
    /// Factor on the turn rate.
    pub turn_gain: f64,
    /// Yaw rate added while walking at full activity (rad/s).
    pub yaw_rate_bias_rad_per_s: f64,
}

/// The current footstep's errors.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StepErrors {
    speed_factor: f64,
    lateral_m_per_s: f64,
    yaw_rad_per_s: f64,
}

impl StepErrors {
    const NONE: StepErrors = StepErrors {
        speed_factor: 1.0,
        lateral_m_per_s: 0.0,
        yaw_rad_per_s: 0.0,
    };
}

/// The walk engine and its gait.
#[derive(Debug, Clone)]
pub struct WalkEngine {
    params: WalkParams,
    noise: WalkNoise,
    /// The last command, as received (clamped wire values).
    command: WalkCommand,
    /// Target velocity from the last command (before the dead-man stop).
    target: BodyVelocity,
    /// Velocity after the acceleration limits.
    commanded: BodyVelocity,
    /// Simulated time at which the dead-man stop fires.
    deadline_s: f64,
    episode: EpisodeErrors,
    step: StepErrors,
    step_rng: NoiseStream,
    gait: Gait,
}

impl WalkEngine {
    /// A standing walk; the episode errors are drawn from `seed` now.
    pub fn new(params: &WalkParams, noise: &WalkNoise, seed: u64) -> Self {
        let mut episode_rng = NoiseStream::new(seed, "walk_episode");
        let episode = EpisodeErrors {
            speed_gain: (1.0 + episode_rng.normal(noise.speed_gain)).max(0.0),
            turn_gain: (1.0 + episode_rng.normal(noise.turn_gain)).max(0.0),
            yaw_rate_bias_rad_per_s: episode_rng.normal(noise.yaw_rate_bias_rad_per_s),
        };
        Self {
            params: params.clone(),
            noise: noise.clone(),
            command: WalkCommand::STOP,
            target: BodyVelocity::default(),
            commanded: BodyVelocity::default(),
            deadline_s: 0.0,
            episode,
            step: StepErrors::NONE,
            step_rng: NoiseStream::new(seed, "walk_step"),
            gait: Gait::default(),
        }
    }

    /// Takes a command as the walk server does at simulated time `now_s`: clamps each value to
    /// [−1, 1] (NaN to 0), scales it by the maxima, and restarts the dead-man timer.
    pub fn command(&mut self, cmd: WalkCommand, now_s: f64) {
        let cmd = cmd.clamped();
        let p = &self.params;
        let forward = cmd.forward as f64;
        self.command = cmd;
        self.target = BodyVelocity {
            forward_m_per_s: if forward >= 0.0 {
                forward * p.max_forward_m_per_s
            } else {
                forward * p.max_backward_m_per_s
            },
            strafe_m_per_s: cmd.strafe as f64 * p.max_strafe_m_per_s,
            turn_rad_per_s: cmd.turn as f64 * p.max_turn_rad_per_s,
        };
        self.deadline_s = now_s + p.deadman_s;
    }

    /// The last command received (clamped).
    pub fn last_command(&self) -> WalkCommand {
        self.command
    }

    /// Whether the dead-man stop has fired at `now_s` (no command for `deadman_s`).
    pub fn deadman_fired(&self, now_s: f64) -> bool {
        now_s >= self.deadline_s
    }

    /// The velocity after the acceleration limits, before the walk's errors.
    pub fn commanded(&self) -> BodyVelocity {
        self.commanded
    }

    /// The per-episode errors drawn for this episode.
    pub fn episode_errors(&self) -> EpisodeErrors {
        self.episode
    }

    /// The gait (phase and amplitude).
    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    /// The walk's parameters.
    pub fn params(&self) -> &WalkParams {
        &self.params
    }

    /// Advances the walk by one physics step ending at `now_s` and returns the body-frame
    /// velocity the body should track during it.
    pub fn update(&mut self, dt_s: f64, now_s: f64) -> BodyVelocity {
        let target = if self.deadman_fired(now_s - dt_s) {
            BodyVelocity::default()
        } else {
            self.target
        };
        let p = &self.params;
        // Linear acceleration limit on the planar velocity vector, angular one on the turn.
        let (dx, dy) = (
            target.forward_m_per_s - self.commanded.forward_m_per_s,
            target.strafe_m_per_s - self.commanded.strafe_m_per_s,
        );
        let dv = (dx * dx + dy * dy).sqrt();
        let max_dv = p.accel_m_per_s2 * dt_s;
        let k = if dv > max_dv { max_dv / dv } else { 1.0 };
        self.commanded.forward_m_per_s += k * dx;
        self.commanded.strafe_m_per_s += k * dy;
        let dw = target.turn_rad_per_s - self.commanded.turn_rad_per_s;
        let max_dw = p.turn_accel_rad_per_s2 * dt_s;
        self.commanded.turn_rad_per_s += dw.clamp(-max_dw, max_dw);

        let activity = self.activity();
        if self.gait.advance(dt_s, activity, p.gait_period_s) {
            self.new_step();
        }
        let c = self.commanded;
        let e = self.episode;
        let s = self.step;
        let gain = e.speed_gain * s.speed_factor;
        BodyVelocity {
            forward_m_per_s: c.forward_m_per_s * gain,
            strafe_m_per_s: c.strafe_m_per_s * gain + s.lateral_m_per_s * activity,
            turn_rad_per_s: c.turn_rad_per_s * e.turn_gain * s.speed_factor
                + (e.yaw_rate_bias_rad_per_s + s.yaw_rad_per_s) * activity,
        }
    }

    /// How hard the walk works: the largest of |forward|, |strafe|, |turn| as fractions of their
    /// maxima, in [0, 1].
    pub fn activity(&self) -> f64 {
        let p = &self.params;
        let c = self.commanded;
        let fwd_max = if c.forward_m_per_s >= 0.0 {
            p.max_forward_m_per_s
        } else {
            p.max_backward_m_per_s
        };
        (c.forward_m_per_s.abs() / fwd_max)
            .max(c.strafe_m_per_s.abs() / p.max_strafe_m_per_s)
            .max(c.turn_rad_per_s.abs() / p.max_turn_rad_per_s)
            .min(1.0)
    }

    fn new_step(&mut self) {
        let step_s = self.params.gait_period_s / 2.0;
        let n = &self.noise;
        self.step = StepErrors {
            speed_factor: (1.0 + self.step_rng.normal(n.step_speed)).max(0.0),
            lateral_m_per_s: self.step_rng.normal(n.step_lateral_m) / step_s,
            yaw_rad_per_s: self.step_rng.normal(n.step_yaw_rad) / step_s,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1.0 / 240.0;

    fn run(engine: &mut WalkEngine, t: &mut f64, steps: usize) -> BodyVelocity {
        let mut v = BodyVelocity::default();
        for _ in 0..steps {
            *t += DT;
            v = engine.update(DT, *t);
        }
        v
    }

    #[test]
    fn commands_are_clamped_and_scaled_by_the_maxima() {
        let mut w = WalkEngine::new(&WalkParams::default(), &WalkNoise::none(), 0);
        let mut t = 0.0;
        w.command(WalkCommand::new(3.0, 0.0, 0.0), t);
        let v = run(&mut w, &mut t, 240);
        assert!((v.forward_m_per_s - 0.160).abs() < 1e-12);
        w.command(WalkCommand::new(-1.0, 0.5, -0.25), t);
        let v = run(&mut w, &mut t, 480);
        assert!((v.forward_m_per_s + 0.156).abs() < 1e-12);
        assert!((v.strafe_m_per_s - 0.0515).abs() < 1e-12);
        assert!((v.turn_rad_per_s + 0.5075).abs() < 1e-12);
    }

    #[test]
    fn acceleration_is_limited() {
        let p = WalkParams::default();
        let mut w = WalkEngine::new(&p, &WalkNoise::none(), 0);
        let mut t = 0.0;
        w.command(WalkCommand::new(1.0, 0.0, 1.0), t);
        let v = run(&mut w, &mut t, 24); // 0.1 s
        assert!((v.forward_m_per_s - 0.05).abs() < 1e-9, "{v:?}");
        assert!((v.turn_rad_per_s - 0.6).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn deadman_stops_the_walk_three_seconds_after_the_last_command() {
        let mut w = WalkEngine::new(&WalkParams::default(), &WalkNoise::none(), 0);
        let mut t = 0.0;
        w.command(WalkCommand::new(1.0, 0.0, 0.0), t);
        let v = run(&mut w, &mut t, 2 * 240 + 230); // 2.96 s
        assert!(v.forward_m_per_s > 0.159);
        let v = run(&mut w, &mut t, 240); // 3.96 s: stopped (0.32 s to decelerate)
        assert_eq!(v.forward_m_per_s, 0.0);
        // A new command before the deadline keeps it walking.
        w.command(WalkCommand::new(1.0, 0.0, 0.0), t);
        run(&mut w, &mut t, 2 * 240);
        w.command(WalkCommand::new(1.0, 0.0, 0.0), t);
        let v = run(&mut w, &mut t, 2 * 240);
        assert!(v.forward_m_per_s > 0.159);
    }

    #[test]
    fn episode_errors_come_from_the_seed() {
        let p = WalkParams::default();
        let n = WalkNoise::default();
        let a = WalkEngine::new(&p, &n, 1).episode_errors();
        assert_eq!(a, WalkEngine::new(&p, &n, 1).episode_errors());
        assert_ne!(a, WalkEngine::new(&p, &n, 2).episode_errors());
        let none = WalkEngine::new(&p, &WalkNoise::none(), 1).episode_errors();
        assert_eq!(
            none,
            EpisodeErrors {
                speed_gain: 1.0,
                turn_gain: 1.0,
                yaw_rate_bias_rad_per_s: 0.0
            }
        );
    }
}

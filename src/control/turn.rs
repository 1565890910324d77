//! Turn control "like a chicken", thesis Table 3.4 ("Control thread for turn navigation") and
//! Figure 2.7: the head leads, the body follows while the head keeps looking at the same scene,
//! and the turn is done when head and body are aligned.
//!
//! ```text
//!   head_lead    pan := clamp(target, ±80°) (absolute pointing), body still, until the
//!                encoders reach it
//!   body_follow  every pair of frames: the steering's Δex, Δey (the image's motion) and the
//!                encoders' Δpan, Δnod give the body's rotation dθ (below); θ += dθ
//!                pan := clamp(target − θ − θ̇·dt, ±80°)   the head turns against the body
//!                nod := nod − (Δey − Δnod)                  and against the vertical motion
//!                turn := clamp(pan / 45°, ±1)               the body turns to where the head
//!                                                           points (da ∝ pan)
//!   aligned      |target − θ| < 0.3°: stop, head centred
//! ```
//!
//! Signs (CONVENTIONS.md): when the body turns left the scene moves right in the image
//! (Δex > 0); to keep looking at the same scene the head pans right, against the image's
//! motion; the body's turn follows the pan angle, so it turns towards where the head looks.
//!
//! Where this departs from Table 3.4, and why:
//!
//! - The thesis adds ex to the pan target each pair (`ap = ap + ex`). The image motion of a pair
//!   is the sum of the body's turn *and* of the head's own motion during the pair, so adding it
//!   whole counts the head's compensation twice (with a fast head the pan moves at half the
//!   body's rate). The head's part is known from the encoders and is taken out:
//!   dθ = (Δex − Δpan·K_p)/K_θ ([`TurnGeometry`]).
//! - The thesis's body rate `da = vdaMAX·k0·ex/90` follows the image error, which the head's
//!   compensation drives to zero: the body would stall. It follows the pan angle instead, as
//!   §2.2.2 describes ("body control based on rotation velocity, dependent on angle difference
//!   between body and head").
//! - Keeping the image *still* would not keep the head's direction: the camera sits 17 cm ahead
//!   of the axis the body turns about, so a turn also carries it sideways, and the parallax of a
//!   wall 0.15–0.3 m away is as large as the rotation itself (K_θ ≈ 2 facing a wall at 0.15 m).
//!   A still image would end the turn 15–25 % short. dθ divides the parallax out with the depth
//!   along the optical axis that the head's IR measures (default 3 m when both IR read their
//!   maximum).
//! - Targets beyond the ±80° clamp: the head waits at the clamp while the body turns, and the
//!   remainder is closed by the same integrated estimate θ.
//! - When a pair is refused, dθ is extrapolated from the last estimated rate and the body is
//!   held still until an estimate comes again, so that unmeasured rotation stays small; the
//!   caller ends the turn as `lost_lock` when none comes for too long (a world without
//!   texture: the body never starts).
//! - The image motion of a pair is the median over the steering's inliers, not their mean
//!   (`median_delta_ex_rad` of [`crate::vision::Steering`]).

use crate::robot::{HEAD_NOD_RANGE_RAD, HeadAngles, HeadCommand, IR_FAR_RANGE_MM, Observation};
use crate::robot::{IR_NEAR_RANGE_MM, WalkCommand};

use super::geometry::{IR_BEHIND_CAMERA_M, TurnGeometry, ViewingPose};

/// Parameters of the turn control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnParams {
    /// The head's lead is clamped to ± this (default: 80°; the pan joint's limit is 88°).
    pub pan_limit_rad: f32,
    /// Turn command per radian of pan (default: 1/45°: full speed from 45° on; the walk's
    /// 6 rad/s² can brake this proportional law from full speed without overshoot, which a
    /// gain above ≈ 1.45/rad could not).
    pub turn_per_pan_rad: f32,
    /// Least turn command while the turn is not done (default: 0.05, 5.8°/s), so that the
    /// last degree does not take forever.
    pub min_turn: f32,
    /// Done when |target − θ| is below this (default: 0.3°, less than two frames at the least
    /// turn command).
    pub tolerance_rad: f32,
    /// The head lead is over when every joint is within this of its target (default: 1°).
    pub head_settled_rad: f32,
    /// Compensate the vertical image motion with the nod (default: true).
    pub nod_compensation: bool,
    /// Depth assumed when both head IR read their maximum (default: 3 m, the lab around the
    /// plot).
    pub far_depth_m: f64,
    /// The turn's geometry (the body's pitch, the head chain).
    pub geometry: TurnGeometry,
}

impl Default for TurnParams {
    fn default() -> Self {
        Self {
            pan_limit_rad: 80f32.to_radians(),
            turn_per_pan_rad: 1.0 / 45f32.to_radians(),
            min_turn: 0.05,
            tolerance_rad: 0.3f32.to_radians(),
            head_settled_rad: 1f32.to_radians(),
            nod_compensation: true,
            far_depth_m: 3.0,
            geometry: TurnGeometry::default(),
        }
    }
}

/// The phases of Figure 2.7.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TurnPhase {
    /// Step 1: the head points to the (clamped) target; the body stands.
    HeadLead,
    /// Step 2: the body turns towards the head while the head compensates.
    BodyFollow,
    /// Step 3: head and body aligned; the turn is done.
    Aligned,
}

/// What the turn control sends after an observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnCommands {
    /// The walk command.
    pub walk: WalkCommand,
    /// The head command.
    pub head: HeadCommand,
}

/// The turn control's state.
#[derive(Debug, Clone, PartialEq)]
pub struct TurnController {
    params: TurnParams,
    pose: ViewingPose,
    target_rad: f64,
    phase: TurnPhase,
    /// θ: the body's rotation since the head lead ended (radians, counter-clockwise).
    rotation_rad: f64,
    /// The last estimated body rate (rad/s).
    rate_rad_per_s: f64,
    previous_head: Option<HeadAngles>,
    nod_target_rad: f32,
    pan_target_rad: f32,
    /// Pairs whose estimate was extrapolated.
    extrapolated: u32,
}

impl TurnController {
    /// A turn by `target_rad` (counter-clockwise > 0) with the head in `pose`.
    pub fn new(target_rad: f64, params: TurnParams, pose: ViewingPose) -> Self {
        let lead = (target_rad as f32).clamp(-params.pan_limit_rad, params.pan_limit_rad);
        Self {
            params,
            pose,
            target_rad,
            phase: TurnPhase::HeadLead,
            rotation_rad: 0.0,
            rate_rad_per_s: 0.0,
            previous_head: None,
            nod_target_rad: pose.nod_rad,
            pan_target_rad: lead,
            extrapolated: 0,
        }
    }

    /// The phase the controller is in.
    pub fn phase(&self) -> TurnPhase {
        self.phase
    }

    /// θ: the body's rotation estimated since the head lead ended (radians).
    pub fn rotation_rad(&self) -> f64 {
        self.rotation_rad
    }

    /// Pairs of the body_follow phase whose rotation was extrapolated (no estimate).
    pub fn extrapolated_pairs(&self) -> u32 {
        self.extrapolated
    }

    /// The head command for the current targets.
    fn head(&self) -> HeadCommand {
        HeadCommand::from_angles_rad(self.pose.tilt_rad, self.pan_target_rad, self.nod_target_rad)
    }

    /// The depth along the optical axis from the head IR (metres).
    fn depth_m(&self, observation: &Observation) -> f64 {
        let ir = &observation.ir;
        // A reading below its sensor's maximum (with a margin for the noise) saw something.
        let ir_m = if ir.near_mm.is_finite() && ir.near_mm < 0.96 * IR_NEAR_RANGE_MM.1 {
            ir.near_mm.max(IR_NEAR_RANGE_MM.0) as f64 / 1000.0
        } else if ir.far_mm.is_finite() && ir.far_mm < 0.96 * IR_FAR_RANGE_MM.1 {
            ir.far_mm as f64 / 1000.0
        } else {
            return self.params.far_depth_m;
        };
        (ir_m - IR_BEHIND_CAMERA_M).max(0.03)
    }

    /// One frame: the observation, the steering increments (Δex, Δey in radians) of the pair
    /// of frames that ends at it (`None` when refused or not computed), and the time since the
    /// previous observation. Returns the commands to send.
    pub fn update(
        &mut self,
        observation: &Observation,
        increments: Option<(f32, f32)>,
        dt_s: f64,
    ) -> TurnCommands {
        let head = observation.head;
        match self.phase {
            TurnPhase::HeadLead => {
                let p = &self.params;
                let settled = (head.pan_rad - self.pan_target_rad).abs() < p.head_settled_rad
                    && (head.nod_rad - self.nod_target_rad).abs() < p.head_settled_rad
                    && (head.tilt_rad - self.pose.tilt_rad).abs() < p.head_settled_rad;
                if settled {
                    self.phase = TurnPhase::BodyFollow;
                    self.previous_head = Some(head);
                    return self.follow(head, None, 0.0);
                }
                TurnCommands {
                    walk: WalkCommand::STOP,
                    head: self.head(),
                }
            }
            TurnPhase::BodyFollow => {
                let previous = self.previous_head.unwrap_or(head);
                let d_theta = match increments {
                    Some((dex, dey)) => {
                        let mid = HeadAngles {
                            tilt_rad: 0.5 * (head.tilt_rad + previous.tilt_rad),
                            pan_rad: 0.5 * (head.pan_rad + previous.pan_rad),
                            nod_rad: 0.5 * (head.nod_rad + previous.nod_rad),
                        };
                        let d_pan = (head.pan_rad - previous.pan_rad) as f64;
                        let d = self.params.geometry.body_rotation_rad(
                            mid,
                            dex as f64,
                            d_pan,
                            self.depth_m(observation),
                        );
                        if dt_s > 0.0 {
                            self.rate_rad_per_s = d / dt_s;
                        }
                        if self.params.nod_compensation {
                            let d_nod = head.nod_rad - previous.nod_rad;
                            let (lo, hi) = HEAD_NOD_RANGE_RAD;
                            self.nod_target_rad =
                                (self.nod_target_rad - (dey - d_nod)).clamp(lo, hi);
                        }
                        d
                    }
                    None => {
                        // The body turned on at about its last rate during this pair; it is
                        // stopped now (below), so the rate decays for the next guess.
                        self.extrapolated += 1;
                        let d = self.rate_rad_per_s * dt_s;
                        self.rate_rad_per_s *= 0.5;
                        d
                    }
                };
                self.previous_head = Some(head);
                let mut commands = self.follow(head, Some(d_theta), dt_s);
                if increments.is_none() {
                    // Unmeasured rotation is unknown rotation: hold the body until the vision
                    // sees again (the caller gives up after lost_lock_s).
                    commands.walk = WalkCommand::STOP;
                }
                commands
            }
            TurnPhase::Aligned => TurnCommands {
                walk: WalkCommand::STOP,
                head: self.head(),
            },
        }
    }

    /// Step 2 of Figure 2.7 after θ has been updated by `d_theta`.
    fn follow(&mut self, head: HeadAngles, d_theta: Option<f64>, dt_s: f64) -> TurnCommands {
        if let Some(d) = d_theta {
            self.rotation_rad += d;
        }
        let p = self.params;
        let remaining = self.target_rad - self.rotation_rad;
        if remaining.abs() < p.tolerance_rad as f64 {
            self.phase = TurnPhase::Aligned;
            self.pan_target_rad = 0.0;
            self.nod_target_rad = self.pose.nod_rad;
            return TurnCommands {
                walk: WalkCommand::STOP,
                head: self.head(),
            };
        }
        // Where the body will be when this command takes effect: one frame on at its rate.
        let ahead = remaining - self.rate_rad_per_s * dt_s;
        self.pan_target_rad = (ahead as f32).clamp(-p.pan_limit_rad, p.pan_limit_rad);
        let mut turn = (p.turn_per_pan_rad * head.pan_rad).clamp(-1.0, 1.0);
        let sign = if remaining > 0.0 { 1.0 } else { -1.0 };
        if turn * sign < p.min_turn {
            turn = sign * p.min_turn;
        }
        TurnCommands {
            walk: WalkCommand::new(0.0, 0.0, turn),
            head: self.head(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::IrReadings;

    fn obs(pan_deg: f32, nod_deg: f32) -> Observation {
        Observation {
            frame: 0,
            timestamp_ms: 0,
            head: HeadAngles {
                tilt_rad: 0.0,
                pan_rad: pan_deg.to_radians(),
                nod_rad: nod_deg.to_radians(),
            },
            ir: IrReadings {
                near_mm: 500.0,
                far_mm: 1500.0,
                chest_mm: 300.0,
            },
            accel_m_per_s2: [0.0, 0.0, -9.81],
            image: None,
        }
    }

    fn with_ir(o: &Observation, near_mm: f32, far_mm: f32) -> Observation {
        let mut o = o.clone();
        o.ir.near_mm = near_mm;
        o.ir.far_mm = far_mm;
        o
    }

    /// A controller in body_follow: the head reached its lead of `target_deg` (clamped).
    fn following(target_deg: f64, params: TurnParams) -> TurnController {
        let mut t = TurnController::new(target_deg.to_radians(), params, ViewingPose::turning());
        let lead = target_deg.clamp(-80.0, 80.0) as f32;
        t.update(&obs(lead, 12.0), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
        t
    }

    fn angles(c: &TurnCommands) -> (f32, f32, f32) {
        c.head.to_angles_rad()
    }

    #[test]
    fn the_depth_is_the_near_ir_then_the_far_ir_then_the_default() {
        let t = TurnController::new(0.5, TurnParams::default(), ViewingPose::turning());
        let o = obs(0.0, 12.0);
        let close = |d: f64, want: f64| (d - want).abs() < 1e-6;
        // The near IR saw something (below 96 % of its 500 mm maximum).
        assert!(close(
            t.depth_m(&with_ir(&o, 300.0, 1500.0)),
            0.3 - IR_BEHIND_CAMERA_M
        ));
        assert!(close(
            t.depth_m(&with_ir(&o, 470.0, 900.0)),
            0.47 - IR_BEHIND_CAMERA_M
        ));
        // Below its minimum it reads its minimum.
        assert!(close(
            t.depth_m(&with_ir(&o, 20.0, 1500.0)),
            0.05 - IR_BEHIND_CAMERA_M
        ));
        // The near IR at its maximum (or broken): the far one, if it saw something.
        assert!(close(
            t.depth_m(&with_ir(&o, 490.0, 900.0)),
            0.9 - IR_BEHIND_CAMERA_M
        ));
        assert!(close(
            t.depth_m(&with_ir(&o, f32::NAN, 900.0)),
            0.9 - IR_BEHIND_CAMERA_M
        ));
        assert!(close(
            t.depth_m(&with_ir(&o, 500.0, 1400.0)),
            1.4 - IR_BEHIND_CAMERA_M
        ));
        // "Below 96 % of the maximum" is strict: at the edge a reading counts as the maximum.
        let near_edge = 0.96 * IR_NEAR_RANGE_MM.1;
        let far_edge = 0.96 * IR_FAR_RANGE_MM.1;
        assert!(close(
            t.depth_m(&with_ir(&o, near_edge, 900.0)),
            0.9 - IR_BEHIND_CAMERA_M
        ));
        assert!(close(t.depth_m(&with_ir(&o, near_edge, far_edge)), 3.0));
        // Both at their maximum: the lab around, the parameter's depth.
        assert!(close(t.depth_m(&with_ir(&o, 500.0, 1450.0)), 3.0));
        assert!(close(t.depth_m(&with_ir(&o, 500.0, f32::NAN)), 3.0));
        let t = TurnController::new(
            0.5,
            TurnParams {
                far_depth_m: 2.0,
                ..Default::default()
            },
            ViewingPose::turning(),
        );
        assert!(close(t.depth_m(&with_ir(&o, 500.0, 1500.0)), 2.0));
    }

    #[test]
    fn the_rotation_is_the_geometrys_inversion_of_the_image_and_head_motion() {
        let params = TurnParams::default();
        let mut t = following(40.0, params);
        let dt = 1.0 / 30.0;
        let depth = 0.3 - IR_BEHIND_CAMERA_M;
        // The head still at 40° (the neck tilted down from the lead's 0 to −0.2 rad): dθ = Δex
        // / K_θ at the IR's depth, at the pair's mean pose.
        let tilted = |pan_deg: f32| {
            let mut o = with_ir(&obs(pan_deg, 12.0), 300.0, 1500.0);
            o.head.tilt_rad = -0.2;
            o
        };
        let a = tilted(40.0);
        t.update(&a, Some((0.02, 0.0)), dt);
        let mid_a = HeadAngles {
            tilt_rad: -0.1,
            ..a.head
        };
        let want = params.geometry.body_rotation_rad(mid_a, 0.02, 0.0, depth);
        assert!(
            (t.rotation_rad() - want).abs() < 1e-9,
            "{} {want}",
            t.rotation_rad()
        );
        // The head panned 1° right over the next pair: its part is taken out at the pair's mean
        // pose.
        let b = tilted(39.0);
        t.update(&b, Some((0.02, 0.0)), dt);
        let mid = HeadAngles {
            tilt_rad: -0.2,
            pan_rad: 0.5 * (a.head.pan_rad + b.head.pan_rad),
            nod_rad: 12f32.to_radians(),
        };
        let d_pan = (b.head.pan_rad - a.head.pan_rad) as f64;
        let second = params.geometry.body_rotation_rad(mid, 0.02, d_pan, depth);
        assert!((t.rotation_rad() - want - second).abs() < 1e-9);
        assert!(
            second > want,
            "a head panning right explains less of the scene's motion"
        );
    }

    #[test]
    fn a_refused_pair_extrapolates_the_last_rate_halving_it_and_holds_the_body() {
        let mut t = following(40.0, TurnParams::default());
        let dt = 1.0 / 30.0;
        let c = t.update(&obs(40.0, 12.0), Some((0.02, 0.0)), dt);
        assert!(c.walk.turn > 0.0);
        let rate = t.rotation_rad() / dt;
        // A pair with no time between its frames measures a rotation, not a rate.
        t.update(&obs(40.0, 12.0), Some((0.01, 0.0)), 0.0);
        let measured = t.rotation_rad();
        let c = t.update(&obs(40.0, 12.0), None, 0.05);
        assert_eq!(c.walk, WalkCommand::STOP);
        assert_eq!(t.extrapolated_pairs(), 1);
        assert!((t.rotation_rad() - measured - rate * 0.05).abs() < 1e-9);
        let before = t.rotation_rad();
        t.update(&obs(40.0, 12.0), None, 0.05);
        assert_eq!(t.extrapolated_pairs(), 2);
        assert!((t.rotation_rad() - before - 0.5 * rate * 0.05).abs() < 1e-9);
        // An estimate again: the body turns again, the count stays.
        let c = t.update(&obs(40.0, 12.0), Some((0.02, 0.0)), dt);
        assert!(c.walk.turn > 0.0);
        assert_eq!(t.extrapolated_pairs(), 2);
    }

    #[test]
    fn the_nod_counters_the_vertical_image_motion_within_its_range() {
        let dt = 1.0 / 30.0;
        let nod0 = ViewingPose::turning().nod_rad;
        // The scene moved down by 0.01 rad while the nod encoder stayed: nod down by as much.
        let mut t = following(40.0, TurnParams::default());
        let c = t.update(&obs(40.0, 12.0), Some((0.0, 0.01)), dt);
        assert!(
            (angles(&c).2 - (nod0 - 0.01)).abs() < 1e-4,
            "{:?}",
            angles(&c)
        );
        // The nod itself moved by as much as the scene did: nothing left to counter.
        let mut t = following(40.0, TurnParams::default());
        let moved = obs(40.0, 12.0 + 0.01f32.to_degrees());
        t.update(&obs(40.0, 12.0), Some((0.0, 0.0)), dt);
        let c = t.update(&moved, Some((0.0, 0.01)), dt);
        assert!((angles(&c).2 - nod0).abs() < 1e-4, "{:?}", angles(&c));
        // Clamped to the joint's range.
        let mut t = following(40.0, TurnParams::default());
        let c = t.update(&obs(40.0, 12.0), Some((0.0, 2.0)), dt);
        assert!(
            (angles(&c).2 - HEAD_NOD_RANGE_RAD.0).abs() < 1e-4,
            "{:?}",
            angles(&c)
        );
        // Off: the nod holds the viewing pose.
        let params = TurnParams {
            nod_compensation: false,
            ..Default::default()
        };
        let mut t = following(40.0, params);
        let c = t.update(&obs(40.0, 12.0), Some((0.0, 0.01)), dt);
        assert!((angles(&c).2 - nod0).abs() < 1e-4, "{:?}", angles(&c));
    }

    #[test]
    fn the_head_lead_waits_for_every_joint() {
        let mut t = TurnController::new(
            30f64.to_radians(),
            TurnParams::default(),
            ViewingPose::turning(),
        );
        for (pan, nod, tilt) in [(28.5, 12.0, 0.0), (30.0, 13.5, 0.0), (30.0, 12.0, -1.5)] {
            let mut o = obs(pan, nod);
            o.head.tilt_rad = f32::to_radians(tilt);
            let c = t.update(&o, None, 1.0 / 30.0);
            assert_eq!(t.phase(), TurnPhase::HeadLead, "{pan} {nod} {tilt}");
            assert_eq!(c.walk, WalkCommand::STOP);
            assert!((angles(&c).1 - 30f32.to_radians()).abs() < 1e-4);
        }
        let mut o = obs(29.5, 12.5);
        o.head.tilt_rad = (-0.5f32).to_radians();
        t.update(&o, None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
    }

    #[test]
    fn settled_means_strictly_within_the_tolerance() {
        // Binary fractions, so that each joint's distance to its target is exactly 0.125 rad.
        let params = TurnParams {
            head_settled_rad: 0.125,
            ..Default::default()
        };
        let pose = ViewingPose {
            tilt_rad: 0.0,
            nod_rad: 0.25,
        };
        let at = |tilt_rad: f32, pan_rad: f32, nod_rad: f32| {
            let mut o = obs(0.0, 0.0);
            o.head = HeadAngles {
                tilt_rad,
                pan_rad,
                nod_rad,
            };
            o
        };
        for o in [
            at(0.0, 0.625, 0.25),
            at(0.0, 0.5, 0.375),
            at(-0.125, 0.5, 0.25),
        ] {
            let mut t = TurnController::new(0.5, params, pose);
            t.update(&o, None, 1.0 / 30.0);
            assert_eq!(t.phase(), TurnPhase::HeadLead, "{:?}", o.head);
        }
        let mut t = TurnController::new(0.5, params, pose);
        t.update(&at(-0.0625, 0.5625, 0.3125), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
        // A pose with the neck tilted: the tilt is measured from it.
        let leaning = ViewingPose {
            tilt_rad: -0.25,
            nod_rad: 0.25,
        };
        let mut t = TurnController::new(0.5, params, leaning);
        t.update(&at(-0.25, 0.5, 0.25), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
    }

    #[test]
    fn the_body_turns_with_the_pan_at_least_at_the_least_command() {
        let dt = 1.0 / 30.0;
        let p = TurnParams::default();
        // Turn ∝ pan (full speed from 45°): the head holding 22.5° is half speed.
        let mut t = following(22.5, p);
        let c = t.update(&obs(22.5, 12.0), Some((0.0, 0.0)), dt);
        assert!((c.walk.turn - 0.5).abs() < 1e-4, "{:?}", c.walk);
        assert_eq!((c.walk.forward, c.walk.strafe), (0.0, 0.0));
        // The last degree: a head nearly centred still turns the body at min_turn, towards the
        // target, on either side.
        for target in [1.0, -1.0] {
            let mut t = following(target, p);
            let c = t.update(&obs(target as f32, 12.0), Some((0.0, 0.0)), dt);
            assert!(
                (c.walk.turn - target as f32 * p.min_turn).abs() < 1e-6,
                "{:?}",
                c.walk
            );
        }
    }

    #[test]
    fn the_pan_target_leads_the_remaining_turn_by_a_frame_of_the_rate() {
        let dt = 1.0 / 30.0;
        let mut t = following(40.0, TurnParams::default());
        let c = t.update(&obs(40.0, 12.0), Some((0.02, 0.0)), dt);
        let rate = t.rotation_rad() / dt;
        let want = 40f64.to_radians() - t.rotation_rad() - rate * dt;
        assert!(
            (angles(&c).1 as f64 - want).abs() < 1e-4,
            "{:?} {want}",
            angles(&c)
        );
        // Beyond the clamp the head waits at ±80°.
        let mut t = following(170.0, TurnParams::default());
        let c = t.update(&obs(80.0, 12.0), Some((0.0, 0.0)), dt);
        assert!((angles(&c).1 - 80f32.to_radians()).abs() < 1e-4);
        let mut t = following(-170.0, TurnParams::default());
        let c = t.update(&obs(-80.0, 12.0), Some((0.0, 0.0)), dt);
        assert!((angles(&c).1 + 80f32.to_radians()).abs() < 1e-4);
    }

    #[test]
    fn aligned_centres_the_head_and_stays_stopped() {
        // A target within the tolerance is aligned as soon as the head lead ends.
        let mut t = TurnController::new(
            0.2f64.to_radians(),
            TurnParams::default(),
            ViewingPose::turning(),
        );
        let c = t.update(&obs(0.2, 12.0), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::Aligned);
        assert_eq!(c.walk, WalkCommand::STOP);
        let (_, pan, nod) = angles(&c);
        assert!(pan.abs() < 1e-6 && (nod - ViewingPose::turning().nod_rad).abs() < 1e-4);
        let c = t.update(&obs(0.0, 12.0), Some((0.3, 0.1)), 1.0 / 30.0);
        assert_eq!((t.phase(), c.walk), (TurnPhase::Aligned, WalkCommand::STOP));
        assert_eq!(t.rotation_rad(), 0.0);
        // Aligned means strictly within the tolerance: a target exactly at it is still turned.
        let params = TurnParams {
            tolerance_rad: 0.125,
            ..Default::default()
        };
        let mut t = TurnController::new(0.125, params, ViewingPose::turning());
        let mut o = obs(0.0, 12.0);
        o.head.pan_rad = 0.125;
        let c = t.update(&o, None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
        assert!(c.walk.turn > 0.0);
    }

    #[test]
    fn the_head_leads_then_the_body_follows_towards_it() {
        let mut t = TurnController::new(
            90f64.to_radians(),
            TurnParams::default(),
            ViewingPose::turning(),
        );
        let c = t.update(&obs(0.0, 12.0), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::HeadLead);
        assert_eq!(c.walk, WalkCommand::STOP);
        let (_, pan, _) = c.head.to_angles_rad();
        assert!((pan.to_degrees() - 80.0).abs() < 1e-3, "clamped lead {pan}");
        // Head arrived: the body turns left, towards it.
        let c = t.update(&obs(80.0, 12.0), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
        assert!(c.walk.turn > 0.99);
    }

    #[test]
    fn the_scene_moving_right_turns_the_head_right() {
        let mut t = TurnController::new(
            40f64.to_radians(),
            TurnParams::default(),
            ViewingPose::turning(),
        );
        t.update(&obs(40.0, 12.0), None, 1.0 / 30.0);
        assert_eq!(t.phase(), TurnPhase::BodyFollow);
        // The body turned left: the scene moved right by 2°.
        let c = t.update(&obs(40.0, 12.0), Some((2f32.to_radians(), 0.0)), 1.0 / 30.0);
        let (_, pan, _) = c.head.to_angles_rad();
        assert!(pan.to_degrees() < 39.0, "{}", pan.to_degrees());
        assert!(t.rotation_rad() > 0.0);
    }

    #[test]
    fn aligned_when_the_rotation_reaches_the_target() {
        let mut t = TurnController::new(
            (-10f64).to_radians(),
            TurnParams::default(),
            ViewingPose::turning(),
        );
        t.update(&obs(-10.0, 12.0), None, 1.0 / 30.0);
        for _ in 0..200 {
            // The scene moves left by 0.2° a pair (the body turns right; the head holds still).
            let c = t.update(
                &obs(-10.0, 12.0),
                Some(((-0.2f32).to_radians(), 0.0)),
                1.0 / 30.0,
            );
            if t.phase() == TurnPhase::Aligned {
                assert_eq!(c.walk, WalkCommand::STOP);
                break;
            }
            assert!(c.walk.turn < 0.0);
        }
        assert_eq!(t.phase(), TurnPhase::Aligned);
        assert!((t.rotation_rad().to_degrees() + 10.0).abs() < 0.3);
    }
}

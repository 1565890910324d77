//! The four actions of the learning (thesis §2.6): FORWARD = 0, BACKWARD = 1, LEFT = 2,
//! RIGHT = 3, each a closed-loop primitive of a fixed extent (0.3 m, 90° by default) that says
//! how it ended, and an open-loop variant of each for comparison.
//!
//! ```text
//!                 ┌────────── ActionRunner (a CommandSource: one decision per observation) ─────┐
//!  Observation ──▶│ vision (Table 2.2) ─▶ forward (Table 3.2) | turn (Table 3.4) ─▶ veto (IR) ──│──▶ walk, head
//!                 │ odometry (commanded velocity) ─▶ extent reached?  timeouts, lost lock       │
//!                 └──────────────────────────────────────────────────────────────────────────────┘
//!
//!   FORWARD/BACKWARD   walk ─────────────▶ stopping ─▶ completed
//!   LEFT/RIGHT         head_lead ─▶ body_follow ─▶ aligned ─▶ completed
//!   open loop          walk | turn (the nominal command for the nominal time) ─▶ stopping
//!   any time           vetoed | timed_out | lost_lock (the robot is stopped, then the action ends)
//! ```
//!
//! The runner sees only what the [`Robot`](crate::robot::Robot) interface carries: the
//! observation's camera frame, head encoders, IR and timestamp. Time is the observations'
//! timestamps, so the same runner drives the simulator, the fake robot in lockstep and a
//! free-running real robot. An action ends with the robot stopped: after the final command the
//! runner waits until the walk has ramped down (by the odometry's model of the walk), then
//! returns `None`.
//!
//! - FORWARD's extent is measured as the robot would: by odometry (integrated commanded
//!   velocity, [`super::WalkOdometry`]); there is no ground truth on a real robot.
//! - `lost_lock`: no usable visual estimate (vanishing point when walking, steering while the
//!   body follows the head) for `lost_lock_s`, e.g. in a world without texture.
//! - `vetoed`: the collision veto refused a forward command ([`super::CollisionVeto`]); only
//!   FORWARD walks forward, so only FORWARD is ever vetoed.
//! - `timed_out`: the action took longer than `timeout_base_s + timeout_factor × nominal`.
//!
//! As a [`CommandSource`] the runner names one extra `trajectory.csv` column, `phase`: a row's
//! phase is the one in which the command in force during the frame interval that ends at the
//! row was decided (as the row's `cmd_*` columns; row 0, before any command, shows the first
//! phase), so a turn's rows read `head_lead`, …, `body_follow`, …, `aligned`; its `outcome` is
//! `summary.json`'s.

use serde::{Deserialize, Serialize};

use crate::recording::{CommandSource, Commands};
use crate::robot::{CAMERA_FRAME_PERIOD_MS, HeadCommand, Observation, WalkCommand};
use crate::vision::{Estimate, Motion, VisionError, VisionModule, VisionParams};

use super::forward::{ForwardController, ForwardParams, WalkSense};
use super::geometry::ViewingPose;
use super::odometry::{NominalHold, OdometryParams, WalkOdometry, nominal_hold};
use super::turn::{TurnController, TurnParams, TurnPhase};
use super::veto::{CollisionVeto, VetoParams};

/// The actions of the learning, numbered as the thesis's §2.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Action {
    /// 0: walk forward (default 0.3 m).
    Forward = 0,
    /// 1: walk backward (default 0.3 m; never vetoed: the ERS-7 has no rear sensor).
    Backward = 1,
    /// 2: turn left, counter-clockwise (default 90°).
    Left = 2,
    /// 3: turn right, clockwise (default 90°).
    Right = 3,
}

impl Action {
    /// The four actions in their order.
    pub const ALL: [Action; 4] = [
        Action::Forward,
        Action::Backward,
        Action::Left,
        Action::Right,
    ];

    /// The action's number (FORWARD = 0 … RIGHT = 3).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action of a number.
    pub fn from_index(index: usize) -> Option<Action> {
        Action::ALL.get(index).copied()
    }

    /// The action's name, `FORWARD`, `BACKWARD`, `LEFT` or `RIGHT`.
    pub fn name(self) -> &'static str {
        match self {
            Action::Forward => "FORWARD",
            Action::Backward => "BACKWARD",
            Action::Left => "LEFT",
            Action::Right => "RIGHT",
        }
    }

    /// Whether the action is a turn (its extent an angle).
    pub fn is_turn(self) -> bool {
        matches!(self, Action::Left | Action::Right)
    }

    /// The default extent: 0.3 m for the walks, 90° (in radians) for the turns.
    pub fn default_extent(self) -> f64 {
        if self.is_turn() {
            std::f64::consts::FRAC_PI_2
        } else {
            0.3
        }
    }
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How an action ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The extent was covered (by odometry, or by the turn's estimate).
    Completed,
    /// The collision veto stopped a forward walk.
    Vetoed,
    /// The action took too long.
    TimedOut,
    /// No usable visual estimate for too long.
    LostLock,
}

impl Outcome {
    /// The outcome's name in `summary.json`: `completed`, `vetoed`, `timed_out`, `lost_lock`.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Vetoed => "vetoed",
            Outcome::TimedOut => "timed_out",
            Outcome::LostLock => "lost_lock",
        }
    }
}

/// Closed loop (vision feedback) or open loop (the nominal command for the nominal time).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopMode {
    /// Vision feedback: Tables 3.2 and 3.4.
    Closed,
    /// No vision: the command that covers the extent on the nominal walk, held that long.
    Open,
}

/// A phase of an action, as the `phase` column of `trajectory.csv` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Walking (forward or backward).
    Walk,
    /// Turning in place on the nominal command (open loop).
    Turn,
    /// The head points to the target; the body stands (Figure 2.7, step 1).
    HeadLead,
    /// The body turns towards the head while the head compensates (step 2).
    BodyFollow,
    /// Head and body aligned, the robot stopped (step 3).
    Aligned,
    /// The extent is reached; the walk ramps down.
    Stopping,
    /// The veto stopped the walk.
    Vetoed,
    /// Too long: stopped.
    TimedOut,
    /// No usable estimate: stopped.
    LostLock,
}

impl Phase {
    /// The phase's name in `trajectory.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Walk => "walk",
            Phase::Turn => "turn",
            Phase::HeadLead => "head_lead",
            Phase::BodyFollow => "body_follow",
            Phase::Aligned => "aligned",
            Phase::Stopping => "stopping",
            Phase::Vetoed => "vetoed",
            Phase::TimedOut => "timed_out",
            Phase::LostLock => "lost_lock",
        }
    }
}

/// Everything an action is configured by.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionParams {
    /// The vision module (default: the thesis's estimators, with the average of the last
    /// h = 20 vanishing points: one gait period of 0.67 s at 30 fps, the multiple of the 10.05
    /// frames per step that Table 2.2 asks for).
    pub vision: VisionParams,
    /// Table 3.2.
    pub forward: ForwardParams,
    /// Table 3.4.
    pub turn: TurnParams,
    /// The collision veto.
    pub veto: VetoParams,
    /// The walk the odometry and the open-loop actions assume.
    pub odometry: OdometryParams,
    /// The head pose the walks look through (default: all joints 0, the camera along the
    /// body's axis; see [`ViewingPose::walking`]).
    pub walk_pose: ViewingPose,
    /// The head pose the turns start from (default: the camera levelled on the default 12°
    /// body pitch, [`ViewingPose::turning`]; `experiments::action_params_for_world` levels it
    /// on the world's pitch with [`ViewingPose::level`]).
    pub turn_pose: ViewingPose,
    /// `lost_lock` after this long without a usable estimate (default: 1 s, 30 frames).
    pub lost_lock_s: f64,
    /// Walking, the vision starts once the head is in its pose and the walk has reached its
    /// speed (by odometry: within 5 %), and its estimates steer only after this long (default:
    /// 0.67 s, one gait period): before, the flow of a slow walk is dominated by the gait's
    /// sway, and the average (or the RANSAC baseline) would mix in the start.
    pub warmup_s: f64,
    /// Timeout: this (default: 3 s) …
    pub timeout_base_s: f64,
    /// … plus this many times the nominal duration of the action (default: 3).
    pub timeout_factor: f64,
    /// The open-loop walk's command (default: 1, full speed, as the closed loop walks).
    pub open_loop_walk: f32,
    /// The open-loop turn's command (default: 0.5, 1.0 rad/s, about the closed loop's mean
    /// rate over a 90° turn).
    pub open_loop_turn: f32,
    /// The final phase lasts at least this long (default: 0.1 s), and until the walk has
    /// ramped down.
    pub settle_s: f64,
}

impl Default for ActionParams {
    fn default() -> Self {
        let mut vision = VisionParams::default();
        vision.vanishing_point.history_len = 20;
        Self {
            vision,
            forward: ForwardParams::default(),
            turn: TurnParams::default(),
            veto: VetoParams::default(),
            odometry: OdometryParams::default(),
            walk_pose: ViewingPose::walking(),
            turn_pose: ViewingPose::turning(),
            lost_lock_s: 1.0,
            warmup_s: 0.67,
            timeout_base_s: 3.0,
            timeout_factor: 3.0,
            open_loop_walk: 1.0,
            open_loop_turn: 0.5,
            settle_s: 0.1,
        }
    }
}

/// What an action did, for experiments and logs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionReport {
    /// How it ended (`None` while it runs).
    pub outcome: Option<Outcome>,
    /// Observations the runner decided on.
    pub decisions: u32,
    /// Distance by odometry (metres, > 0 forward).
    pub odometry_m: f64,
    /// The turn's estimated body rotation (radians; 0 for walks and open loop).
    pub estimated_rotation_rad: f64,
    /// Frames with a usable visual estimate.
    pub estimates: u32,
    /// Frames where the vision ran and gave none (refused or nothing to compare with).
    pub refusals: u32,
}

/// Runs one action on observations, as a [`CommandSource`] for [`crate::recording::drive`].
#[derive(Debug)]
pub struct ActionRunner {
    action: Action,
    extent: f64,
    mode: LoopMode,
    params: ActionParams,
    vision: Option<VisionModule>,
    forward: ForwardController,
    turn: Option<TurnController>,
    veto: CollisionVeto,
    odometry: WalkOdometry,
    hold: NominalHold,
    phase: Phase,
    outcome: Option<Outcome>,
    /// Set once the final phase has lasted long enough: the next observation ends the action.
    last_timestamp_ms: Option<u32>,
    elapsed_s: f64,
    final_s: f64,
    since_estimate_s: f64,
    /// Seconds the vision has run at speed (walking), `None` before it starts.
    seeing_s: Option<f64>,
    sent_walk: Option<WalkCommand>,
    sent_head: Option<HeadCommand>,
    counts: Counts,
    /// Wall-clock seconds in the vision step (a profile, never a decision's input).
    vision_s: f64,
}

/// The counts of [`ActionReport`]; the rest of it is derived from the runner's state.
#[derive(Debug, Clone, Copy, Default)]
struct Counts {
    decisions: u32,
    estimates: u32,
    refusals: u32,
}

impl ActionRunner {
    /// An action of `extent` (metres for walks, radians for turns; the sign is the action's, so
    /// only the magnitude counts) in `mode`.
    pub fn new(
        action: Action,
        extent: f64,
        mode: LoopMode,
        params: ActionParams,
    ) -> Result<Self, VisionError> {
        let extent = extent.abs();
        let vision = match mode {
            LoopMode::Closed => Some(VisionModule::new(params.vision.clone())?),
            LoopMode::Open => None,
        };
        let sense = if action == Action::Backward {
            WalkSense::Backward
        } else {
            WalkSense::Forward
        };
        let signed_turn = match action {
            Action::Left => extent,
            Action::Right => -extent,
            _ => 0.0,
        };
        let turn = (action.is_turn() && mode == LoopMode::Closed)
            .then(|| TurnController::new(signed_turn, params.turn, params.turn_pose));
        let o = &params.odometry;
        let frame_s = CAMERA_FRAME_PERIOD_MS / 1000.0;
        let hold = if action.is_turn() {
            nominal_hold(
                extent,
                o.max_turn_rad_per_s,
                o.turn_accel_rad_per_s2,
                params.open_loop_turn,
                frame_s,
            )
        } else {
            let max = if action == Action::Backward {
                o.max_backward_m_per_s
            } else {
                o.max_forward_m_per_s
            };
            nominal_hold(
                extent,
                max,
                o.accel_m_per_s2,
                params.open_loop_walk,
                frame_s,
            )
        };
        let phase = match (action.is_turn(), mode) {
            (false, _) => Phase::Walk,
            (true, LoopMode::Closed) => Phase::HeadLead,
            (true, LoopMode::Open) => Phase::Turn,
        };
        Ok(Self {
            action,
            extent,
            mode,
            forward: ForwardController::new(params.forward, sense),
            turn,
            veto: CollisionVeto::new(params.veto),
            odometry: WalkOdometry::new(params.odometry),
            hold,
            phase,
            outcome: None,
            last_timestamp_ms: None,
            elapsed_s: 0.0,
            final_s: 0.0,
            since_estimate_s: 0.0,
            seeing_s: None,
            sent_walk: None,
            sent_head: None,
            counts: Counts::default(),
            vision_s: 0.0,
            vision,
            params,
        })
    }

    /// The action.
    pub fn action(&self) -> Action {
        self.action
    }

    /// The extent (metres or radians, unsigned).
    pub fn extent(&self) -> f64 {
        self.extent
    }

    /// Closed or open loop.
    pub fn mode(&self) -> LoopMode {
        self.mode
    }

    /// The phase of the last decision.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// How the action ended, once it has (its final phase may still be running).
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// What the action did so far.
    pub fn report(&self) -> ActionReport {
        ActionReport {
            outcome: self.outcome,
            decisions: self.counts.decisions,
            odometry_m: self.odometry.distance_m(),
            estimated_rotation_rad: self.turn.as_ref().map_or(0.0, |t| t.rotation_rad()),
            estimates: self.counts.estimates,
            refusals: self.counts.refusals,
        }
    }

    /// Wall-clock seconds spent so far in the vision step (SURF, matching, the estimators): a
    /// profile for `summary.json`'s `timing`, read by nothing that decides.
    pub fn vision_seconds(&self) -> f64 {
        self.vision_s
    }

    /// The action's nominal duration: the open-loop hold (seconds).
    pub fn nominal_s(&self) -> f64 {
        self.hold.frames as f64 * CAMERA_FRAME_PERIOD_MS / 1000.0
    }

    /// Ends the action: stop, and `phase` until the walk has ramped down.
    fn finish(&mut self, outcome: Outcome, phase: Phase) -> WalkCommand {
        self.outcome = Some(outcome);
        self.phase = phase;
        self.final_s = 0.0;
        WalkCommand::STOP
    }

    /// The head pose the action looks through, centred.
    fn viewing_head(&self) -> HeadCommand {
        let pose = self.pose();
        HeadCommand::from_angles_rad(pose.tilt_rad, 0.0, pose.nod_rad)
    }

    /// The action's viewing pose.
    fn pose(&self) -> ViewingPose {
        if self.action.is_turn() {
            self.params.turn_pose
        } else {
            self.params.walk_pose
        }
    }

    /// Whether the head encoders have reached the viewing pose.
    fn head_in_pose(&self, observation: &Observation) -> bool {
        let tol = self.params.turn.head_settled_rad;
        let h = observation.head;
        h.pan_rad.abs() < tol
            && (h.nod_rad - self.pose().nod_rad).abs() < tol
            && (h.tilt_rad - self.pose().tilt_rad).abs() < tol
    }

    /// Runs the vision on the observation; `None` when it gives no estimate.
    fn see(&mut self, observation: &Observation, motion: Motion) -> Option<Estimate> {
        let vision = self.vision.as_mut()?;
        let started = std::time::Instant::now();
        let step = vision.step(observation, motion);
        self.vision_s += started.elapsed().as_secs_f64();
        match step {
            Ok(step) => match step.estimate {
                e @ (Estimate::Steering(_) | Estimate::Heading { .. }) => {
                    self.counts.estimates += 1;
                    Some(e)
                }
                _ => {
                    self.counts.refusals += 1;
                    None
                }
            },
            // No camera frame (a backend without one): nothing to see.
            Err(_) => {
                self.counts.refusals += 1;
                None
            }
        }
    }

    /// The speed from which a walk's vision starts (with the head in its pose): 95 % of the
    /// forward controller's command (m/s, unsigned).
    fn seeing_speed_m_per_s(&self) -> f64 {
        let command = self.forward.command();
        let max = if self.action == Action::Backward {
            self.params.odometry.max_backward_m_per_s
        } else {
            self.params.odometry.max_forward_m_per_s
        };
        0.95 * (command.forward.abs() as f64) * max
    }

    /// Whether the next decision may run the vision, and so read its frame's image: in closed
    /// loop, while the action runs, a turn always; a walk once it sees, or when the command in
    /// force could bring it to [`seeing_speed_m_per_s`](Self::seeing_speed_m_per_s) within two
    /// frames (the speed ramps monotonically towards the command, so a longer step errs towards
    /// a frame too many; the head's pose, the other condition, is left out likewise). The final
    /// phase (stopping, settling) never looks.
    fn may_see_next(&self) -> bool {
        if self.mode == LoopMode::Open || self.outcome.is_some() {
            return false;
        }
        if self.action.is_turn() || self.seeing_s.is_some() {
            return true;
        }
        let walk = self.sent_walk.unwrap_or(WalkCommand::STOP);
        let mut odometry = self.odometry.clone();
        odometry.advance(
            2.0 * CAMERA_FRAME_PERIOD_MS / 1000.0,
            walk.forward,
            walk.turn,
        );
        odometry.speed_m_per_s().abs() >= self.seeing_speed_m_per_s()
    }

    /// A decision of a closed-loop walk.
    fn walk_closed(&mut self, observation: &Observation, dt_s: f64) -> (WalkCommand, HeadCommand) {
        let head = self.viewing_head();
        if self.seeing_s.is_none() {
            let at_speed = self.odometry.speed_m_per_s().abs() >= self.seeing_speed_m_per_s();
            if at_speed && self.head_in_pose(observation) {
                self.seeing_s = Some(0.0);
            }
        } else if let Some(s) = self.seeing_s.as_mut() {
            *s += dt_s;
        }
        let ex = match self.seeing_s {
            Some(seeing) => {
                let motion = if self.action == Action::Backward {
                    Motion::Backward
                } else {
                    Motion::Forward
                };
                let ex = match self.see(observation, motion) {
                    Some(Estimate::Heading { ex_rad, .. }) => Some(ex_rad),
                    _ => None,
                };
                // The lock counts from the vision's start; its estimates steer after the warmup.
                if ex.is_some() {
                    self.since_estimate_s = 0.0;
                } else {
                    self.since_estimate_s += dt_s;
                }
                ex.filter(|_| seeing >= self.params.warmup_s)
            }
            None => None,
        };
        let command = self.forward.update(ex, dt_s);
        if self.since_estimate_s > self.params.lost_lock_s {
            return (self.finish(Outcome::LostLock, Phase::LostLock), head);
        }
        if self.odometry.should_stop(self.extent, frame_or(dt_s)) {
            return (self.finish(Outcome::Completed, Phase::Stopping), head);
        }
        (command, head)
    }

    /// A decision of a closed-loop turn.
    fn turn_closed(&mut self, observation: &Observation, dt_s: f64) -> (WalkCommand, HeadCommand) {
        let increments = match self.see(observation, Motion::Turn) {
            // The medians over the inliers (see `vision::steering`): robust to the far matches of a
            // repetitive texture, where Table 3.3's mean is not.
            Some(Estimate::Steering(s)) => Some((s.median_delta_ex_rad, s.median_delta_ey_rad)),
            _ => None,
        };
        let Some(turn) = self.turn.as_mut() else {
            return (WalkCommand::STOP, self.viewing_head());
        };
        let following = turn.phase() == TurnPhase::BodyFollow;
        let commands = turn.update(observation, increments, dt_s);
        if following && increments.is_none() {
            self.since_estimate_s += dt_s;
        } else {
            self.since_estimate_s = 0.0;
        }
        match turn.phase() {
            TurnPhase::Aligned => (
                self.finish(Outcome::Completed, Phase::Aligned),
                commands.head,
            ),
            _ if self.since_estimate_s > self.params.lost_lock_s => (
                self.finish(Outcome::LostLock, Phase::LostLock),
                commands.head,
            ),
            phase => {
                self.phase = match phase {
                    TurnPhase::HeadLead => Phase::HeadLead,
                    _ => Phase::BodyFollow,
                };
                (commands.walk, commands.head)
            }
        }
    }

    /// A decision of an open-loop action: the planned command until its time is up.
    fn open(&mut self) -> (WalkCommand, HeadCommand) {
        let head = self.viewing_head();
        let frame_s = CAMERA_FRAME_PERIOD_MS / 1000.0;
        if self.elapsed_s >= self.nominal_s() - 0.5 * frame_s {
            return (self.finish(Outcome::Completed, Phase::Stopping), head);
        }
        let m = self.hold.magnitude;
        let command = match self.action {
            Action::Forward => WalkCommand::new(m, 0.0, 0.0),
            Action::Backward => WalkCommand::new(-m, 0.0, 0.0),
            Action::Left => WalkCommand::new(0.0, 0.0, m),
            Action::Right => WalkCommand::new(0.0, 0.0, -m),
        };
        (command, head)
    }

    /// The commands to send: each when it changed (the drive loop keeps the walk alive,
    /// [`crate::recording::KEEP_ALIVE_MS`]).
    fn emit(&mut self, walk: WalkCommand, head: HeadCommand) -> Commands {
        let mut out = Commands::default();
        if self.sent_walk != Some(walk) {
            out.walk = Some(walk);
            self.sent_walk = Some(walk);
        }
        if self.sent_head != Some(head) {
            out.head = Some(head);
            self.sent_head = Some(head);
        }
        out
    }

    /// One decision (see [`CommandSource::next_commands`]).
    fn decide(&mut self, observation: &Observation) -> Option<Commands> {
        let dt_ms = match self.last_timestamp_ms {
            Some(t) => observation.timestamp_ms.wrapping_sub(t),
            None => 0,
        };
        let dt_s = dt_ms as f64 / 1000.0;
        self.last_timestamp_ms = Some(observation.timestamp_ms);
        self.elapsed_s += dt_s;
        // What the robot executed since the last observation.
        let in_force = self.sent_walk.unwrap_or(WalkCommand::STOP);
        self.odometry.advance(dt_s, in_force.forward, in_force.turn);

        if self.outcome.is_some() {
            self.final_s += dt_s;
            let still = self.odometry.speed_m_per_s() == 0.0
                && self.odometry.turn_rate_rad_per_s().abs() < 1e-9;
            if still && self.final_s >= self.params.settle_s {
                return None;
            }
            let head = self.sent_head.unwrap_or_else(|| self.viewing_head());
            return Some(self.emit(WalkCommand::STOP, head));
        }
        self.counts.decisions += 1;

        let (mut walk, head) = match (self.mode, self.action.is_turn()) {
            (LoopMode::Open, _) => self.open(),
            (LoopMode::Closed, false) => self.walk_closed(observation, dt_s),
            (LoopMode::Closed, true) => self.turn_closed(observation, dt_s),
        };
        if self.outcome.is_none() {
            if self.elapsed_s
                > self.params.timeout_base_s + self.params.timeout_factor * self.nominal_s()
            {
                walk = self.finish(Outcome::TimedOut, Phase::TimedOut);
            } else if self.veto.check(observation, walk).is_some() {
                walk = self.finish(Outcome::Vetoed, Phase::Vetoed);
            }
        }
        Some(self.emit(walk, head))
    }
}

/// The time step, or a camera frame where none has passed yet.
fn frame_or(dt_s: f64) -> f64 {
    if dt_s > 0.0 {
        dt_s
    } else {
        CAMERA_FRAME_PERIOD_MS / 1000.0
    }
}

impl CommandSource for ActionRunner {
    fn next_commands(&mut self, observation: &Observation) -> Option<Commands> {
        self.decide(observation)
    }

    fn extra_columns(&self) -> &[&'static str] {
        &["phase"]
    }

    fn extra_values(&self) -> Vec<&str> {
        vec![self.phase.as_str()]
    }

    fn outcome(&self) -> Option<String> {
        self.outcome.map(|o| o.as_str().to_string())
    }

    fn needs_image(&self) -> bool {
        self.may_see_next()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{HeadAngles, IrReadings};

    fn obs(frame: u32, near_mm: f32) -> Observation {
        Observation {
            frame,
            timestamp_ms: (frame as f64 * CAMERA_FRAME_PERIOD_MS).round() as u32,
            head: HeadAngles::default(),
            ir: IrReadings {
                near_mm,
                far_mm: 1500.0,
                chest_mm: 200.0,
            },
            accel_m_per_s2: [0.0, 0.0, -9.81],
            image: None,
        }
    }

    #[test]
    fn actions_are_numbered_as_the_thesis() {
        for (i, a) in Action::ALL.iter().enumerate() {
            assert_eq!(a.index(), i);
            assert_eq!(Action::from_index(i), Some(*a));
        }
        assert_eq!(Action::from_index(4), None);
        assert_eq!(Action::Left.name(), "LEFT");
    }

    #[test]
    fn an_open_loop_forward_holds_the_nominal_command_then_stops() {
        let mut r = ActionRunner::new(
            Action::Forward,
            0.3,
            LoopMode::Open,
            ActionParams::default(),
        )
        .unwrap();
        let first = r.next_commands(&obs(0, 500.0)).unwrap();
        let walk = first.walk.unwrap();
        assert!(walk.forward > 0.9 && walk.turn == 0.0);
        let mut k = 1;
        while r.outcome().is_none() {
            r.next_commands(&obs(k, 500.0)).unwrap();
            k += 1;
        }
        assert_eq!(r.outcome(), Some(Outcome::Completed));
        assert_eq!(r.phase(), Phase::Stopping);
        // 0.3 m at 0.16 m/s: 1.875 s.
        assert!(((k - 1) as f64 / 30.0 - 1.875).abs() < 0.05, "{k}");
        while r.next_commands(&obs(k, 500.0)).is_some() {
            k += 1;
        }
        assert!((r.report().odometry_m - 0.3).abs() < 0.01);
    }

    #[test]
    fn an_unchanged_walk_is_sent_once() {
        // 2 m open loop: the same command for ≈ 12 s; the drive loop re-sends it
        // (tests/control_walk_keepalive.rs).
        let mut r = ActionRunner::new(
            Action::Forward,
            2.0,
            LoopMode::Open,
            ActionParams::default(),
        )
        .unwrap();
        let sent: Vec<u32> = (0..200)
            .filter(|&k| r.next_commands(&obs(k, 500.0)).unwrap().walk.is_some())
            .collect();
        assert_eq!(sent, vec![0]);
    }

    #[test]
    fn a_closed_loop_walk_without_images_loses_its_lock() {
        let mut r = ActionRunner::new(
            Action::Forward,
            0.3,
            LoopMode::Closed,
            ActionParams::default(),
        )
        .unwrap();
        let mut k = 0;
        while r.outcome().is_none() {
            r.next_commands(&obs(k, 500.0)).unwrap();
            k += 1;
        }
        assert_eq!(r.outcome(), Some(Outcome::LostLock));
        // The walk reaches its speed in ≈ 0.3 s, then the vision has 1 s to see something.
        assert!((38..=46).contains(&k), "{k}");
        assert!(r.report().refusals >= 30);
    }

    #[test]
    fn a_wall_ahead_vetoes_forward_but_not_backward() {
        let params = ActionParams::default();
        let mut r =
            ActionRunner::new(Action::Forward, 0.3, LoopMode::Open, params.clone()).unwrap();
        r.next_commands(&obs(0, 100.0)).unwrap();
        assert_eq!(r.outcome(), Some(Outcome::Vetoed));
        let mut r = ActionRunner::new(Action::Backward, 0.3, LoopMode::Open, params).unwrap();
        let c = r.next_commands(&obs(0, 100.0)).unwrap();
        assert!(r.outcome().is_none());
        assert!(c.walk.unwrap().forward < 0.0);
    }
}

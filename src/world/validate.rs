//! Semantic checks of a parsed world, each failure named by its field path (`walls[3].end`).
//!
//! The parser already refused syntax, type, missing and unknown fields (with line and column);
//! these checks refuse worlds that parse but cannot be simulated or rendered: non-finite numbers,
//! negative sizes, walls outside the plot, a start pose inside (or within its random perturbation
//! of) a wall, impossible camera intrinsics, a physics step that does not divide the camera
//! period, noise with a negative σ.

use super::geometry::Wall;
use super::{IrSensor, Texture, World};

/// A failed check: which field, and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct InvalidField {
    /// Path of the offending field, e.g. `walls[3].end`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

type Check = Result<(), InvalidField>;

/// The camera period every physics configuration must divide into whole steps (1/30 s).
const CAMERA_PERIOD_S: f64 = 1.0 / 30.0;
/// Longest physics step accepted: the walk's contacts need small steps (1/60 s).
const MAX_TIMESTEP_S: f64 = 1.0 / 60.0;
/// Most physics steps per camera frame accepted (a step of at least 33 µs).
const MAX_STEPS_PER_FRAME: u32 = 1000;
/// Largest extent accepted for anything in the world (metres): keeps f32 physics meaningful.
const MAX_EXTENT_M: f64 = 100.0;
/// Slack for "inside the plot" comparisons (metres).
const EPS_M: f64 = 1e-9;

pub(super) fn validate(w: &World) -> Check {
    if w.name.trim().is_empty() {
        return fail("name", "must not be empty");
    }
    plot(w)?;
    for (i, wall) in w.walls.iter().enumerate() {
        self::wall(w, i, wall)?;
    }
    goal(w)?;
    workspace(w)?;
    robot(w)?;
    start(w)?;
    cameras(w)?;
    lighting(w)?;
    surroundings(w)?;
    occluders(w)?;
    walk(w)?;
    head(w)?;
    sensors(w)?;
    physics(w)?;
    tracker(w)?;
    reward(w)?;
    Ok(())
}

fn plot(w: &World) -> Check {
    extent("plot.length_m", w.plot.length_m)?;
    extent("plot.width_m", w.plot.width_m)?;
    non_negative("plot.plot_height_m", w.plot.plot_height_m)?;
    at_most("plot.plot_height_m", w.plot.plot_height_m, MAX_EXTENT_M)?;
    texture("plot.texture", &w.plot.texture)
}

fn wall(w: &World, i: usize, wall: &Wall) -> Check {
    let f = |name: &str| format!("walls[{i}].{name}");
    point(&f("start"), wall.start)?;
    point(&f("end"), wall.end)?;
    positive(&f("thickness_m"), wall.thickness_m)?;
    at_most(&f("thickness_m"), wall.thickness_m, MAX_EXTENT_M)?;
    positive(&f("height_m"), wall.height_m)?;
    at_most(&f("height_m"), wall.height_m, MAX_EXTENT_M)?;
    let (hx, hy) = half_plot(w);
    for (name, p) in [("start", wall.start), ("end", wall.end)] {
        if !inside_plot(w, p) {
            return fail(
                &f(name),
                format!(
                    "({}, {}) lies outside the plot (x in ±{hx} m, y in ±{hy} m)",
                    p.0, p.1
                ),
            );
        }
    }
    if wall.length_m() < 1e-6 {
        return fail(
            &f("end"),
            "equals the start: a wall needs two distinct ends",
        );
    }
    texture(&f("texture"), &wall.texture)
}

fn goal(w: &World) -> Check {
    finite("goal.x_m", w.goal.x_m)?;
    finite("goal.y_m", w.goal.y_m)?;
    finite("goal.yaw_deg", w.goal.yaw_rad)?;
    positive("goal.size_m", w.goal.size_m)?;
    if w.goal.cells == 0 || w.goal.cells > 64 {
        return fail(
            "goal.cells",
            format!("must be 1 to 64, got {}", w.goal.cells),
        );
    }
    if !inside_plot(w, (w.goal.x_m, w.goal.y_m)) {
        return fail(
            "goal",
            format!(
                "the goal's centre ({}, {}) lies outside the plot",
                w.goal.x_m, w.goal.y_m
            ),
        );
    }
    Ok(())
}

fn workspace(w: &World) -> Check {
    let ws = &w.workspace;
    for (name, v) in [
        ("workspace.min_x_m", ws.min_x_m),
        ("workspace.max_x_m", ws.max_x_m),
        ("workspace.min_y_m", ws.min_y_m),
        ("workspace.max_y_m", ws.max_y_m),
    ] {
        finite(name, v)?;
        at_most(name, v.abs(), MAX_EXTENT_M)?;
    }
    if ws.max_x_m <= ws.min_x_m {
        return fail(
            "workspace.max_x_m",
            format!("must exceed min_x_m ({}), got {}", ws.min_x_m, ws.max_x_m),
        );
    }
    if ws.max_y_m <= ws.min_y_m {
        return fail(
            "workspace.max_y_m",
            format!("must exceed min_y_m ({}), got {}", ws.min_y_m, ws.max_y_m),
        );
    }
    Ok(())
}

fn robot(w: &World) -> Check {
    let r = &w.robot;
    positive("robot.length_m", r.length_m)?;
    at_most("robot.length_m", r.length_m, 2.0)?;
    positive("robot.width_m", r.width_m)?;
    at_most("robot.width_m", r.width_m, 2.0)?;
    positive("robot.trunk_height_m", r.trunk_height_m)?;
    positive("robot.mass_kg", r.mass_kg)?;
    at_most("robot.mass_kg", r.mass_kg, 1000.0)?;
    positive("robot.body_height_m", r.body_height_m)?;
    at_most("robot.body_height_m", r.body_height_m, 2.0)?;
    if r.trunk_height_m / 2.0 >= r.body_height_m {
        return fail(
            "robot.trunk_height_m",
            format!(
                "half the trunk ({} m) must stay above the floor at body_height_m {} m",
                r.trunk_height_m / 2.0,
                r.body_height_m
            ),
        );
    }
    angle_within("robot.body_pitch_deg", r.body_pitch_rad, 45.0)?;
    finite("robot.footprint_center_x_m", r.footprint_center_x_m)?;
    if r.footprint_center_x_m.abs() >= r.length_m / 2.0 {
        return fail(
            "robot.footprint_center_x_m",
            format!(
                "the footprint must contain the body origin: |{}| must be below half the length ({} m)",
                r.footprint_center_x_m,
                r.length_m / 2.0
            ),
        );
    }
    let m = &r.marker;
    positive("robot.marker.red_size_m", m.red_size_m)?;
    positive("robot.marker.blue_size_m", m.blue_size_m)?;
    finite("robot.marker.red_offset_m", m.red_offset_m)?;
    finite("robot.marker.blue_offset_m", m.blue_offset_m)?;
    Ok(())
}

fn start(w: &World) -> Check {
    let s = &w.start;
    finite("start.x_m", s.x_m)?;
    finite("start.y_m", s.y_m)?;
    finite("start.yaw_deg", s.yaw_rad)?;
    non_negative("start.perturb_xy_m", s.perturb_xy_m)?;
    at_most("start.perturb_xy_m", s.perturb_xy_m, 1.0)?;
    non_negative("start.perturb_yaw_deg", s.perturb_yaw_rad)?;
    angle_within("start.perturb_yaw_deg", s.perturb_yaw_rad, 180.0)?;
    if !inside_plot(w, (s.x_m, s.y_m)) {
        return fail(
            "start",
            format!("({}, {}) lies outside the plot", s.x_m, s.y_m),
        );
    }
    if !w.workspace.contains(s.x_m, s.y_m) {
        return fail(
            "start",
            format!("({}, {}) lies outside the workspace", s.x_m, s.y_m),
        );
    }
    let footprint = Rect::footprint(w, s.x_m, s.y_m, s.yaw_rad);
    // Every perturbed pose lies within this margin of the nominal footprint: the shift, plus the
    // arc the farthest corner sweeps over the yaw range.
    let reach = libm::hypot(footprint.half.0, footprint.half.1) + footprint.center_offset_m;
    let margin = s.perturb_xy_m * std::f64::consts::SQRT_2 + reach * s.perturb_yaw_rad.min(1.0);
    for (i, wall) in w.walls.iter().enumerate() {
        let rect = Rect::wall(wall);
        if footprint.overlaps(&rect, 0.0) {
            return fail(
                "start",
                format!(
                    "the robot's footprint at ({}, {}) heading {:.1}° overlaps walls[{i}]",
                    s.x_m,
                    s.y_m,
                    s.yaw_rad.to_degrees()
                ),
            );
        }
        if footprint.overlaps(&rect, margin) {
            return fail(
                "start",
                format!(
                    "the robot's footprint can reach walls[{i}] within the start perturbation \
                     (±{} m, ±{:.1}°)",
                    s.perturb_xy_m,
                    s.perturb_yaw_rad.to_degrees()
                ),
            );
        }
    }
    Ok(())
}

fn cameras(w: &World) -> Check {
    let c = &w.robot_camera;
    pixels("robot_camera.width", c.width)?;
    pixels("robot_camera.height", c.height)?;
    positive("robot_camera.fx", c.fx)?;
    positive("robot_camera.fy", c.fy)?;
    finite("robot_camera.cx", c.cx)?;
    finite("robot_camera.cy", c.cy)?;
    if !(0.0..=c.width as f64).contains(&c.cx) {
        return fail(
            "robot_camera.cx",
            format!("must lie in the image (0 … {}), got {}", c.width, c.cx),
        );
    }
    if !(0.0..=c.height as f64).contains(&c.cy) {
        return fail(
            "robot_camera.cy",
            format!("must lie in the image (0 … {}), got {}", c.height, c.cy),
        );
    }
    if let Some(d) = &c.distortion
        && let Some(k) = d.iter().position(|v| !v.is_finite())
    {
        return fail(
            &format!("robot_camera.distortion[{k}]"),
            format!("must be finite, got {}", d[k]),
        );
    }
    let z = &w.zenith_camera;
    pixels("zenith_camera.width", z.width)?;
    pixels("zenith_camera.height", z.height)?;
    positive("zenith_camera.height_m", z.height_m)?;
    at_most("zenith_camera.height_m", z.height_m, MAX_EXTENT_M)?;
    let tallest = tallest_wall_m(w);
    if z.height_m <= tallest {
        return fail(
            "zenith_camera.height_m",
            format!(
                "must be above the tallest wall ({tallest} m), got {}",
                z.height_m
            ),
        );
    }
    let hfov_deg = z.hfov_rad.to_degrees();
    if !(hfov_deg.is_finite() && hfov_deg > 1.0 && hfov_deg < 170.0) {
        return fail(
            "zenith_camera.hfov_deg",
            format!("must lie between 1° and 170°, got {hfov_deg}"),
        );
    }
    Ok(())
}

fn lighting(w: &World) -> Check {
    let l = &w.lighting;
    non_negative("lighting.ambient", l.ambient)?;
    non_negative("lighting.directional", l.directional)?;
    let (x, y, z) = l.direction;
    for (name, v) in [("x", x), ("y", y), ("z", z)] {
        finite(&format!("lighting.direction.{name}"), v)?;
    }
    let n = (x * x + y * y + z * z).sqrt();
    if !(n > 1e-9 && n.is_finite()) {
        return fail("lighting.direction", "must be a non-zero vector");
    }
    let mut last = f64::NEG_INFINITY;
    for (i, change) in l.schedule.iter().enumerate() {
        non_negative(&format!("lighting.schedule[{i}].t_s"), change.t_s)?;
        non_negative(&format!("lighting.schedule[{i}].scale"), change.scale)?;
        if change.t_s < last {
            return fail(
                &format!("lighting.schedule[{i}].t_s"),
                format!("changes must be in time order ({} < {last})", change.t_s),
            );
        }
        last = change.t_s;
    }
    Ok(())
}

fn surroundings(w: &World) -> Check {
    let s = &w.surroundings;
    texture("surroundings.texture", &s.texture)?;
    positive("surroundings.room_half_size_m", s.room_half_size_m)?;
    at_most(
        "surroundings.room_half_size_m",
        s.room_half_size_m,
        MAX_EXTENT_M,
    )?;
    let (hx, hy) = half_plot(w);
    if s.room_half_size_m <= hx.max(hy) {
        return fail(
            "surroundings.room_half_size_m",
            format!(
                "the lab must be larger than the plot (half size {} m), got {}",
                hx.max(hy),
                s.room_half_size_m
            ),
        );
    }
    positive("surroundings.room_height_m", s.room_height_m)?;
    at_most("surroundings.room_height_m", s.room_height_m, MAX_EXTENT_M)
}

fn occluders(w: &World) -> Check {
    for (i, o) in w.occluders.iter().enumerate() {
        let f = |name: &str| format!("occluders[{i}].{name}");
        positive(&f("size_m.0"), o.size_m.0)?;
        positive(&f("size_m.1"), o.size_m.1)?;
        positive(&f("height_m"), o.height_m)?;
        if o.height_m >= w.zenith_camera.height_m {
            return fail(
                &f("height_m"),
                format!(
                    "must be below the zenith camera ({} m), got {}",
                    w.zenith_camera.height_m, o.height_m
                ),
            );
        }
        unit_interval(&f("grey"), o.grey)?;
        let mut last = f64::NEG_INFINITY;
        for (k, &(t, x, y)) in o.path.iter().enumerate() {
            let p = format!("occluders[{i}].path[{k}]");
            non_negative(&p, t)?;
            point(&p, (x, y))?;
            if t < last {
                return fail(
                    &p,
                    format!("waypoints must be in time order ({t} < {last})"),
                );
            }
            last = t;
        }
    }
    Ok(())
}

fn walk(w: &World) -> Check {
    let k = &w.walk;
    positive("walk.max_forward_m_per_s", k.max_forward_m_per_s)?;
    positive("walk.max_backward_m_per_s", k.max_backward_m_per_s)?;
    positive("walk.max_strafe_m_per_s", k.max_strafe_m_per_s)?;
    positive("walk.max_turn_deg_per_s", k.max_turn_rad_per_s)?;
    for (name, v) in [
        ("walk.max_forward_m_per_s", k.max_forward_m_per_s),
        ("walk.max_backward_m_per_s", k.max_backward_m_per_s),
        ("walk.max_strafe_m_per_s", k.max_strafe_m_per_s),
    ] {
        at_most(name, v, 5.0)?;
    }
    at_most("walk.max_turn_deg_per_s", k.max_turn_rad_per_s, 20.0)?;
    positive("walk.accel_m_per_s2", k.accel_m_per_s2)?;
    positive("walk.turn_accel_deg_per_s2", k.turn_accel_rad_per_s2)?;
    positive("walk.deadman_s", k.deadman_s)?;
    at_least("walk.gait_period_s", k.gait_period_s, 0.05)?;
    at_most("walk.gait_period_s", k.gait_period_s, 10.0)?;
    non_negative("walk.bob_m", k.bob_m)?;
    at_most("walk.bob_m", k.bob_m, 0.05)?;
    non_negative("walk.sway_m", k.sway_m)?;
    at_most("walk.sway_m", k.sway_m, 0.05)?;
    non_negative("walk.roll_deg", k.roll_rad)?;
    angle_within("walk.roll_deg", k.roll_rad, 20.0)?;
    let n = &w.walk_noise;
    non_negative(
        "walk_noise.yaw_rate_bias_deg_per_s",
        n.yaw_rate_bias_rad_per_s,
    )?;
    non_negative("walk_noise.turn_gain", n.turn_gain)?;
    non_negative("walk_noise.speed_gain", n.speed_gain)?;
    non_negative("walk_noise.step_speed", n.step_speed)?;
    non_negative("walk_noise.step_lateral_m", n.step_lateral_m)?;
    non_negative("walk_noise.step_yaw_deg", n.step_yaw_rad)?;
    for (name, v) in [
        (
            "walk_noise.yaw_rate_bias_deg_per_s",
            n.yaw_rate_bias_rad_per_s,
        ),
        ("walk_noise.turn_gain", n.turn_gain),
        ("walk_noise.speed_gain", n.speed_gain),
        ("walk_noise.step_speed", n.step_speed),
        ("walk_noise.step_lateral_m", n.step_lateral_m),
        ("walk_noise.step_yaw_deg", n.step_yaw_rad),
    ] {
        at_most(name, v, 1.0)?;
    }
    Ok(())
}

fn head(w: &World) -> Check {
    let h = &w.head;
    for (name, (lo, hi), hard_deg) in [
        ("head.tilt_range_deg", h.tilt_range_rad, (-90.0, 10.0)),
        ("head.pan_range_deg", h.pan_range_rad, (-95.0, 95.0)),
        ("head.nod_range_deg", h.nod_range_rad, (-20.0, 50.0)),
    ] {
        finite(name, lo)?;
        finite(name, hi)?;
        if lo > hi {
            return fail(
                name,
                format!(
                    "min ({:.1}°) exceeds max ({:.1}°)",
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            );
        }
        if lo > 0.0 || hi < 0.0 {
            return fail(
                name,
                "must contain 0° (the head starts straight ahead)".to_string(),
            );
        }
        if lo.to_degrees() < hard_deg.0 - 1e-9 || hi.to_degrees() > hard_deg.1 + 1e-9 {
            return fail(
                name,
                format!(
                    "must stay within the ERS-7's mechanics ({}° … {}°), got ({:.1}°, {:.1}°)",
                    hard_deg.0,
                    hard_deg.1,
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            );
        }
    }
    positive("head.tilt_speed_deg_per_s", h.tilt_speed_rad_per_s)?;
    positive("head.pan_speed_deg_per_s", h.pan_speed_rad_per_s)?;
    positive("head.nod_speed_deg_per_s", h.nod_speed_rad_per_s)
}

fn sensors(w: &World) -> Check {
    let s = &w.sensors;
    ir("sensors.near", &s.near)?;
    ir("sensors.far", &s.far)?;
    ir("sensors.chest", &s.chest)?;
    non_negative("sensors.accel_sigma_m_per_s2", s.accel_sigma_m_per_s2)?;
    at_most("sensors.accel_sigma_m_per_s2", s.accel_sigma_m_per_s2, 10.0)
}

fn ir(prefix: &str, s: &IrSensor) -> Check {
    let f = |name: &str| format!("{prefix}.{name}");
    non_negative(&f("min_mm"), s.min_mm)?;
    positive(&f("max_mm"), s.max_mm)?;
    at_most(&f("max_mm"), s.max_mm, 100_000.0)?;
    if s.max_mm <= s.min_mm {
        return fail(
            &f("max_mm"),
            format!("must exceed min_mm ({}), got {}", s.min_mm, s.max_mm),
        );
    }
    at_least(&f("period_s"), s.period_s, 0.001)?;
    at_most(&f("period_s"), s.period_s, 10.0)?;
    non_negative(&f("relative_sigma"), s.relative_sigma)?;
    at_most(&f("relative_sigma"), s.relative_sigma, 1.0)?;
    non_negative(&f("absolute_sigma_mm"), s.absolute_sigma_mm)?;
    at_most(&f("absolute_sigma_mm"), s.absolute_sigma_mm, 1000.0)
}

fn physics(w: &World) -> Check {
    let p = &w.physics;
    positive("physics.timestep_s", p.timestep_s)?;
    if p.timestep_s > MAX_TIMESTEP_S {
        return fail(
            "physics.timestep_s",
            format!(
                "must be at most 1/60 s for stable contacts, got {}",
                p.timestep_s
            ),
        );
    }
    if !(1..=MAX_STEPS_PER_FRAME).contains(&p.steps_per_frame) {
        return fail(
            "physics.steps_per_frame",
            format!(
                "must be 1 to {MAX_STEPS_PER_FRAME}, got {}",
                p.steps_per_frame
            ),
        );
    }
    let frame_s = p.timestep_s * p.steps_per_frame as f64;
    if (frame_s - CAMERA_PERIOD_S).abs() > 1e-9 {
        return fail(
            "physics.steps_per_frame",
            format!(
                "timestep_s × steps_per_frame must equal the camera period 1/30 s, got {} × {} = {frame_s} s",
                p.timestep_s, p.steps_per_frame
            ),
        );
    }
    Ok(())
}

// --- helpers --------------------------------------------------------------------------------

fn tracker(w: &World) -> Check {
    let t = &w.tracker;
    unit_interval("tracker.value_min", t.value_min)?;
    unit_interval("tracker.saturation_min", t.saturation_min)?;
    for (name, (a, b)) in [
        ("tracker.red_hue_deg", t.red_hue_rad),
        ("tracker.blue_hue_deg", t.blue_hue_rad),
    ] {
        angle_within(name, a, 360.0)?;
        angle_within(name, b, 360.0)?;
    }
    let (lo, hi) = t.area_ratio;
    positive("tracker.area_ratio", lo)?;
    if !(hi.is_finite() && hi > lo) {
        return fail(
            "tracker.area_ratio",
            format!("must be an increasing pair, got ({lo}, {hi})"),
        );
    }
    positive("tracker.spacing_tolerance", t.spacing_tolerance)?;
    at_most("tracker.spacing_tolerance", t.spacing_tolerance, 0.9)?;
    pixels("tracker.roi_width_px", t.roi_width_px)?;
    pixels("tracker.roi_height_px", t.roi_height_px)?;
    positive("tracker.uncertainty_growth_m", t.uncertainty_growth_m)?;
    non_negative("tracker.max_uncertainty_m", t.max_uncertainty_m)
}

fn reward(w: &World) -> Check {
    let r = &w.reward;
    positive("reward.goal_radius_m", r.goal_radius_m)?;
    non_negative("reward.distance_weight_per_m", r.distance_weight_per_m)?;
    non_negative("reward.heading_weight", r.heading_weight)?;
    non_negative("reward.distance_cap_m", r.distance_cap_m)?;
    if !(0.0..=1.0).contains(&r.potential_offset) {
        return fail(
            "reward.potential_offset",
            format!(
                "must lie in [0, 1] (so that every reward lies in [−1, 1]), got {}",
                r.potential_offset
            ),
        );
    }
    let most = r.distance_weight_per_m * r.distance_cap_m + r.heading_weight;
    if most > 1.0 + 1e-9 {
        return fail(
            "reward",
            format!(
                "distance_weight_per_m × distance_cap_m + heading_weight must be at most 1 (so that every reward lies in [−1, 1]), got {most}"
            ),
        );
    }
    Ok(())
}

fn fail(field: &str, message: impl Into<String>) -> Check {
    Err(InvalidField {
        field: field.to_string(),
        message: message.into(),
    })
}

fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        fail(field, format!("must be a finite number, got {v}"))
    }
}

fn positive(field: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be positive, got {v}"))
    }
}

fn non_negative(field: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be zero or positive, got {v}"))
    }
}

fn at_most(field: &str, v: f64, max: f64) -> Check {
    if v <= max {
        Ok(())
    } else {
        fail(field, format!("must be at most {max}, got {v}"))
    }
}

fn at_least(field: &str, v: f64, min: f64) -> Check {
    if v.is_finite() && v >= min {
        Ok(())
    } else {
        fail(field, format!("must be at least {min}, got {v}"))
    }
}

fn extent(field: &str, v: f64) -> Check {
    positive(field, v)?;
    at_most(field, v, MAX_EXTENT_M)
}

fn unit_interval(field: &str, v: f64) -> Check {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        fail(field, format!("must lie in [0, 1], got {v}"))
    }
}

/// `|angle| ≤ limit_deg` (the field is written in degrees).
fn angle_within(field: &str, rad: f64, limit_deg: f64) -> Check {
    let deg = rad.to_degrees();
    if deg.is_finite() && deg.abs() <= limit_deg {
        Ok(())
    } else {
        fail(field, format!("must lie within ±{limit_deg}°, got {deg}°"))
    }
}

fn pixels(field: &str, v: u32) -> Check {
    if (1..=8192).contains(&v) {
        Ok(())
    } else {
        fail(field, format!("must be 1 to 8192 pixels, got {v}"))
    }
}

fn point(field: &str, p: (f64, f64)) -> Check {
    if p.0.is_finite() && p.1.is_finite() {
        Ok(())
    } else {
        fail(
            field,
            format!("must be a finite point, got ({}, {})", p.0, p.1),
        )
    }
}

fn texture(field: &str, t: &Texture) -> Check {
    match t {
        Texture::Flat(g) => unit_interval(field, *g),
        Texture::File(p) if p.trim().is_empty() => fail(field, "the texture file name is empty"),
        _ => Ok(()),
    }
}

fn half_plot(w: &World) -> (f64, f64) {
    (w.plot.length_m / 2.0, w.plot.width_m / 2.0)
}

fn inside_plot(w: &World, p: (f64, f64)) -> bool {
    let (hx, hy) = half_plot(w);
    p.0.abs() <= hx + EPS_M && p.1.abs() <= hy + EPS_M
}

fn tallest_wall_m(w: &World) -> f64 {
    w.walls.iter().map(|wall| wall.height_m).fold(0.0, f64::max)
}

/// An oriented rectangle on the floor, for the start-pose check.
struct Rect {
    center: (f64, f64),
    /// Unit vector of the rectangle's first axis.
    axis: (f64, f64),
    /// Half extents along the first axis and the perpendicular one.
    half: (f64, f64),
    /// Distance of the centre from the pose it belongs to (the robot's footprint is ahead of
    /// its body origin).
    center_offset_m: f64,
}

impl Rect {
    /// The robot's footprint at a body pose (World::robot: length × width, its centre
    /// `footprint_center_x_m` ahead of the body origin).
    fn footprint(w: &World, x: f64, y: f64, yaw_rad: f64) -> Rect {
        let axis = (libm::cos(yaw_rad), libm::sin(yaw_rad));
        let off = w.robot.footprint_center_x_m;
        Rect {
            center: (x + off * axis.0, y + off * axis.1),
            axis,
            half: (w.robot.length_m / 2.0, w.robot.width_m / 2.0),
            center_offset_m: off.abs(),
        }
    }

    fn wall(wall: &Wall) -> Rect {
        let len = wall.length_m();
        let axis = (
            (wall.end.0 - wall.start.0) / len,
            (wall.end.1 - wall.start.1) / len,
        );
        Rect {
            center: (
                (wall.start.0 + wall.end.0) / 2.0,
                (wall.start.1 + wall.end.1) / 2.0,
            ),
            axis,
            half: (len / 2.0, wall.thickness_m / 2.0),
            center_offset_m: 0.0,
        }
    }

    /// Separating-axis test of two rectangles, the first grown by `margin` on every side.
    fn overlaps(&self, other: &Rect, margin: f64) -> bool {
        let d = (
            other.center.0 - self.center.0,
            other.center.1 - self.center.1,
        );
        let axes = [
            self.axis,
            (-self.axis.1, self.axis.0),
            other.axis,
            (-other.axis.1, other.axis.0),
        ];
        axes.iter().all(|&a| {
            let dist = (d.0 * a.0 + d.1 * a.1).abs();
            dist < self.radius_along(a) + margin + other.radius_along(a)
        })
    }

    /// Half the rectangle's extent projected on the unit vector `a`.
    fn radius_along(&self, a: (f64, f64)) -> f64 {
        let u = self.axis;
        let v = (-u.1, u.0);
        self.half.0 * (u.0 * a.0 + u.1 * a.1).abs() + self.half.1 * (v.0 * a.0 + v.1 * a.1).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(cx: f64, cy: f64, yaw: f64, hx: f64, hy: f64) -> Rect {
        Rect {
            center: (cx, cy),
            axis: (yaw.cos(), yaw.sin()),
            half: (hx, hy),
            center_offset_m: 0.0,
        }
    }

    #[test]
    fn rectangles_overlap_only_when_they_share_area() {
        let a = rect(0.0, 0.0, 0.0, 1.0, 0.5);
        assert!(a.overlaps(&rect(1.5, 0.0, 0.0, 0.6, 0.1), 0.0));
        assert!(!a.overlaps(&rect(1.7, 0.0, 0.0, 0.6, 0.1), 0.0));
        assert!(a.overlaps(&rect(1.7, 0.0, 0.0, 0.6, 0.1), 0.2));
        // A diamond whose corner points at the rectangle's corner but stays clear of it.
        let d = rect(1.0 + 0.5, 0.5 + 0.5, std::f64::consts::FRAC_PI_4, 0.5, 0.5);
        assert!(!a.overlaps(&d, 0.0));
    }
}

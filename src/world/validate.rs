//! Semantic checks of a parsed world: sizes, walls inside the plot, a start pose clear of walls.

use super::World;

/// A failed check: (field path, message).
pub(super) type Failure = (String, String);

pub(super) fn validate(w: &World) -> Result<(), Failure> {
    positive("plot.length_m", w.plot.length_m)?;
    positive("plot.width_m", w.plot.width_m)?;
    non_negative("plot.plot_height_m", w.plot.plot_height_m)?;
    let (hx, hy) = (w.plot.length_m / 2.0, w.plot.width_m / 2.0);
    let inside = |p: (f64, f64)| p.0.abs() <= hx + 1e-9 && p.1.abs() <= hy + 1e-9;
    for (i, wall) in w.walls.iter().enumerate() {
        positive(&format!("walls[{i}].thickness_m"), wall.thickness_m)?;
        positive(&format!("walls[{i}].height_m"), wall.height_m)?;
        if !inside(wall.start) {
            return Err((
                format!("walls[{i}].start"),
                format!("{:?} lies outside the plot (±{hx} m × ±{hy} m)", wall.start),
            ));
        }
        if !inside(wall.end) {
            return Err((
                format!("walls[{i}].end"),
                format!("{:?} lies outside the plot (±{hx} m × ±{hy} m)", wall.end),
            ));
        }
        if wall.length_m() <= 0.0 {
            return Err((
                format!("walls[{i}].end"),
                "a wall needs two distinct ends".to_string(),
            ));
        }
    }
    if !inside((w.start.x_m, w.start.y_m)) {
        return Err((
            "start".into(),
            "the start pose lies outside the plot".into(),
        ));
    }
    for (i, wall) in w.walls.iter().enumerate() {
        let clearance = wall.thickness_m / 2.0 + w.robot.width_m / 2.0;
        if segment_distance((w.start.x_m, w.start.y_m), wall.start, wall.end) < clearance {
            return Err((
                "start".into(),
                format!("the start pose is inside or against walls[{i}]"),
            ));
        }
    }
    positive("robot.mass_kg", w.robot.mass_kg)?;
    positive("robot.length_m", w.robot.length_m)?;
    positive("robot.width_m", w.robot.width_m)?;
    positive("physics.timestep_s", w.physics.timestep_s)?;
    if w.physics.steps_per_frame == 0 {
        return Err((
            "physics.steps_per_frame".into(),
            "must be at least 1".into(),
        ));
    }
    positive("robot_camera.fx", w.robot_camera.fx)?;
    positive("robot_camera.fy", w.robot_camera.fy)?;
    positive("zenith_camera.height_m", w.zenith_camera.height_m)?;
    Ok(())
}

fn positive(field: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field.to_string(), format!("must be positive, got {v}")))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("must be zero or positive, got {v}"),
        ))
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub(super) fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (abx, aby) = (b.0 - a.0, b.1 - a.1);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * abx + (p.1 - a.1) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * abx, a.1 + t * aby);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

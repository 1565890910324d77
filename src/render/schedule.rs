//! What changes with simulated time in the scene: the scripted light intensity and the moving
//! occluders.

use crate::world::{Lighting, Occluder};

/// The factor on all light at simulated time `t_s`: that of the latest change at or before
/// `t_s` (the last one listed wins a tie), 1 before the first.
pub fn light_scale_at(lighting: &Lighting, t_s: f64) -> f64 {
    let mut best: Option<(f64, f64)> = None;
    for change in &lighting.schedule {
        if change.t_s <= t_s && best.is_none_or(|(t, _)| change.t_s >= t) {
            best = Some((change.t_s, change.scale));
        }
    }
    best.map_or(1.0, |(_, scale)| scale)
}

/// Where an occluder is at `t_s`: its centre (x, y) in metres, linearly interpolated between
/// its waypoints; `None` outside their time span (and for a path without waypoints).
pub fn occluder_position_at(occluder: &Occluder, t_s: f64) -> Option<(f64, f64)> {
    let path = &occluder.path;
    let (first, last) = (path.first()?, path.last()?);
    if t_s < first.0 || t_s > last.0 {
        return None;
    }
    for w in path.windows(2) {
        let ((t0, x0, y0), (t1, x1, y1)) = (w[0], w[1]);
        if t_s >= t0 && t_s <= t1 {
            let f = if t1 > t0 { (t_s - t0) / (t1 - t0) } else { 0.0 };
            return Some((x0 + f * (x1 - x0), y0 + f * (y1 - y0)));
        }
    }
    Some((first.1, first.2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::LightChange;

    #[test]
    fn light_follows_the_latest_change() {
        let lighting = Lighting {
            schedule: vec![
                LightChange {
                    t_s: 2.0,
                    scale: 0.5,
                },
                LightChange {
                    t_s: 5.0,
                    scale: 1.5,
                },
            ],
            ..Default::default()
        };
        assert_eq!(light_scale_at(&lighting, 0.0), 1.0);
        assert_eq!(light_scale_at(&lighting, 2.0), 0.5);
        assert_eq!(light_scale_at(&lighting, 4.9), 0.5);
        assert_eq!(light_scale_at(&lighting, 7.0), 1.5);
    }

    #[test]
    fn occluders_move_along_their_path_and_leave() {
        let o = Occluder {
            size_m: (0.4, 0.3),
            height_m: 1.5,
            grey: 0.25,
            path: vec![(1.0, -2.0, 0.0), (3.0, 2.0, 0.0)],
        };
        assert_eq!(occluder_position_at(&o, 0.5), None);
        assert_eq!(occluder_position_at(&o, 2.0), Some((0.0, 0.0)));
        assert_eq!(occluder_position_at(&o, 3.5), None);
    }
}

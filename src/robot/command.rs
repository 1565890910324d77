//! Commands as Tekkotsu's walk and head servers take them (aibo-ers7.md §2.4, §2.5).

use super::ers7::{HEAD_NOD_RANGE_RAD, HEAD_PAN_RANGE_RAD, HEAD_TILT_RANGE_RAD};

/// A walk command: target velocities normalised to [−1, 1], as the walk server's `'f'`, `'s'`,
/// `'r'` records carry them. The walk scales them by its maximum speeds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WalkCommand {
    /// Forward velocity, > 0 forward (scaled by the maximum forward or backward speed).
    pub forward: f32,
    /// Strafe velocity, > 0 to the left.
    pub strafe: f32,
    /// Turn velocity, > 0 counter-clockwise (to the left).
    pub turn: f32,
}

impl WalkCommand {
    /// The zero command: stand still.
    pub const STOP: WalkCommand = WalkCommand {
        forward: 0.0,
        strafe: 0.0,
        turn: 0.0,
    };

    /// A command from its three normalised components.
    pub fn new(forward: f32, strafe: f32, turn: f32) -> Self {
        Self {
            forward,
            strafe,
            turn,
        }
    }

    /// The command with each component clamped to [−1, 1] (what the server does with larger
    /// values); NaN becomes 0.
    pub fn clamped(self) -> Self {
        Self {
            forward: clamp_unit(self.forward),
            strafe: clamp_unit(self.strafe),
            turn: clamp_unit(self.turn),
        }
    }
}

/// A head command: absolute joint targets as the head server's wire values (aibo-ers7.md §2.5):
/// `angle = |v| · range[v > 0 ? max : min]`, so the scale is asymmetric.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadCommand {
    /// Neck tilt (tilt1), `'t'`: [−1, 0] maps to 0 … −75°; positive values give 0.
    pub tilt: f32,
    /// Neck pan, `'p'`: [−1, 1] maps to −88° … +88° (positive left).
    pub pan: f32,
    /// Head nod (tilt2), `'r'` on the ERS-7: [−1, 0] maps to 0 … −15°, [0, 1] to 0 … +45°.
    pub nod: f32,
}

impl HeadCommand {
    /// Wire values for the given joint angles (radians), each clamped to its joint's range.
    pub fn from_angles_rad(tilt_rad: f32, pan_rad: f32, nod_rad: f32) -> Self {
        Self {
            tilt: angle_to_wire(tilt_rad, HEAD_TILT_RANGE_RAD),
            pan: angle_to_wire(pan_rad, HEAD_PAN_RANGE_RAD),
            nod: angle_to_wire(nod_rad, HEAD_NOD_RANGE_RAD),
        }
    }

    /// The joint angles (tilt, pan, nod) in radians that the head server derives from these wire
    /// values (after clamping each to [−1, 1]).
    pub fn to_angles_rad(self) -> (f32, f32, f32) {
        (
            wire_to_angle(self.tilt, HEAD_TILT_RANGE_RAD),
            wire_to_angle(self.pan, HEAD_PAN_RANGE_RAD),
            wire_to_angle(self.nod, HEAD_NOD_RANGE_RAD),
        )
    }
}

fn clamp_unit(v: f32) -> f32 {
    if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) }
}

/// The head server's decoding: `|v| · (v > 0 ? max : min)`.
fn wire_to_angle(v: f32, (min, max): (f32, f32)) -> f32 {
    let v = clamp_unit(v);
    if v > 0.0 { v * max } else { -v * min }
}

/// The inverse of [`wire_to_angle`] on the joint's range.
fn angle_to_wire(angle: f32, (min, max): (f32, f32)) -> f32 {
    if angle.is_nan() {
        0.0
    } else if angle > 0.0 {
        if max > 0.0 {
            (angle / max).min(1.0)
        } else {
            0.0
        }
    } else if min < 0.0 {
        -(angle / min).min(1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_mapping_is_asymmetric_as_the_server() {
        let cmd = HeadCommand {
            tilt: -1.0,
            pan: 0.5,
            nod: -1.0,
        };
        let (t, p, n) = cmd.to_angles_rad();
        assert!((t.to_degrees() + 75.0).abs() < 1e-4);
        assert!((p.to_degrees() - 44.0).abs() < 1e-4);
        assert!((n.to_degrees() + 15.0).abs() < 1e-4);
        let up = HeadCommand {
            tilt: 1.0,
            pan: 0.0,
            nod: 1.0,
        };
        let (t, _, n) = up.to_angles_rad();
        assert_eq!(t, 0.0);
        assert!((n.to_degrees() - 45.0).abs() < 1e-4);
    }

    #[test]
    fn head_angles_round_trip_and_clamp() {
        for &(t, p, n) in &[
            (-30.0f32, 20.0f32, 10.0f32),
            (-75.0, -88.0, -15.0),
            (0.0, 0.0, 45.0),
        ] {
            let cmd = HeadCommand::from_angles_rad(t.to_radians(), p.to_radians(), n.to_radians());
            let (t2, p2, n2) = cmd.to_angles_rad();
            assert!((t2.to_degrees() - t).abs() < 1e-3);
            assert!((p2.to_degrees() - p).abs() < 1e-3);
            assert!((n2.to_degrees() - n).abs() < 1e-3);
        }
        let cmd = HeadCommand::from_angles_rad(0.5, 3.0, -1.0);
        let (t, p, n) = cmd.to_angles_rad();
        assert_eq!(t, 0.0);
        assert!((p.to_degrees() - 88.0).abs() < 1e-3);
        assert!((n.to_degrees() + 15.0).abs() < 1e-3);
    }

    #[test]
    fn walk_clamps_and_zeroes_nan() {
        let c = WalkCommand::new(2.0, f32::NAN, -3.0).clamped();
        assert_eq!(c, WalkCommand::new(1.0, 0.0, -1.0));
    }
}

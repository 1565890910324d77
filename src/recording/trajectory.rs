//! `trajectory.csv`: one row per camera frame (CONVENTIONS.md, "Files and outputs").
//!
//! The header is the conventions' one, then extra columns:
//!
//! ```text
//! t_s,x_m,y_m,yaw_deg,pan_deg,tilt_deg,nod_deg,ir_near_mm,ir_far_mm,ir_chest_mm,
//! cmd_forward,cmd_strafe,cmd_turn,in_contact,frame,accel_b_m_per_s2,accel_l_m_per_s2,accel_d_m_per_s2
//! ```
//!
//! Fixed decimals keep the bytes stable: `t_s` 6, positions 5 (10 µm), angles 3, IR 1, commands
//! 6, accelerations 3; a negative zero is written as zero. `t_s` = (frame − first frame) / 30.
//! IR readings are clamped to the ERS-7 sensors' ranges (a nose against a wall reads the minimum,
//! never "free"). Pose columns and `in_contact` are empty without ground truth. The writer hashes
//! the bytes it writes (SHA-256) for `summary.json`.
//!
//! A command source may fill more columns after these
//! ([`CommandSource::extra_columns`](super::CommandSource::extra_columns)): the closed-loop
//! actions append `phase`. [`TrajectoryWriter::with_extra_columns`] names them in the header and
//! [`TrajectoryWriter::write_row_with`] writes their values (text, written as given).

use std::fmt::Write as _;
use std::io::{self, Write};

use sha2::{Digest, Sha256};

use crate::robot::{
    CAMERA_FPS, GroundTruth, IR_CHEST_RANGE_MM, IR_FAR_RANGE_MM, IR_NEAR_RANGE_MM, Observation,
    WalkCommand,
};

/// The header line (without the newline): the conventions' columns, then this writer's extras.
pub const TRAJECTORY_HEADER: &str = "t_s,x_m,y_m,yaw_deg,pan_deg,tilt_deg,nod_deg,ir_near_mm,ir_far_mm,ir_chest_mm,cmd_forward,cmd_strafe,cmd_turn,in_contact,frame,accel_b_m_per_s2,accel_l_m_per_s2,accel_d_m_per_s2";

/// One row's inputs.
#[derive(Debug, Clone, Copy)]
pub struct TrajectoryRow<'a> {
    /// The frame's observation.
    pub observation: &'a Observation,
    /// Ground truth, where the backend knows it.
    pub ground_truth: Option<GroundTruth>,
    /// The walk command in force during the interval that ended at this frame.
    pub command: WalkCommand,
}

/// Writes `trajectory.csv` rows and hashes the bytes.
#[derive(Debug)]
pub struct TrajectoryWriter<W: Write> {
    out: W,
    hasher: Sha256,
    first_frame: Option<u32>,
    line: String,
    /// Number of extra columns after the standard ones.
    extra_columns: usize,
}

impl<W: Write> TrajectoryWriter<W> {
    /// A writer that has written the header.
    pub fn new(out: W) -> io::Result<Self> {
        Self::with_extra_columns(out, &[])
    }

    /// A writer whose header names `extra` columns after the standard ones (each a plain
    /// name: no comma, quote or line break).
    pub fn with_extra_columns(out: W, extra: &[&str]) -> io::Result<Self> {
        let mut w = Self {
            out,
            hasher: Sha256::new(),
            first_frame: None,
            line: String::with_capacity(256),
            extra_columns: extra.len(),
        };
        w.line.push_str(TRAJECTORY_HEADER);
        for name in extra {
            check_cell(name)?;
            w.line.push(',');
            w.line.push_str(name);
        }
        w.line.push('\n');
        w.flush_line()?;
        Ok(w)
    }

    /// Writes one row (a writer with extra columns leaves them empty).
    pub fn write_row(&mut self, row: &TrajectoryRow<'_>) -> io::Result<()> {
        self.write_row_with(row, &[])
    }

    /// Writes one row with the values of the extra columns (as many as the header names, or
    /// none to leave them empty; each without comma, quote or line break).
    pub fn write_row_with(&mut self, row: &TrajectoryRow<'_>, extra: &[&str]) -> io::Result<()> {
        if !extra.is_empty() && extra.len() != self.extra_columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "{} extra values for {} extra columns",
                    extra.len(),
                    self.extra_columns
                ),
            ));
        }
        for value in extra {
            check_cell(value)?;
        }
        let o = row.observation;
        let first = *self.first_frame.get_or_insert(o.frame);
        let t_s = o.frame.wrapping_sub(first) as f64 / CAMERA_FPS as f64;
        let l = &mut self.line;
        fixed(l, t_s, 6);
        match row.ground_truth {
            Some(g) => {
                l.push(',');
                fixed(l, g.x_m, 5);
                l.push(',');
                fixed(l, g.y_m, 5);
                l.push(',');
                let start = l.len();
                fixed(l, wrap_deg(g.yaw_rad.to_degrees()), 3);
                if &l[start..] == "-180.000" {
                    l.remove(start);
                }
            }
            None => l.push_str(",,,"),
        }
        for angle in [o.head.pan_rad, o.head.tilt_rad, o.head.nod_rad] {
            l.push(',');
            fixed(l, (angle as f64).to_degrees(), 3);
        }
        for (mm, (lo, hi)) in [
            (o.ir.near_mm, IR_NEAR_RANGE_MM),
            (o.ir.far_mm, IR_FAR_RANGE_MM),
            (o.ir.chest_mm, IR_CHEST_RANGE_MM),
        ] {
            l.push(',');
            // NaN (a broken reading) counts as out of range: "free" is never written.
            let clamped = if mm.is_nan() { hi } else { mm.clamp(lo, hi) };
            fixed(l, clamped as f64, 1);
        }
        for v in [row.command.forward, row.command.strafe, row.command.turn] {
            l.push(',');
            fixed(l, v as f64, 6);
        }
        l.push(',');
        if let Some(g) = row.ground_truth {
            l.push(if g.in_contact { '1' } else { '0' });
        }
        let _ = write!(l, ",{}", o.frame);
        for a in o.accel_m_per_s2 {
            l.push(',');
            fixed(l, a as f64, 3);
        }
        for k in 0..self.extra_columns {
            l.push(',');
            if let Some(value) = extra.get(k) {
                l.push_str(value);
            }
        }
        l.push('\n');
        self.flush_line()
    }

    /// Flushes and returns the output and the hex SHA-256 of every byte written.
    pub fn finish(mut self) -> io::Result<(W, String)> {
        self.out.flush()?;
        let digest = self.hasher.finalize();
        let mut hex = String::with_capacity(64);
        for b in digest {
            let _ = write!(hex, "{b:02x}");
        }
        Ok((self.out, hex))
    }

    fn flush_line(&mut self) -> io::Result<()> {
        self.hasher.update(self.line.as_bytes());
        self.out.write_all(self.line.as_bytes())?;
        self.line.clear();
        Ok(())
    }
}

/// A cell of an extra column must not break the CSV: no comma, quote or line break.
fn check_cell(text: &str) -> io::Result<()> {
    if text.contains([',', '"', '\n', '\r']) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("CSV cell {text:?} holds a comma, quote or line break"),
        ));
    }
    Ok(())
}

/// Wraps degrees to (−180, 180].
fn wrap_deg(d: f64) -> f64 {
    let mut r = d % 360.0;
    if r <= -180.0 {
        r += 360.0;
    } else if r > 180.0 {
        r -= 360.0;
    }
    r
}

/// Appends `v` with `decimals` fixed decimals; negative zero and non-finite values handled so
/// that the bytes are stable ("nan" for NaN). Written straight into the line (no allocation).
fn fixed(line: &mut String, v: f64, decimals: usize) {
    if v.is_nan() {
        line.push_str("nan");
        return;
    }
    let start = line.len();
    let _ = write!(line, "{v:.decimals$}");
    let cell = &line[start..];
    if cell.starts_with('-') && cell[1..].bytes().all(|b| b == b'0' || b == b'.') {
        line.remove(start);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{HeadAngles, IrReadings};

    fn obs(frame: u32) -> Observation {
        Observation {
            frame,
            timestamp_ms: 0,
            head: HeadAngles {
                tilt_rad: -0.0,
                pan_rad: 0.5,
                nod_rad: 0.0,
            },
            ir: IrReadings {
                near_mm: 20.0,
                far_mm: 3000.0,
                chest_mm: f32::NAN,
            },
            accel_m_per_s2: [2.0, -0.0, -9.6],
            image: None,
        }
    }

    #[test]
    fn rows_follow_the_conventions() {
        let mut w = TrajectoryWriter::new(Vec::new()).unwrap();
        let o = obs(12);
        w.write_row(&TrajectoryRow {
            observation: &o,
            ground_truth: Some(GroundTruth {
                x_m: -1.2,
                y_m: -0.000001,
                yaw_rad: -std::f64::consts::PI + 1e-9,
                in_contact: true,
                contact_onsets: 1,
            }),
            command: WalkCommand::new(1.0, 0.0, -0.5),
        })
        .unwrap();
        let o = obs(42);
        w.write_row(&TrajectoryRow {
            observation: &o,
            ground_truth: None,
            command: WalkCommand::STOP,
        })
        .unwrap();
        let (bytes, sha) = w.finish().unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("t_s,x_m,y_m,yaw_deg,pan_deg,tilt_deg,nod_deg,ir_near_mm,ir_far_mm,ir_chest_mm,cmd_forward,cmd_strafe,cmd_turn,in_contact"));
        assert_eq!(
            lines[1],
            "0.000000,-1.20000,0.00000,180.000,28.648,0.000,0.000,50.0,1500.0,900.0,1.000000,0.000000,-0.500000,1,12,2.000,0.000,-9.600"
        );
        assert_eq!(
            lines[2],
            "1.000000,,,,28.648,0.000,0.000,50.0,1500.0,900.0,0.000000,0.000000,0.000000,,42,2.000,0.000,-9.600"
        );
        assert_eq!(sha.len(), 64);
        let direct: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(sha, direct);
    }

    #[test]
    fn fixed_cells_drop_the_sign_of_a_zero_only() {
        let mut l = String::from("x,");
        for (v, d) in [
            (-0.0004, 3),
            (-1.5, 3),
            (-0.0, 1),
            (f64::NAN, 2),
            (-2e-7, 6),
        ] {
            fixed(&mut l, v, d);
            l.push(',');
        }
        assert_eq!(l, "x,0.000,-1.500,0.0,nan,0.000000,");
    }

    #[test]
    fn extra_columns_follow_the_standard_ones() {
        let mut w = TrajectoryWriter::with_extra_columns(Vec::new(), &["phase"]).unwrap();
        let o = obs(0);
        let row = TrajectoryRow {
            observation: &o,
            ground_truth: None,
            command: WalkCommand::STOP,
        };
        w.write_row_with(&row, &["walk"]).unwrap();
        w.write_row(&row).unwrap();
        assert!(w.write_row_with(&row, &["a", "b"]).is_err());
        assert!(w.write_row_with(&row, &["a,b"]).is_err());
        let (bytes, _) = w.finish().unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], format!("{TRAJECTORY_HEADER},phase"));
        assert!(lines[1].ends_with(",-9.600,walk"), "{}", lines[1]);
        assert!(lines[2].ends_with(",-9.600,"), "{}", lines[2]);
        assert_eq!(lines.len(), 3);
    }
}

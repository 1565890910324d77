//! The modern baseline beside Table 3.1: the focus of expansion by RANSAC over pairs of flow
//! lines with angular residuals, then a length-weighted least-squares refit (after Hartley &
//! Zisserman's line-intersection estimators and the derotated FOE of Prazdny 1980).
//!
//! The flow is first derotated with the rotation the robot measures between A and B
//! ([`super::derotation`]), over a baseline of several frames (the vision module's
//! `baseline_frames`): the longer the baseline, the longer the translational flow against the
//! keypoint noise.
//!
//! ```text
//!   flows (a, b′), b′ = derotated b ─▶ sample two, intersect their lines ─▶ f
//!   residual of flow i: angle between b′ − a and ±(m_i − f) (m the midpoint; + forward)
//!   MSAC cost Σ min(r², t²) ─▶ best f ─▶ inliers r < t
//!   refit: min Σ |b′ − a|·(n_i·(x − m_i))²  (n the unit normal of flow i) ─▶ inliers again ─▶ f
//! ```

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::correspondence::Correspondence;
use super::vanishing_point::WalkDirection;

/// Parameters of the RANSAC estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RansacParams {
    /// Hypotheses drawn (default: 200).
    pub iterations: usize,
    /// Inlier threshold on the angular residual (default: 0.08 rad ≈ 4.6°).
    pub inlier_angle_rad: f32,
    /// Flows shorter than this carry no direction and are left out (default: 0.5 px).
    pub min_flow_px: f32,
    /// Refit rounds after RANSAC (default: 2).
    pub refit_rounds: usize,
    /// Fewest inliers for an answer (default: 6).
    pub min_inliers: usize,
    /// Frames between A and B for the vision module (default: 20, one gait period of the stock
    /// trot: the gait's sway and roll come back to the same phase, so the window's displacement
    /// is the walking direction and the gait's rotation cancels in the flow).
    pub baseline_frames: usize,
}

impl Default for RansacParams {
    fn default() -> Self {
        Self {
            iterations: 200,
            inlier_angle_rad: 0.08,
            min_flow_px: 0.5,
            refit_rounds: 2,
            min_inliers: 6,
            baseline_frames: 20,
        }
    }
}

/// One flow line: a keypoint in A and its (derotated) position in B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow {
    /// Position in A (pixels).
    pub a: [f32; 2],
    /// Position in B, derotated into A's attitude (pixels).
    pub b: [f32; 2],
    /// The correspondence it comes from.
    pub correspondence: Correspondence,
}

/// Why the estimator gave no answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RansacRefusal {
    /// Too few flows long enough to have a direction.
    #[error("{flows} usable flows, fewer than {min}")]
    TooFewFlows {
        /// Usable flows.
        flows: usize,
        /// The minimum.
        min: usize,
    },
    /// The best hypothesis had too few inliers or a degenerate refit.
    #[error("{inliers} inliers, fewer than {min}")]
    TooFewInliers {
        /// Inliers of the best hypothesis.
        inliers: usize,
        /// The minimum.
        min: usize,
    },
}

/// The focus of expansion (or contraction, walking backward) of a set of flows.
#[derive(Debug, Clone, PartialEq)]
pub struct FocusOfExpansion {
    /// Position in A's pixels.
    pub point: [f32; 2],
    /// Indices of the inlier flows.
    pub inliers: Vec<usize>,
    /// Root mean square angular residual of the inliers (radians).
    pub rms_residual_rad: f32,
}

/// RANSAC and refit over `flows`; `rng` is the caller's seeded stream.
pub fn estimate_focus(
    flows: &[Flow],
    direction: WalkDirection,
    params: &RansacParams,
    rng: &mut ChaCha8Rng,
) -> Result<FocusOfExpansion, RansacRefusal> {
    let usable: Vec<usize> = (0..flows.len())
        .filter(|&i| length(&flows[i]) >= params.min_flow_px)
        .collect();
    let min = params.min_inliers.max(2);
    if usable.len() < min {
        return Err(RansacRefusal::TooFewFlows {
            flows: usable.len(),
            min,
        });
    }
    let sign = match direction {
        WalkDirection::Forward => 1.0f32,
        WalkDirection::Backward => -1.0,
    };
    let t = params.inlier_angle_rad;
    let cost_of = |f: [f32; 2]| -> f32 {
        usable
            .iter()
            .map(|&i| residual(&flows[i], f, sign).min(t).powi(2))
            .sum()
    };
    let mut best: Option<([f32; 2], f32)> = None;
    for _ in 0..params.iterations {
        let i = usable[rng.random_range(0..usable.len())];
        let j = usable[rng.random_range(0..usable.len())];
        if i == j {
            continue;
        }
        let Some(f) = line_intersection(&flows[i], &flows[j]) else {
            continue;
        };
        let cost = cost_of(f);
        if best.is_none_or(|(_, c)| cost < c) {
            best = Some((f, cost));
        }
    }
    let Some((mut point, _)) = best else {
        return Err(RansacRefusal::TooFewInliers { inliers: 0, min });
    };
    let inliers_of = |f: [f32; 2]| -> Vec<usize> {
        usable
            .iter()
            .copied()
            .filter(|&i| residual(&flows[i], f, sign) < t)
            .collect()
    };
    let mut inliers = inliers_of(point);
    for _ in 0..params.refit_rounds {
        if inliers.len() < min {
            break;
        }
        match weighted_refit(flows, &inliers) {
            Some(f) => point = f,
            None => break,
        }
        inliers = inliers_of(point);
    }
    if inliers.len() < min {
        return Err(RansacRefusal::TooFewInliers {
            inliers: inliers.len(),
            min,
        });
    }
    let rms = (inliers
        .iter()
        .map(|&i| residual(&flows[i], point, sign).powi(2))
        .sum::<f32>()
        / inliers.len() as f32)
        .sqrt();
    Ok(FocusOfExpansion {
        point,
        inliers,
        rms_residual_rad: rms,
    })
}

fn length(f: &Flow) -> f32 {
    libm::hypotf(f.b[0] - f.a[0], f.b[1] - f.a[1])
}

/// Angle between the flow and the radial direction from `focus` through its midpoint (times
/// `sign`: +1 expanding, −1 contracting), in [0, π].
#[inline]
fn residual(f: &Flow, focus: [f32; 2], sign: f32) -> f32 {
    let (vx, vy) = (f.b[0] - f.a[0], f.b[1] - f.a[1]);
    let (mx, my) = (0.5 * (f.a[0] + f.b[0]), 0.5 * (f.a[1] + f.b[1]));
    let (rx, ry) = (sign * (mx - focus[0]), sign * (my - focus[1]));
    if libm::hypotf(rx, ry) < 1e-3 {
        return 0.0;
    }
    let cross = vx * ry - vy * rx;
    let dot = vx * rx + vy * ry;
    libm::atan2f(cross.abs(), dot)
}

/// Intersection of the lines through two flows; `None` when nearly parallel.
fn line_intersection(p: &Flow, q: &Flow) -> Option<[f32; 2]> {
    let (d1x, d1y) = (p.b[0] - p.a[0], p.b[1] - p.a[1]);
    let (d2x, d2y) = (q.b[0] - q.a[0], q.b[1] - q.a[1]);
    let cross = d1x * d2y - d1y * d2x;
    if cross.abs() < 1e-3 * libm::hypotf(d1x, d1y) * libm::hypotf(d2x, d2y) {
        return None;
    }
    let (wx, wy) = (q.a[0] - p.a[0], q.a[1] - p.a[1]);
    let s = (wx * d2y - wy * d2x) / cross;
    Some([p.a[0] + s * d1x, p.a[1] + s * d1y])
}

/// The point minimising Σ |v_i|·(n_i·(x − m_i))² over `inliers`.
fn weighted_refit(flows: &[Flow], inliers: &[usize]) -> Option<[f32; 2]> {
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &i in inliers {
        let f = &flows[i];
        let (vx, vy) = (f64::from(f.b[0] - f.a[0]), f64::from(f.b[1] - f.a[1]));
        let len = libm::hypot(vx, vy);
        if len <= 0.0 {
            continue;
        }
        let (nx, ny) = (-vy / len, vx / len);
        let (mx, my) = (
            0.5 * f64::from(f.a[0] + f.b[0]),
            0.5 * f64::from(f.a[1] + f.b[1]),
        );
        let w = len;
        let c = nx * mx + ny * my;
        a11 += w * nx * nx;
        a12 += w * nx * ny;
        a22 += w * ny * ny;
        b1 += w * nx * c;
        b2 += w * ny * c;
    }
    let det = a11 * a22 - a12 * a12;
    if det.abs() < 1e-9 * (a11 + a22).powi(2).max(1e-30) {
        return None;
    }
    let x = (a22 * b1 - a12 * b2) / det;
    let y = (a11 * b2 - a12 * b1) / det;
    (x.is_finite() && y.is_finite()).then_some([x as f32, y as f32])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn flow(a: [f32; 2], b: [f32; 2]) -> Flow {
        Flow {
            a,
            b,
            correspondence: Correspondence {
                a: 0,
                b: 0,
                dist2: 0.0,
            },
        }
    }

    #[test]
    fn an_exact_expansion_gives_its_focus_despite_outliers() {
        let focus = [131.0f32, 70.0];
        let mut flows = Vec::new();
        for k in 0..40 {
            let a = [10.0 + (k * 37 % 190) as f32, 10.0 + (k * 53 % 140) as f32];
            let b = [
                focus[0] + 1.08 * (a[0] - focus[0]),
                focus[1] + 1.08 * (a[1] - focus[1]),
            ];
            flows.push(flow(a, b));
        }
        for k in 0..10 {
            let a = [20.0 + 15.0 * k as f32, 30.0];
            flows.push(flow(a, [a[0] + 3.0, a[1] - 4.0]));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let got = estimate_focus(
            &flows,
            WalkDirection::Forward,
            &RansacParams::default(),
            &mut rng,
        )
        .unwrap();
        assert!(
            (got.point[0] - focus[0]).abs() < 0.05 && (got.point[1] - focus[1]).abs() < 0.05,
            "{got:?}"
        );
        assert!(got.inliers.len() >= 38 && got.inliers.len() <= 41);
        // Walking backward the same flows contract away from the focus: the sign is wrong.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let back = estimate_focus(
            &flows,
            WalkDirection::Backward,
            &RansacParams::default(),
            &mut rng,
        );
        assert!(back.is_err() || back.unwrap().inliers.len() < 38);
    }
}

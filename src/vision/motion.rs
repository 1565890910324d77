//! Motion vectors (Table 3.1, steps 1–2; Table 3.3, step 1): the segment between a feature's
//! positions in A (previous frame) and B (current frame), oriented for the intersection search.
//!
//! Walking forward, the image expands away from the vanishing point, so a feature in B lies
//! further from it than in A: the vector is based at B and points to A, towards the vanishing
//! point. Walking backward, the image contracts towards it: based at A, pointing to B. The
//! thesis's "base points" fix the sense, so that intersections are sought only ahead of each
//! vector's base (halving the search). Turning, vectors are based at A (the feature's motion).
//!
//! ```text
//!   forward:   B ●────────▶ A ·········▶ VP        backward:  A ●──────▶ B ·····▶ VP
//! ```

use super::correspondence::Correspondence;
use super::surf::Features;

/// Which frame's keypoints are the bases of the vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BasePoints {
    /// Based at B, pointing to A (walking forward).
    Current,
    /// Based at A, pointing to B (walking backward, turning).
    Previous,
}

/// A motion vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionVector {
    /// The base point (pixels).
    pub base: [f32; 2],
    /// The tip (pixels).
    pub tip: [f32; 2],
    /// The correspondence it comes from.
    pub correspondence: Correspondence,
}

impl MotionVector {
    /// tip − base.
    pub fn direction(&self) -> [f32; 2] {
        [self.tip[0] - self.base[0], self.tip[1] - self.base[1]]
    }

    /// Length in pixels.
    pub fn length(&self) -> f32 {
        let [dx, dy] = self.direction();
        libm::hypotf(dx, dy)
    }

    /// The feature's motion from A to B, (u_B − u_A, v_B − v_A), whatever the base.
    pub fn displacement(&self, base: BasePoints) -> [f32; 2] {
        let [dx, dy] = self.direction();
        match base {
            BasePoints::Previous => [dx, dy],
            BasePoints::Current => [-dx, -dy],
        }
    }
}

/// The motion vectors of `correspondences` between `fa` (A) and `fb` (B).
pub fn motion_vectors(
    fa: &Features,
    fb: &Features,
    correspondences: &[Correspondence],
    base: BasePoints,
) -> Vec<MotionVector> {
    correspondences
        .iter()
        .map(|c| {
            let ka = &fa.keypoints[c.a as usize];
            let kb = &fb.keypoints[c.b as usize];
            let (pa, pb) = ([ka.x, ka.y], [kb.x, kb.y]);
            let (base_p, tip) = match base {
                BasePoints::Current => (pb, pa),
                BasePoints::Previous => (pa, pb),
            };
            MotionVector {
                base: base_p,
                tip,
                correspondence: *c,
            }
        })
        .collect()
}

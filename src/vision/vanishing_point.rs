//! The vanishing point of the thesis (Table 3.1, "Vanishing Point refinement") and its average
//! over the last h frames (Table 2.2, 3(c)–(f)).
//!
//! ```text
//!  correspondences ─▶ motion vectors (base points by motion) ─▶ ray intersections C
//!   ─▶ cells of p × p px ─▶ confidence = #points ÷ #vectors, ranked ─▶ cut at a drop > fs
//!   ─▶ more than maxHypothesis? refuse (a uniform spread)
//!   ─▶ per hypothesis: re-match inside maxDistance, directed at it ─▶ steps 3–7 again
//!   ─▶ keep the most confident first hypothesis ─▶ (px, py) ─▶ average of the last h ─▶ ex, ey
//! ```
//!
//! How this reads the thesis where it is terse:
//!
//! - Step 3: a motion vector is a ray from its base through its tip; two rays intersect only
//!   ahead of both bases (this is what the base points are for). Near-parallel pairs
//!   (|sin| < 10⁻³) are skipped.
//! - Step 4: "coarse intersection points with precision p" are cells ⌊x/p⌋, ⌊y/p⌋ of a p × p grid,
//!   32 cells each way from the image's origin (1,280 px at p = 40); intersections beyond would
//!   be headings more than 80° off the optical axis and are dropped.
//! - Step 6: "a difference in confidence greater than fs between f_i and f_(i+1)" is read as a
//!   difference of the confidences themselves, f_i − f_(i+1) > fs. Confidences are #points ÷
//!   #vectors; with n vectors there are up to n(n − 1)/2 intersections, so they are not bounded
//!   by 1: the cut falls after the clusters that stand out from the next by more than fs·n
//!   intersections. A vanishing point gathers O(n²) intersections and stands out at once (also
//!   when it lies on a cell corner and its points split between up to four cells: the cut comes
//!   after the first, and step 7's refinement gathers the others); a uniform spread has no such
//!   step, so every cluster counts, which exceeds maxHypothesis and is refused. (Read as a
//!   relative drop, f_(i+1) < (1 − fs)·f_i, a point near a cell corner, whose cells hold 100 %,
//!   21 %, 15 % and 7 % of the top count, would never be cut and would be refused.)
//! - Step 7: the centre of mass of a cluster's points is biased towards the inside of its cell
//!   when the true point lies near a cell border; the centre is therefore re-estimated as the
//!   mean of the points inside a p × p square about it (three mean-shift steps). The refined
//!   confidence is the share of points inside that square.
//! - Step 8(a): the re-match keeps candidates inside a square of side maxDistance about the
//!   keypoint of A whose motion vector points at the hypothesis: the tip lies ahead of the base
//!   (along the direction to the hypothesis, less `direction_slack_px`) and within
//!   `direction_slack_px + along·tan(direction_tolerance_rad)` of that direction.
//! - Step 8(d) says "if (conf < maxConfidence)", which would keep the least confident
//!   hypothesis and never update from maxConfidence = 0; what is meant is the opposite: keep the
//!   hypothesis whose re-matched first cluster is the most confident (`conf > maxConfidence`).
//!
//! Errors from the averaged point: ex = atan((px − cx)/fx), ey = atan((py − cy)/fy). The
//! thesis's form (|hpx| − resolutionH/2)·openingAngleH/resolutionH is the small-angle
//! approximation of this.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::correspondence::{Correspondence, CorrespondenceParams, WindowPairs};
use super::motion::{BasePoints, MotionVector, motion_vectors};
use super::surf::Features;

/// Parameters of Table 3.1 and of the averaging of Table 2.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VanishingPointParams {
    /// Cell size of the coarse intersections (default: 40 px; Table 3.1 step 4, p).
    pub precision_px: f32,
    /// Drop in confidence (intersections ÷ vectors) between consecutive ranked clusters that
    /// ends the hypotheses (default: 0.8; step 6, fs; see the module docs for the reading).
    pub confidence_drop: f32,
    /// More hypotheses than this: a uniform spread, no vanishing point (default: 8; step 8,
    /// maxHypothesis).
    pub max_hypotheses: usize,
    /// Side of the square re-match window (default: 50 px; step 8(a), maxDistance; the
    /// thesis's "50x50 bounding box").
    pub max_distance_px: f32,
    /// Angular tolerance of "directed to the hypothesis" (default: 0.25 rad, the thesis's q).
    pub direction_tolerance_rad: f32,
    /// Positional slack of "directed to the hypothesis", for keypoint noise (default: 0.5 px).
    pub direction_slack_px: f32,
    /// Fewest motion vectors to try, before and after a re-match (default: 4).
    pub min_vectors: usize,
    /// Number h of past vanishing points averaged (default: 8, about one gait cycle of
    /// processed frames; Table 2.2 3(c), h).
    pub history_len: usize,
}

impl Default for VanishingPointParams {
    fn default() -> Self {
        Self {
            precision_px: 40.0,
            confidence_drop: 0.8,
            max_hypotheses: 8,
            max_distance_px: 50.0,
            direction_tolerance_rad: 0.25,
            direction_slack_px: 0.5,
            min_vectors: 4,
            history_len: 8,
        }
    }
}

/// Which way the robot walks: it fixes the base points (Table 3.1 steps 1–2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WalkDirection {
    /// Forward: the image expands; vectors based at B.
    Forward,
    /// Backward: the image contracts; vectors based at A.
    Backward,
}

impl WalkDirection {
    /// The base points of this direction.
    pub fn base_points(self) -> BasePoints {
        match self {
            WalkDirection::Forward => BasePoints::Current,
            WalkDirection::Backward => BasePoints::Previous,
        }
    }
}

/// A hypothesis (Table 3.1 step 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hypothesis {
    /// Its position (pixels of A).
    pub point: [f32; 2],
    /// Intersections in its cell.
    pub cell_points: usize,
    /// Intersections in the p × p square about the refined position.
    pub window_points: usize,
    /// Confidence: intersections in the refined square ÷ motion vectors.
    pub confidence: f32,
}

/// Why no vanishing point came out of a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum VanishingPointRefusal {
    /// Too few correspondences to intersect.
    #[error("{vectors} motion vectors, fewer than {min}")]
    TooFewVectors {
        /// Motion vectors available.
        vectors: usize,
        /// The minimum.
        min: usize,
    },
    /// No two vectors meet ahead of their bases.
    #[error("no intersections")]
    NoIntersections,
    /// The intersections spread uniformly: more hypotheses than allowed (Table 3.1 step 8).
    #[error("{hypotheses} hypotheses, more than {max}: a uniform spread")]
    UniformSpread {
        /// Hypotheses found.
        hypotheses: usize,
        /// maxHypothesis.
        max: usize,
    },
    /// No hypothesis kept a cluster after its re-match.
    #[error("no hypothesis survived its re-match")]
    NoConsistentHypothesis,
}

/// The vanishing point of one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct VanishingPoint {
    /// Position in A's pixels.
    pub point: [f32; 2],
    /// Confidence of the selected re-matched hypothesis.
    pub confidence: f32,
    /// Number of first-stage hypotheses (≤ maxHypothesis).
    pub hypotheses: usize,
    /// The re-matched correspondences of the selected hypothesis (the final set).
    pub inliers: Vec<Correspondence>,
}

/// Table 3.1 on the correspondences of a pair.
pub fn estimate(
    fa: &Features,
    fb: &Features,
    correspondences: &[Correspondence],
    direction: WalkDirection,
    matching: &CorrespondenceParams,
    params: &VanishingPointParams,
) -> Result<VanishingPoint, VanishingPointRefusal> {
    let base = direction.base_points();
    let vectors = motion_vectors(fa, fb, correspondences, base);
    if vectors.len() < params.min_vectors {
        return Err(VanishingPointRefusal::TooFewVectors {
            vectors: vectors.len(),
            min: params.min_vectors,
        });
    }
    let (count, first) = hypotheses(&vectors, params, params.max_hypotheses);
    if count == 0 {
        return Err(VanishingPointRefusal::NoIntersections);
    }
    if count > params.max_hypotheses {
        return Err(VanishingPointRefusal::UniformSpread {
            hypotheses: count,
            max: params.max_hypotheses,
        });
    }
    let tan_tol = libm::tanf(params.direction_tolerance_rad);
    let slack = params.direction_slack_px;
    // The re-match window (maxDistance), built only once the cheap refusals are past.
    let window = WindowPairs::new(fa, fb, params.max_distance_px, matching.same_laplacian_sign);
    let mut best: Option<VanishingPoint> = None;
    for h in &first {
        let directed = |a: u32, b: u32| {
            let ka = &fa.keypoints[a as usize];
            let kb = &fb.keypoints[b as usize];
            let (base_p, tip) = match base {
                BasePoints::Current => ([kb.x, kb.y], [ka.x, ka.y]),
                BasePoints::Previous => ([ka.x, ka.y], [kb.x, kb.y]),
            };
            is_directed_at(base_p, tip, h.point, tan_tol, slack)
        };
        let rematched = window.correspond(matching, directed);
        let vectors2 = motion_vectors(fa, fb, &rematched, base);
        if vectors2.len() < params.min_vectors.max(2) {
            continue;
        }
        let (_, second) = hypotheses(&vectors2, params, 1);
        let Some(top) = second.first() else { continue };
        // Table 3.1 8(d), with the comparison the thesis means (see the module docs).
        if best.as_ref().is_none_or(|b| top.confidence > b.confidence) {
            best = Some(VanishingPoint {
                point: top.point,
                confidence: top.confidence,
                hypotheses: first.len(),
                inliers: rematched,
            });
        }
    }
    best.ok_or(VanishingPointRefusal::NoConsistentHypothesis)
}

/// Whether the vector from `base` to `tip` points at `target` (see the module docs, 8(a)).
#[inline]
fn is_directed_at(
    base: [f32; 2],
    tip: [f32; 2],
    target: [f32; 2],
    tan_tol: f32,
    slack: f32,
) -> bool {
    let (dx, dy) = (tip[0] - base[0], tip[1] - base[1]);
    let (ex, ey) = (target[0] - base[0], target[1] - base[1]);
    let len = libm::hypotf(ex, ey);
    if len < 1e-3 {
        // The base sits on the target: any short motion is consistent with it.
        return libm::hypotf(dx, dy) <= slack;
    }
    let along = (dx * ex + dy * ey) / len;
    let perp = (dx * ey - dy * ex).abs() / len;
    along >= -slack && perp <= slack + tan_tol * along.max(0.0)
}

/// Steps 3–7: intersections, cells, confidences, the cut at a drop, and the refined centres,
/// strongest first. Returns the number of hypotheses and the first `limit` of them (the others
/// are counted, not refined: beyond maxHypothesis they only mean a refusal).
pub fn hypotheses(
    vectors: &[MotionVector],
    params: &VanishingPointParams,
    limit: usize,
) -> (usize, Vec<Hypothesis>) {
    let points = intersections(vectors);
    if points.is_empty() {
        return (0, Vec::new());
    }
    let grid = Grid::new(points, params.precision_px);
    if grid.cells.is_empty() {
        // Every intersection lies beyond the grid (nearly parallel vectors): nothing to rank.
        return (0, Vec::new());
    }
    // Rank cells by their number of points (ties by cell, so the order is total).
    let mut ranked: Vec<usize> = (0..grid.cells.len()).collect();
    ranked.sort_by(|&x, &y| {
        let (cx, cy) = (&grid.cells[x], &grid.cells[y]);
        (cy.end - cy.start)
            .cmp(&(cx.end - cx.start))
            .then(cx.key.cmp(&cy.key))
    });
    let count = |k: usize| {
        let c = &grid.cells[ranked[k]];
        (c.end - c.start) as f32
    };
    let n_vectors = vectors.len() as f32;
    let mut n = ranked.len();
    for k in 0..ranked.len() - 1 {
        if (count(k) - count(k + 1)) / n_vectors > params.confidence_drop {
            n = k + 1;
            break;
        }
    }
    let refined = ranked[..n.min(limit)]
        .iter()
        .map(|&c| {
            let cell = &grid.cells[c];
            let com = grid.mean(cell.start, cell.end);
            let (point, window_points) = grid.mean_shift(com, 3);
            Hypothesis {
                point,
                cell_points: cell.end - cell.start,
                window_points,
                confidence: window_points as f32 / n_vectors,
            }
        })
        .collect();
    (n, refined)
}

/// Intersections of the rays base + s·(tip − base), s ≥ 0, of every pair of vectors.
pub fn intersections(vectors: &[MotionVector]) -> Vec<[f32; 2]> {
    // Far-away intersections (near-parallel rays) carry no information at this image size.
    const LIMIT: f32 = 1.0e5;
    let rays: Vec<([f32; 2], [f32; 2])> = vectors
        .iter()
        .filter_map(|v| {
            let d = v.direction();
            let len = libm::hypotf(d[0], d[1]);
            (len > 1e-6).then(|| (v.base, [d[0] / len, d[1] / len]))
        })
        .collect();
    let mut out = Vec::with_capacity(rays.len() * rays.len().saturating_sub(1) / 4);
    for (i, &(bi, di)) in rays.iter().enumerate() {
        for &(bj, dj) in &rays[i + 1..] {
            let cross = di[0] * dj[1] - di[1] * dj[0];
            if cross.abs() < 1e-3 {
                continue;
            }
            let (wx, wy) = (bj[0] - bi[0], bj[1] - bi[1]);
            let s = (wx * dj[1] - wy * dj[0]) / cross;
            let t = (wx * di[1] - wy * di[0]) / cross;
            if s >= 0.0 && t >= 0.0 {
                let p = [bi[0] + s * di[0], bi[1] + s * di[1]];
                if p[0].abs() < LIMIT && p[1].abs() < LIMIT {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// Half the side of the table of cells (cells from −FAR to FAR − 1 on each axis).
const FAR: i64 = 32;

#[derive(Debug, Clone, Copy)]
struct Cell {
    key: (i32, i32),
    start: usize,
    end: usize,
}

/// Points sorted by their p × p cell.
struct Grid {
    points: Vec<[f32; 2]>,
    cells: Vec<Cell>,
    size: f32,
}

impl Grid {
    fn new(points: Vec<[f32; 2]>, size: f32) -> Self {
        // Cells are counted in a table of 2·FAR × 2·FAR cells about the image's origin and the
        // points placed by a counting sort: cells end up in increasing (x, y) order, each
        // cell's points in their input order. Points further out are dropped: at p = 40 px they
        // lie over 1,200 px from the image, a heading more than 80° off the optical axis.
        let side = (2 * FAR) as usize;
        let inv = 1.0 / size;
        let limit = FAR as f32;
        let mut counts = vec![0u32; side * side + 1];
        let mut slots: Vec<u32> = Vec::with_capacity(points.len());
        for p in &points {
            let (cx, cy) = (p[0] * inv + limit, p[1] * inv + limit);
            // In range, truncation is the floor (the offset makes both positive).
            if cx >= 0.0 && cy >= 0.0 && cx < 2.0 * limit && cy < 2.0 * limit {
                let d = cx as usize * side + cy as usize;
                counts[d + 1] += 1;
                slots.push(d as u32);
            } else {
                slots.push(u32::MAX);
            }
        }
        for d in 1..counts.len() {
            counts[d] += counts[d - 1];
        }
        let mut fill = counts.clone();
        let mut sorted = vec![[0.0f32; 2]; counts[side * side] as usize];
        for (p, &d) in points.iter().zip(&slots) {
            if d != u32::MAX {
                let at = &mut fill[d as usize];
                sorted[*at as usize] = *p;
                *at += 1;
            }
        }
        let mut cells = Vec::new();
        for d in 0..side * side {
            let (start, end) = (counts[d] as usize, counts[d + 1] as usize);
            if start < end {
                cells.push(Cell {
                    key: (
                        (d / side) as i32 - FAR as i32,
                        (d % side) as i32 - FAR as i32,
                    ),
                    start,
                    end,
                });
            }
        }
        Self {
            points: sorted,
            cells,
            size,
        }
    }

    fn mean(&self, start: usize, end: usize) -> [f32; 2] {
        let (mut sx, mut sy) = (0.0f64, 0.0f64);
        for p in &self.points[start..end] {
            sx += f64::from(p[0]);
            sy += f64::from(p[1]);
        }
        let n = (end - start) as f64;
        [(sx / n) as f32, (sy / n) as f32]
    }

    /// Moves `centre` to the mean of the points in the cell-sized square about it, `steps`
    /// times; returns it with the number of points in its square.
    fn mean_shift(&self, mut centre: [f32; 2], steps: usize) -> ([f32; 2], usize) {
        let half = self.size * 0.5;
        let mut count = 0;
        for step in 0..=steps {
            let (mut sx, mut sy) = (0.0f64, 0.0f64);
            count = 0;
            // Floor is exact (IEEE 754), the same bits on every machine.
            let kx0 = f64::from((centre[0] - half) / self.size).floor() as i32;
            let ky0 = f64::from((centre[1] - half) / self.size).floor() as i32;
            for ky in ky0..=ky0 + 1 {
                for kx in kx0..=kx0 + 1 {
                    let Ok(c) = self.cells.binary_search_by(|c| c.key.cmp(&(kx, ky))) else {
                        continue;
                    };
                    let c = self.cells[c];
                    for p in &self.points[c.start..c.end] {
                        if (p[0] - centre[0]).abs() <= half && (p[1] - centre[1]).abs() <= half {
                            sx += f64::from(p[0]);
                            sy += f64::from(p[1]);
                            count += 1;
                        }
                    }
                }
            }
            if count == 0 || step == steps {
                break;
            }
            centre = [(sx / count as f64) as f32, (sy / count as f64) as f32];
        }
        (centre, count)
    }
}

/// The last h vanishing points and their average (Table 2.2, 3(c)–(d)).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VanishingPointHistory {
    capacity: usize,
    points: VecDeque<[f32; 2]>,
}

impl VanishingPointHistory {
    /// An empty history of `h` points (at least 1).
    pub fn new(h: usize) -> Self {
        Self {
            capacity: h.max(1),
            points: VecDeque::with_capacity(h.max(1)),
        }
    }

    /// Adds the newest point, forgetting the oldest beyond h.
    pub fn push(&mut self, point: [f32; 2]) {
        if self.points.len() == self.capacity {
            self.points.pop_front();
        }
        self.points.push_back(point);
    }

    /// The average of the stored points, `None` when empty.
    pub fn average(&self) -> Option<[f32; 2]> {
        if self.points.is_empty() {
            return None;
        }
        let n = self.points.len() as f32;
        let (sx, sy) = self
            .points
            .iter()
            .fold((0.0f32, 0.0f32), |(x, y), p| (x + p[0], y + p[1]));
        Some([sx / n, sy / n])
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether no point is stored.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Forgets every point.
    pub fn clear(&mut self) {
        self.points.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vector(base: [f32; 2], tip: [f32; 2]) -> MotionVector {
        MotionVector {
            base,
            tip,
            correspondence: Correspondence {
                a: 0,
                b: 0,
                dist2: 0.0,
            },
        }
    }

    /// A pair whose keypoints move from `from[k]` to `to[k]`, matched k ↔ k (unit-vector
    /// descriptors, one sign of the Laplacian).
    fn pair(from: &[[f32; 2]], to: &[[f32; 2]]) -> (Features, Features, Vec<Correspondence>) {
        let features = |points: &[[f32; 2]]| {
            let signed: Vec<([f32; 2], i8)> = points.iter().map(|&p| (p, 1)).collect();
            crate::vision::test_support::features(&signed)
        };
        let c = crate::vision::test_support::identity_correspondences(from.len());
        (features(from), features(to), c)
    }

    #[test]
    fn fewer_vectors_than_the_minimum_are_refused_and_the_minimum_is_enough() {
        // Points expanding away from (104, 80), as walking forward.
        let from = [
            [94.0, 70.0],
            [114.0, 70.0],
            [94.0, 90.0],
            [114.0, 90.0],
            [104.0, 60.0],
        ];
        let to: Vec<[f32; 2]> = from
            .iter()
            .map(|&[x, y]| [104.0 + 1.2 * (x - 104.0), 80.0 + 1.2 * (y - 80.0)])
            .collect();
        let params = VanishingPointParams::default();
        let run = |n: usize| {
            let (fa, fb, c) = pair(&from[..n], &to[..n]);
            estimate(
                &fa,
                &fb,
                &c,
                WalkDirection::Forward,
                &CorrespondenceParams::default(),
                &params,
            )
        };
        let min = params.min_vectors;
        assert!(min < from.len());
        assert!(
            matches!(run(min - 1), Err(VanishingPointRefusal::TooFewVectors { vectors, min: m }) if vectors == min - 1 && m == min),
            "{:?}",
            run(min - 1)
        );
        assert!(
            !matches!(run(min), Err(VanishingPointRefusal::TooFewVectors { .. })),
            "{:?}",
            run(min)
        );
    }

    /// A forward pair: `n` keypoints on a jittered ring around (104, 80), expanding from it.
    fn expanding_pair(n: usize) -> (Features, Features, Vec<Correspondence>) {
        let from: Vec<[f32; 2]> = (0..n)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / n as f32;
                let r = 25.0 + (k * 7 % 11) as f32 * 3.0;
                [104.0 + r * a.cos(), 80.0 + 0.8 * r * a.sin()]
            })
            .collect();
        let to: Vec<[f32; 2]> = from
            .iter()
            .enumerate()
            .map(|(k, &[x, y])| {
                let jitter = 0.6 * ((k * 5 % 7) as f32 - 3.0);
                [
                    104.0 + 1.15 * (x - 104.0) + jitter,
                    80.0 + 1.15 * (y - 80.0) - 0.5 * jitter,
                ]
            })
            .collect();
        pair(&from, &to)
    }

    fn forward(
        (fa, fb, c): &(Features, Features, Vec<Correspondence>),
        params: &VanishingPointParams,
    ) -> Result<VanishingPoint, VanishingPointRefusal> {
        estimate(
            fa,
            fb,
            c,
            WalkDirection::Forward,
            &CorrespondenceParams::default(),
            params,
        )
    }

    #[test]
    fn exactly_max_hypotheses_is_accepted_and_one_more_refused() {
        let p = expanding_pair(40);
        let params = VanishingPointParams::default();
        let vectors = motion_vectors(&p.0, &p.1, &p.2, BasePoints::Current);
        let (count, _) = hypotheses(&vectors, &params, usize::MAX);
        assert!(count >= 1, "the pair gives hypotheses");
        let at = VanishingPointParams {
            max_hypotheses: count,
            ..params.clone()
        };
        assert!(
            !matches!(
                forward(&p, &at),
                Err(VanishingPointRefusal::UniformSpread { .. })
            ),
            "{count} hypotheses with maxHypothesis {count}: {:?}",
            forward(&p, &at)
        );
        let below = VanishingPointParams {
            max_hypotheses: count - 1,
            ..params
        };
        assert!(
            matches!(
                forward(&p, &below),
                Err(VanishingPointRefusal::UniformSpread { hypotheses, max })
                    if hypotheses == count && max == count - 1
            ),
            "{:?}",
            forward(&p, &below)
        );
    }

    #[test]
    fn a_rematched_set_of_exactly_the_minimum_is_enough() {
        let p = expanding_pair(40);
        let params = VanishingPointParams::default();
        let found = forward(&p, &params).expect("the pair has a vanishing point");
        let n = found.inliers.len();
        assert!(n > params.min_vectors, "{n} inliers");
        // The minimum raised to the selected hypothesis's own count: still selected, the same.
        let at = VanishingPointParams {
            min_vectors: n,
            ..params
        };
        let again = forward(&p, &at).expect("exactly the minimum is enough");
        assert_eq!(again.point, found.point);
        assert_eq!(again.inliers.len(), n);
    }

    #[test]
    fn the_cut_needs_a_drop_larger_than_the_bound_not_equal_to_it() {
        // Vectors aimed at four points 30 px apart, in groups of 12, 9, 6 and 4: four cells,
        // drops of 3, 3 and 2 vectors between neighbours in rank.
        let targets = [
            [60.0f32, 60.0],
            [150.0, 60.0],
            [60.0, 130.0],
            [150.0, 130.0],
        ];
        let mut vectors = Vec::new();
        for (t, &n) in targets.iter().zip(&[12usize, 9, 6, 4]) {
            for k in 0..n {
                let a = k as f32 * std::f32::consts::TAU / n as f32 + 0.3;
                let base = [t[0] + 20.0 * a.cos(), t[1] + 20.0 * a.sin()];
                let tip = [
                    base[0] + 0.2 * (t[0] - base[0]),
                    base[1] + 0.2 * (t[1] - base[1]),
                ];
                vectors.push(vector(base, tip));
            }
        }
        let never = VanishingPointParams {
            confidence_drop: 1.0,
            ..VanishingPointParams::default()
        };
        let (all, h) = hypotheses(&vectors, &never, usize::MAX);
        assert!(all >= 2, "{all} cells");
        // The largest drop between neighbours in rank, computed as the cut computes it.
        let n = vectors.len() as f32;
        let counts: Vec<f32> = h.iter().map(|h| h.cell_points as f32).collect();
        let (k, drop) = (0..counts.len() - 1)
            .map(|k| (k, (counts[k] - counts[k + 1]) / n))
            .fold((0, f32::MIN), |b, x| if x.1 > b.1 { x } else { b });
        assert!(drop > 0.0, "{counts:?}");
        // A drop equal to the bound does not cut: all cells stay.
        let equal = VanishingPointParams {
            confidence_drop: drop,
            ..never.clone()
        };
        assert_eq!(
            hypotheses(&vectors, &equal, usize::MAX).0,
            all,
            "{counts:?}"
        );
        // Just below it, the cut falls after the k-th cell.
        let below = VanishingPointParams {
            confidence_drop: drop * 0.999,
            ..never
        };
        let (cut, _) = hypotheses(&vectors, &below, usize::MAX);
        assert!(
            cut <= k + 1 && cut < all,
            "cut at {cut}, drop at {k}: {counts:?}"
        );
    }

    #[test]
    fn a_base_on_the_target_is_directed_at_it_by_a_short_motion_only() {
        let t = [50.0f32, 40.0];
        let tan = 0.25f32.tan();
        assert!(is_directed_at(t, [50.3, 40.2], t, tan, 0.5));
        assert!(!is_directed_at(t, [53.0, 40.0], t, tan, 0.5));
    }

    #[test]
    fn rays_meet_only_ahead_of_both_bases() {
        let a = vector([0.0, 0.0], [1.0, 0.0]);
        let b = vector([5.0, -5.0], [5.0, -4.0]);
        assert_eq!(intersections(&[a, b]), vec![[5.0, 0.0]]);
        let behind = vector([5.0, -5.0], [5.0, -6.0]);
        assert!(intersections(&[a, behind]).is_empty());
    }

    #[test]
    fn vectors_converging_on_a_cell_corner_give_hypotheses_at_the_point() {
        // The point sits on the corner (120, 80) of four cells; noisy tips spread the
        // intersections over all four.
        let target = [120.3f32, 79.6];
        let vectors: Vec<MotionVector> = (0..36)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 36.0;
                let base = [target[0] + 60.0 * a.cos(), target[1] + 50.0 * a.sin()];
                let noise = 0.15 * ((k * 7 % 5) as f32 - 2.0);
                let tip = [
                    base[0] + 0.1 * (target[0] - base[0]) + noise,
                    base[1] + 0.1 * (target[1] - base[1]) - noise,
                ];
                vector(base, tip)
            })
            .collect();
        let (n, h) = hypotheses(&vectors, &VanishingPointParams::default(), 8);
        assert!((1..=4).contains(&n) && h.len() == n, "{h:?}");
        let err = (h[0].point[0] - target[0]).hypot(h[0].point[1] - target[1]);
        assert!(err < 1.0, "{h:?}");
        // The refined square gathers more than the best cell alone.
        assert!(h[0].window_points > h[0].cell_points, "{h:?}");
    }

    #[test]
    fn intersections_that_all_lie_beyond_the_grid_give_no_hypothesis() {
        // Two nearly parallel rays meet 5,000 px away: beyond the grid's cells.
        let a = vector([0.0, 0.0], [1.0, 0.0]);
        let b = vector([0.0, 10.0], [1.0, 9.998]);
        let points = intersections(&[a, b]);
        assert_eq!(points.len(), 1, "{points:?}");
        assert!(points[0][0] > 2_000.0, "{points:?}");
        let (n, h) = hypotheses(&[a, b], &VanishingPointParams::default(), 8);
        assert_eq!((n, h.len()), (0, 0));
    }

    #[test]
    fn the_grid_sorts_points_into_cells_in_key_order() {
        let pts = vec![
            [5.0, 5.0],
            [-3.0, 2.0],
            [4000.0, 1.0],
            [6.0, 45.0],
            [1.0, 1.0],
            [-9000.0, -5.0],
        ];
        let g = Grid::new(pts, 10.0);
        let keys: Vec<(i32, i32)> = g.cells.iter().map(|c| c.key).collect();
        // (4000, 1) and (−9000, −5) lie beyond 32 cells of 10 px: dropped.
        assert_eq!(keys, vec![(-1, 0), (0, 0), (0, 4)]);
        assert_eq!(
            g.points,
            vec![[-3.0, 2.0], [5.0, 5.0], [1.0, 1.0], [6.0, 45.0]]
        );
    }

    #[test]
    fn the_history_averages_the_last_h_points() {
        let mut h = VanishingPointHistory::new(2);
        assert_eq!(h.average(), None);
        assert!(h.is_empty());
        h.push([0.0, 0.0]);
        assert!(!h.is_empty());
        h.push([2.0, 4.0]);
        h.push([4.0, 8.0]);
        assert_eq!(h.average(), Some([3.0, 6.0]));
        assert_eq!(h.len(), 2);
    }

    #[test]
    fn directed_means_ahead_and_within_the_tolerance() {
        let tan = 0.25f32.tan();
        assert!(is_directed_at(
            [0.0, 0.0],
            [3.0, 0.2],
            [50.0, 0.0],
            tan,
            0.5
        ));
        assert!(!is_directed_at(
            [0.0, 0.0],
            [-3.0, 0.0],
            [50.0, 0.0],
            tan,
            0.5
        ));
        assert!(!is_directed_at(
            [0.0, 0.0],
            [3.0, 2.0],
            [50.0, 0.0],
            tan,
            0.5
        ));
    }
}

//! Marker finding (thesis §3.4): the area filter, then the distance filter. The robot is a
//! red–blue pair at the marker's spacing (red at the rear, blue at the head); the goal is a
//! near-square pattern of red and blue cells. The anti-error layer's fallback, the biggest red
//! and blue regions near the last position, is here too.
//!
//! Distances are measured on the plot, each region back-projected at the height of what it
//! would be (a marker patch at its own height on the pitched trunk, a goal cell on the floor),
//! so the filters do not depend on where in the image the robot stands.

use super::geometry::{PlotPoint, ZenithGeometry};
use super::segment::{MarkerColour, Region};
use crate::world::{GOAL_HEIGHT_M, TrackerParams};

/// A red–blue pair taken for the robot's marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerPair {
    /// The red (rear) region.
    pub red: Region,
    /// The blue (front) region.
    pub blue: Region,
    /// The body origin on the plot.
    pub origin: PlotPoint,
    /// The body's heading (radians, counter-clockwise from +x).
    pub heading_rad: f64,
}

/// The goal landmark as found: its centre in the image and on the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalFix {
    /// Centre u (pixels).
    pub u: f64,
    /// Centre v (pixels).
    pub v: f64,
    /// Centre on the plot.
    pub centre: PlotPoint,
}

fn within(area: u32, nominal: f64, (lo, hi): (f64, f64)) -> bool {
    let a = area as f64;
    a >= lo * nominal && a <= hi * nominal
}

fn pair(geometry: &ZenithGeometry, red: &Region, blue: &Region) -> Option<MarkerPair> {
    let (origin, heading_rad) = geometry.body_from_patches((red.u, red.v), (blue.u, blue.v))?;
    Some(MarkerPair {
        red: *red,
        blue: *blue,
        origin,
        heading_rad,
    })
}

/// The red–blue spacing of a pair on the plot (metres).
fn spacing_m(geometry: &ZenithGeometry, red: &Region, blue: &Region) -> f64 {
    let r = geometry.back_project(red.u, red.v, geometry.red_height_m);
    let b = geometry.back_project(blue.u, blue.v, geometry.blue_height_m);
    ((b.x_m - r.x_m).powi(2) + (b.y_m - r.y_m).powi(2)).sqrt()
}

fn distance_m(a: PlotPoint, b: PlotPoint) -> f64 {
    ((a.x_m - b.x_m).powi(2) + (a.y_m - b.y_m).powi(2)).sqrt()
}

/// The robot's marker among `regions`: red and blue regions within the area filter whose spacing
/// on the plot is the marker's within the tolerance. Of several, the one whose areas and spacing
/// fit best, and, given a last position, that lies nearest to it (each 10 cm away counts like a
/// spacing 10 % off). Ties go to the first in the regions' order.
pub fn find_marker(
    params: &TrackerParams,
    geometry: &ZenithGeometry,
    regions: &[Region],
    last: Option<PlotPoint>,
) -> Option<MarkerPair> {
    let nominal = geometry.marker_spacing_m();
    let mut best: Option<(f64, MarkerPair)> = None;
    let reds = regions.iter().filter(|r| {
        r.colour == MarkerColour::Red && within(r.area, geometry.red_area_px, params.area_ratio)
    });
    for red in reds {
        let blues = regions.iter().filter(|r| {
            r.colour == MarkerColour::Blue
                && within(r.area, geometry.blue_area_px, params.area_ratio)
        });
        for blue in blues {
            let off = (spacing_m(geometry, red, blue) / nominal - 1.0).abs();
            if off > params.spacing_tolerance {
                continue;
            }
            let Some(p) = pair(geometry, red, blue) else {
                continue;
            };
            let area_fit = (red.area as f64 / geometry.red_area_px).ln().abs()
                + (blue.area as f64 / geometry.blue_area_px).ln().abs();
            let near = last.map_or(0.0, |l| distance_m(l, p.origin));
            let cost = off + 0.25 * area_fit + near;
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, p));
            }
        }
    }
    best.map(|(_, p)| p)
}

/// The anti-error layer's fallback (thesis §3.4): the biggest red and the biggest blue region
/// of at least `recovery_min_area_px` pixels near the last position (their spacing at most
/// 1.5 × the marker's, the origin within `reach_m` of the last one). Partly hidden or dimmed
/// patches fail the area filter but are still these.
pub fn recover_marker(
    params: &TrackerParams,
    geometry: &ZenithGeometry,
    regions: &[Region],
    last: PlotPoint,
    reach_m: f64,
) -> Option<MarkerPair> {
    let near = |r: &&Region| {
        let z = match r.colour {
            MarkerColour::Red => geometry.red_height_m,
            MarkerColour::Blue => geometry.blue_height_m,
        };
        r.area >= params.recovery_min_area_px
            && distance_m(geometry.back_project(r.u, r.v, z), last) <= reach_m
    };
    let biggest = |colour: MarkerColour| {
        regions
            .iter()
            .filter(|r| r.colour == colour)
            .filter(near)
            .fold(None::<&Region>, |best, r| match best {
                Some(b) if b.area >= r.area => Some(b),
                _ => Some(r),
            })
    };
    let (red, blue) = (biggest(MarkerColour::Red)?, biggest(MarkerColour::Blue)?);
    let spacing = spacing_m(geometry, red, blue);
    let nominal = geometry.marker_spacing_m();
    if spacing > 1.5 * nominal || spacing < 0.5 * nominal {
        return None;
    }
    let p = pair(geometry, red, blue)?;
    (distance_m(p.origin, last) <= reach_m).then_some(p)
}

/// The goal landmark among `regions` (thesis §3.4): cells within the area filter, joined where a
/// red and a blue one lie one cell apart on the plot (the different-colour couples); a group of
/// exactly `cells`² of them, half red (rounded up), in which every cell has a same-colour
/// diagonal neighbour √2 cells away (the same-colour couples) and that spreads like the square
/// pattern, is the goal. Its centre is the mean of its cells. A single-cell goal is the one red
/// region of a cell's area.
pub fn find_goal(
    params: &TrackerParams,
    geometry: &ZenithGeometry,
    regions: &[Region],
) -> Option<GoalFix> {
    let cells: Vec<(Region, PlotPoint)> = regions
        .iter()
        .filter(|r| within(r.area, geometry.goal_cell_area_px, params.area_ratio))
        .map(|r| (*r, geometry.back_project(r.u, r.v, GOAL_HEIGHT_M)))
        .collect();
    let n = geometry.goal_cells as usize;
    let cell = geometry.goal_cell_m;
    let tol = params.spacing_tolerance;
    let fix = |members: &[usize]| {
        let k = members.len() as f64;
        let u = members.iter().map(|&i| cells[i].0.u).sum::<f64>() / k;
        let v = members.iter().map(|&i| cells[i].0.v).sum::<f64>() / k;
        GoalFix {
            u,
            v,
            centre: geometry.back_project(u, v, GOAL_HEIGHT_M),
        }
    };
    if n == 1 {
        let i = cells
            .iter()
            .position(|(r, _)| r.colour == MarkerColour::Red)?;
        return Some(fix(&[i]));
    }
    // Union-find over the different-colour couples one cell apart.
    let mut parent: Vec<usize> = (0..cells.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let apart = |a: usize, b: usize, cells_apart: f64| {
        let d = distance_m(cells[a].1, cells[b].1);
        (d / (cells_apart * cell) - 1.0).abs() <= tol
    };
    for a in 0..cells.len() {
        for b in a + 1..cells.len() {
            if cells[a].0.colour != cells[b].0.colour && apart(a, b, 1.0) {
                let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of_root: Vec<Option<usize>> = vec![None; cells.len()];
    for i in 0..cells.len() {
        let r = root(&mut parent, i);
        let g = *group_of_root[r].get_or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[g].push(i);
    }
    // The spread of an n × n grid of unit spacing: the mean squared distance of its cells from
    // its centre, (n² − 1)/6 per axis.
    let expected_spread = 2.0 * ((n * n) as f64 - 1.0) / 12.0 * cell * cell;
    let mut best: Option<(f64, GoalFix)> = None;
    for members in groups.iter().filter(|g| g.len() == n * n) {
        let reds = members
            .iter()
            .filter(|&&i| cells[i].0.colour == MarkerColour::Red)
            .count();
        if reds != (n * n).div_ceil(2) {
            continue;
        }
        let diagonal_everywhere = members.iter().all(|&a| {
            members.iter().any(|&b| {
                b != a
                    && cells[b].0.colour == cells[a].0.colour
                    && apart(a, b, std::f64::consts::SQRT_2)
            })
        });
        if !diagonal_everywhere {
            continue;
        }
        let k = members.len() as f64;
        let (mx, my) = (
            members.iter().map(|&i| cells[i].1.x_m).sum::<f64>() / k,
            members.iter().map(|&i| cells[i].1.y_m).sum::<f64>() / k,
        );
        let spread = members
            .iter()
            .map(|&i| (cells[i].1.x_m - mx).powi(2) + (cells[i].1.y_m - my).powi(2))
            .sum::<f64>()
            / k;
        let off = (spread / expected_spread).sqrt() - 1.0;
        if off.abs() > tol {
            continue;
        }
        if best.is_none_or(|(c, _)| off.abs() < c) {
            best = Some((off.abs(), fix(members)));
        }
    }
    best.map(|(_, g)| g)
}

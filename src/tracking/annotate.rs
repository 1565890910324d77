//! The thesis's Figure 3.10 overlay: the goal's and the robot's positions (red crosses), the
//! line between them (blue), the region of interest (red square) and the robot's heading
//! (yellow arrow). A lost robot (Figure 3.9) gets a red frame round the whole image instead.

use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_cross_mut, draw_hollow_rect_mut, draw_line_segment_mut};
use imageproc::rect::Rect;

use super::{Track, TrackStatus, Window};

const RED: Rgb<u8> = Rgb([255, 0, 0]);
const BLUE: Rgb<u8> = Rgb([0, 80, 255]);
const YELLOW: Rgb<u8> = Rgb([255, 230, 0]);

/// Length of the heading arrow (pixels).
const ARROW_PX: f32 = 28.0;

fn thick_line(image: &mut RgbImage, a: (f32, f32), b: (f32, f32), colour: Rgb<u8>) {
    for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)] {
        draw_line_segment_mut(image, (a.0 + dx, a.1 + dy), (b.0 + dx, b.1 + dy), colour);
    }
}

fn cross(image: &mut RgbImage, u: f64, v: f64) {
    let (x, y) = (u.floor() as i32, v.floor() as i32);
    for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
        draw_cross_mut(image, RED, x + dx, y + dy);
    }
    let (u, v) = (u as f32, v as f32);
    thick_line(image, (u - 5.0, v), (u + 5.0, v), RED);
    thick_line(image, (u, v - 5.0), (u, v + 5.0), RED);
}

/// `frame` with the overlay of `track` drawn on it; `roi` is the window the tracker searched
/// first ([`super::Tracker::roi`]).
pub fn annotate(frame: &RgbImage, track: &Track, roi: Option<Window>) -> RgbImage {
    let mut image = frame.clone();
    if let Some(w) = roi {
        for grow in 0..2 {
            let rect = Rect::at(w.x0 as i32 - grow, w.y0 as i32 - grow)
                .of_size(w.width + 2 * grow as u32, w.height + 2 * grow as u32);
            draw_hollow_rect_mut(&mut image, rect, RED);
        }
    }
    if let (Some(r), Some(g)) = (track.robot, track.goal) {
        thick_line(
            &mut image,
            (r.x_px as f32, r.y_px as f32),
            (g.x_px as f32, g.y_px as f32),
            BLUE,
        );
    }
    if let Some(g) = track.goal {
        cross(&mut image, g.x_px, g.y_px);
    }
    if let Some(r) = track.robot {
        // World heading to image direction: u along +x, v along −y.
        let (du, dv) = (r.heading_rad.cos() as f32, -r.heading_rad.sin() as f32);
        let (u, v) = (r.x_px as f32, r.y_px as f32);
        let tip = (u + ARROW_PX * du, v + ARROW_PX * dv);
        thick_line(&mut image, (u, v), tip, YELLOW);
        for side in [-1.0f32, 1.0] {
            // Barbs at ±150° from the arrow's direction.
            let (c, s) = (150f32.to_radians().cos(), side * 150f32.to_radians().sin());
            let (bu, bv) = (du * c - dv * s, du * s + dv * c);
            thick_line(
                &mut image,
                tip,
                (tip.0 + 8.0 * bu, tip.1 + 8.0 * bv),
                YELLOW,
            );
        }
        cross(&mut image, r.x_px, r.y_px);
    }
    if track.status == TrackStatus::Lost {
        let (w, h) = image.dimensions();
        for grow in 0..4u32 {
            if w > 2 * grow && h > 2 * grow {
                let rect = Rect::at(grow as i32, grow as i32).of_size(w - 2 * grow, h - 2 * grow);
                draw_hollow_rect_mut(&mut image, rect, RED);
            }
        }
    }
    image
}

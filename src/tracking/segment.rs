//! Colour segmentation (thesis §3.4, Figures 3.7–3.8): RGB → HSV, the importance image, the
//! double-threshold hue segmentation for red and blue, connected components and each region's
//! area and centre of mass.
//!
//! ```text
//!   RGB ─▶ H, S, V ─▶ importance: V ≥ value_min and S ≥ saturation_min (not black, not grey)
//!                   ─▶ class: red if H in the red band, blue if in the blue band, else none
//!                   ─▶ connected components (imageproc, 4-connected, per class)
//!                   ─▶ regions: colour, area, centre of mass (pixel centres at i + 0.5)
//! ```
//!
//! The class image holds 0 (none), 1 (red) or 2 (blue), so one labelling pass finds the regions
//! of both colours (imageproc joins neighbours of equal value only). 4-connectivity keeps the
//! goal's diagonal cells of one colour apart where their corners touch.

use image::{GrayImage, Luma, RgbImage};
use imageproc::region_labelling::{Connectivity, connected_components};

use crate::world::TrackerParams;

/// The two marker colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MarkerColour {
    /// The robot's rear patch and half the goal's cells.
    Red,
    /// The robot's front patch and the other half of the goal's cells.
    Blue,
}

const NONE: u8 = 0;
const RED: u8 = 1;
const BLUE: u8 = 2;

/// A connected region of one colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Its colour.
    pub colour: MarkerColour,
    /// Pixels in it.
    pub area: u32,
    /// Centre of mass, u (pixels, full-image coordinates, pixel centres at i + 0.5).
    pub u: f64,
    /// Centre of mass, v (pixels).
    pub v: f64,
}

/// A window of the image: columns `x0..x0 + width`, rows `y0..y0 + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl Window {
    /// The whole of a `width` × `height` image.
    pub fn full(width: u32, height: u32) -> Window {
        Window {
            x0: 0,
            y0: 0,
            width,
            height,
        }
    }

    /// A `width` × `height` window centred on (u, v), shifted to lie inside a `image_width` ×
    /// `image_height` image (and cut to it when larger).
    pub fn centred(
        u: f64,
        v: f64,
        width: u32,
        height: u32,
        image_width: u32,
        image_height: u32,
    ) -> Window {
        let (w, h) = (width.min(image_width), height.min(image_height));
        let place = |c: f64, size: u32, limit: u32| -> u32 {
            let start = (c - size as f64 / 2.0).round();
            start.clamp(0.0, (limit - size) as f64) as u32
        };
        Window {
            x0: place(u, w, image_width),
            y0: place(v, h, image_height),
            width: w,
            height: h,
        }
    }

    /// Whether the pixel position (u, v) lies inside.
    pub fn contains(&self, u: f64, v: f64) -> bool {
        u >= self.x0 as f64
            && v >= self.y0 as f64
            && u < (self.x0 + self.width) as f64
            && v < (self.y0 + self.height) as f64
    }
}

/// A hue band in sextants of the colour wheel ([0, 6): 0 red, 2 green, 4 blue).
#[derive(Debug, Clone, Copy, PartialEq)]
struct HueBand {
    first: f32,
    last: f32,
}

impl HueBand {
    fn from_rad((first, last): (f64, f64)) -> HueBand {
        let sextant =
            |rad: f64| (rad.rem_euclid(std::f64::consts::TAU) * 3.0 / std::f64::consts::PI) as f32;
        HueBand {
            first: sextant(first),
            last: sextant(last),
        }
    }

    fn contains(&self, h: f32) -> bool {
        if self.first <= self.last {
            h >= self.first && h <= self.last
        } else {
            h >= self.first || h <= self.last
        }
    }
}

/// The segmentation's thresholds, in the integer and sextant forms a pixel is tested in.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Thresholds {
    value_min: u8,
    /// Saturation threshold × 256.
    saturation_min_256: u32,
    red: HueBand,
    blue: HueBand,
}

impl Thresholds {
    /// The class of one sRGB pixel: none (not important, or neither hue), red or blue.
    #[inline]
    fn classify(&self, [r, g, b]: [u8; 3]) -> u8 {
        let max = r.max(g).max(b);
        let min = r.min(g).min(b);
        let chroma = (max - min) as u32;
        // Importance image: V = max / 255, S = chroma / max.
        if max < self.value_min || max == 0 || chroma * 256 < self.saturation_min_256 * max as u32 {
            return NONE;
        }
        let d = chroma as f32;
        let (r, g, b) = (r as f32, g as f32, b as f32);
        let hue = if max as f32 == r {
            let h = (g - b) / d;
            if h < 0.0 { h + 6.0 } else { h }
        } else if max as f32 == g {
            2.0 + (b - r) / d
        } else {
            4.0 + (r - g) / d
        };
        if self.red.contains(hue) {
            RED
        } else if self.blue.contains(hue) {
            BLUE
        } else {
            NONE
        }
    }
}

/// The segmentation of the tracker's parameters, and its class image (kept between frames).
#[derive(Debug, Clone)]
pub struct Segmenter {
    thresholds: Thresholds,
    classes: GrayImage,
}

impl Segmenter {
    /// The segmenter of the tracker's parameters.
    pub fn new(params: &TrackerParams) -> Segmenter {
        Segmenter {
            thresholds: Thresholds {
                value_min: (params.value_min * 255.0).round().clamp(0.0, 255.0) as u8,
                saturation_min_256: (params.saturation_min * 256.0).round().clamp(0.0, 256.0)
                    as u32,
                red: HueBand::from_rad(params.red_hue_rad),
                blue: HueBand::from_rad(params.blue_hue_rad),
            },
            classes: GrayImage::new(0, 0),
        }
    }

    /// The class of one sRGB pixel (see [`Thresholds::classify`]).
    #[cfg(test)]
    fn classify(&self, rgb: [u8; 3]) -> u8 {
        self.thresholds.classify(rgb)
    }

    /// The red and blue regions of `window` in `image`, in the labelling's raster order.
    pub fn regions(&mut self, image: &RgbImage, window: Window) -> Vec<Region> {
        if self.classes.dimensions() != (window.width, window.height) {
            self.classes = GrayImage::new(window.width, window.height);
        }
        let stride = image.width() as usize * 3;
        let raw = image.as_raw();
        let t = self.thresholds;
        let mut any = false;
        for j in 0..window.height {
            let row = (window.y0 + j) as usize * stride + window.x0 as usize * 3;
            let src = &raw[row..row + window.width as usize * 3];
            let out_start = j as usize * window.width as usize;
            let out = &mut self.classes.as_mut()[out_start..out_start + window.width as usize];
            for (o, p) in out.iter_mut().zip(src.chunks_exact(3)) {
                *o = t.classify([p[0], p[1], p[2]]);
                any |= *o != NONE;
            }
        }
        if !any {
            return Vec::new();
        }
        let labels = connected_components(&self.classes, Connectivity::Four, Luma([NONE]));
        // Labels are 1..=n in raster order of first appearance.
        let mut sums: Vec<(u8, u32, f64, f64)> = Vec::new();
        for ((i, j, label), class) in labels
            .enumerate_pixels()
            .map(|(i, j, l)| (i, j, l[0]))
            .zip(self.classes.as_raw().iter())
        {
            if label == 0 {
                continue;
            }
            let k = label as usize - 1;
            if k >= sums.len() {
                sums.resize(k + 1, (NONE, 0, 0.0, 0.0));
            }
            let s = &mut sums[k];
            s.0 = *class;
            s.1 += 1;
            s.2 += i as f64;
            s.3 += j as f64;
        }
        sums.into_iter()
            .filter(|s| s.1 > 0)
            .map(|(class, area, su, sv)| Region {
                colour: if class == RED {
                    MarkerColour::Red
                } else {
                    MarkerColour::Blue
                },
                area,
                u: window.x0 as f64 + su / area as f64 + 0.5,
                v: window.y0 as f64 + sv / area as f64 + 0.5,
            })
            .collect()
    }

    /// The class image of the last call to [`Segmenter::regions`] as an RGB picture (red, blue,
    /// black), for figures like the thesis's Figure 3.8.
    pub fn class_picture(&self) -> RgbImage {
        RgbImage::from_fn(
            self.classes.width(),
            self.classes.height(),
            |i, j| match self.classes.get_pixel(i, j)[0] {
                RED => image::Rgb([255, 0, 0]),
                BLUE => image::Rgb([0, 0, 255]),
                _ => image::Rgb([0, 0, 0]),
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segmenter() -> Segmenter {
        Segmenter::new(&TrackerParams::default())
    }

    #[test]
    fn saturated_red_and_blue_are_classified_and_grey_black_and_green_are_not() {
        let s = segmenter();
        assert_eq!(s.classify([255, 0, 0]), RED);
        assert_eq!(
            s.classify([120, 10, 30]),
            RED,
            "a dark, slightly purple red"
        );
        assert_eq!(s.classify([0, 0, 255]), BLUE);
        assert_eq!(s.classify([20, 60, 200]), BLUE);
        assert_eq!(s.classify([128, 128, 128]), NONE, "grey: no saturation");
        assert_eq!(
            s.classify([200, 150, 150]),
            NONE,
            "pink: too little saturation"
        );
        assert_eq!(s.classify([20, 0, 0]), NONE, "black: too little value");
        assert_eq!(s.classify([40, 160, 30]), NONE, "grass");
        assert_eq!(s.classify([200, 200, 0]), NONE, "yellow");
        assert_eq!(
            s.classify([255, 0, 255]),
            NONE,
            "magenta lies between the bands"
        );
    }

    #[test]
    fn regions_have_their_area_and_centre_of_mass_and_diagonal_cells_stay_apart() {
        let mut img = RgbImage::from_pixel(40, 30, image::Rgb([60, 120, 50]));
        // A 4 × 3 red block at columns 2..6, rows 5..8; a checkerboard of two red and two blue
        // 5 × 5 cells touching at their corners.
        for i in 2..6 {
            for j in 5..8 {
                img.put_pixel(i, j, image::Rgb([230, 10, 10]));
            }
        }
        for (ci, cj, colour) in [
            (0, 0, [250, 0, 0]),
            (1, 1, [250, 0, 0]),
            (1, 0, [0, 0, 250]),
            (0, 1, [0, 0, 250]),
        ] {
            for i in 0..5 {
                for j in 0..5 {
                    img.put_pixel(20 + ci * 5 + i, 10 + cj * 5 + j, image::Rgb(colour));
                }
            }
        }
        let mut s = segmenter();
        let regions = s.regions(&img, Window::full(40, 30));
        assert_eq!(regions.len(), 5, "{regions:?}");
        let block = regions[0];
        assert_eq!((block.colour, block.area), (MarkerColour::Red, 12));
        assert!((block.u - 4.0).abs() < 1e-12 && (block.v - 6.5).abs() < 1e-12);
        assert!(regions[1..].iter().all(|r| r.area == 25));
        // The same through a window: full-image coordinates, only what lies inside.
        let w = Window {
            x0: 1,
            y0: 4,
            width: 10,
            height: 10,
        };
        let inside = s.regions(&img, w);
        assert_eq!(inside.len(), 1);
        assert!((inside[0].u - 4.0).abs() < 1e-12 && (inside[0].v - 6.5).abs() < 1e-12);
    }

    #[test]
    fn a_window_is_centred_and_kept_inside_the_image() {
        let w = Window::centred(240.0, 180.0, 120, 120, 480, 360);
        assert_eq!((w.x0, w.y0, w.width, w.height), (180, 120, 120, 120));
        let w = Window::centred(5.0, 355.0, 120, 120, 480, 360);
        assert_eq!((w.x0, w.y0), (0, 240));
        let w = Window::centred(5.0, 5.0, 600, 120, 480, 360);
        assert_eq!((w.x0, w.width), (0, 480));
    }
}

//! SURF: Speeded-Up Robust Features (Bay, Tuytelaars & Van Gool 2006; Bay, Ess, Tuytelaars &
//! Van Gool 2008), written from the papers and C. Evans's *Notes on the OpenSURF library*.
//!
//! ```text
//!   GrayFrame ─▶ integral image ─▶ box-filter Hessian per octave and layer (det H)
//!             ─▶ 3×3×3 maxima, sub-pixel/sub-scale fit ─▶ strongest max_keypoints
//!             ─▶ orientation (Haar, sliding π/3 window; skipped when upright)
//!             ─▶ descriptor (4×4 sub-regions, 64 or 128 values, unit length)
//! ```
//!
//! The thesis runs OpenCV 2.4's `SURF(hessianThreshold = 0, nOctaves = 4, nOctaveLayers = 2,
//! extended = true)` (§4, p. 47); [`SurfParams::default`] is that setting, plus
//! `max_keypoints = 500` (strongest first), since a threshold of 0 keeps every maximum.
//!
//! Keypoint scale σ = 1.2·L/9 px for (interpolated) filter size L. Positions are pixel
//! coordinates with pixel centres at (i + 0.5, j + 0.5); orientations are counter-clockwise as
//! seen on screen, from +u (CONVENTIONS.md). A [`Surf`] keeps its buffers between frames, so
//! that a frame allocates only its output.

mod descriptor;
mod detect;
mod hessian;
mod integral;
mod lattice;
mod orientation;

pub use detect::filter_size;
pub use integral::IntegralImage;
pub use orientation::fast_atan2;

use serde::{Deserialize, Serialize};

use crate::robot::GrayFrame;

use descriptor::DescriptorPattern;
use hessian::ResponseLayer;
use lattice::BoxImages;
use orientation::OrientationPattern;

/// Border of replicated pixels around the integral image (pixels). Samples further out are
/// clamped to the border, which replicates the edge just the same; a wider border would only
/// spend memory bandwidth.
const BORDER_PX: usize = 8;

/// SURF parameters; the defaults are the thesis's OpenCV setting (§4, p. 47).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfParams {
    /// Minimum determinant of the Hessian for a maximum to count (default: 0, every maximum;
    /// thesis `hessianThreshold`). Determinants are of intensities in [0, 1], area-normalised.
    pub hessian_threshold: f32,
    /// Number of octaves (default: 4, `nOctaves`).
    pub n_octaves: usize,
    /// Layers per octave in which maxima are sought (default: 2, `nOctaveLayers`); each octave
    /// computes two more, below and above.
    pub n_octave_layers: usize,
    /// 128-value descriptors instead of 64 (default: true, `extended`).
    pub extended: bool,
    /// Skip the orientation: every keypoint at 0 (default: false).
    pub upright: bool,
    /// Keep at most this many keypoints, strongest first (default: 500).
    pub max_keypoints: usize,
}

impl Default for SurfParams {
    fn default() -> Self {
        Self {
            hessian_threshold: 0.0,
            n_octaves: 4,
            n_octave_layers: 2,
            extended: true,
            upright: false,
            max_keypoints: 500,
        }
    }
}

/// Parameters that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfParamsError {
    /// `n_octaves` must be 1 to 8 (filter sizes double per octave).
    #[error("SURF n_octaves must be 1 to 8, got {0}")]
    Octaves(usize),
    /// `n_octave_layers` must be 1 to 8.
    #[error("SURF n_octave_layers must be 1 to 8, got {0}")]
    Layers(usize),
    /// The threshold must be a finite number ≥ 0.
    #[error("SURF hessian_threshold must be finite and ≥ 0, got {0}")]
    Threshold(f32),
}

impl SurfParams {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), SurfParamsError> {
        if !(1..=8).contains(&self.n_octaves) {
            return Err(SurfParamsError::Octaves(self.n_octaves));
        }
        if !(1..=8).contains(&self.n_octave_layers) {
            return Err(SurfParamsError::Layers(self.n_octave_layers));
        }
        if !self.hessian_threshold.is_finite() || self.hessian_threshold < 0.0 {
            return Err(SurfParamsError::Threshold(self.hessian_threshold));
        }
        Ok(())
    }

    /// Values per descriptor: 128 when extended, else 64.
    pub fn descriptor_len(&self) -> usize {
        if self.extended { 128 } else { 64 }
    }
}

/// A SURF keypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Keypoint {
    /// Position u (pixels; pixel centres at i + 0.5).
    pub x: f32,
    /// Position v (pixels, down).
    pub y: f32,
    /// Scale σ = 1.2·L/9 (pixels).
    pub scale: f32,
    /// Orientation, counter-clockwise on screen from +u (radians, (−π, π]).
    pub orientation_rad: f32,
    /// Determinant of the Hessian at the maximum (strength).
    pub response: f32,
    /// Sign of the Laplacian: +1 for a dark blob on a light background, −1 for a light blob.
    pub laplacian_sign: i8,
    /// The octave it was found in (0-based).
    pub octave: u8,
}

/// The features of one frame: keypoints (strongest first) and their descriptors, one flat
/// array of `len() × descriptor_len()` values (row `k` belongs to keypoint `k`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Features {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Keypoints, strongest first.
    pub keypoints: Vec<Keypoint>,
    /// Flat descriptors, `keypoints.len() × descriptor_len` values.
    pub descriptors: Vec<f32>,
    /// Values per descriptor (64 or 128).
    pub descriptor_len: usize,
}

impl Features {
    /// Number of keypoints.
    pub fn len(&self) -> usize {
        self.keypoints.len()
    }

    /// Whether there are no keypoints.
    pub fn is_empty(&self) -> bool {
        self.keypoints.is_empty()
    }

    /// The descriptor of keypoint `k`.
    pub fn descriptor(&self, k: usize) -> &[f32] {
        &self.descriptors[k * self.descriptor_len..(k + 1) * self.descriptor_len]
    }
}

/// A SURF extractor with its reusable buffers.
#[derive(Debug, Clone)]
pub struct Surf {
    params: SurfParams,
    integral: IntegralImage,
    octaves: Vec<Vec<ResponseLayer>>,
    scratch: detect::DetectScratch,
    orientation: OrientationPattern,
    descriptor: DescriptorPattern,
    boxes: BoxImages,
}

impl Surf {
    /// An extractor with these parameters.
    pub fn new(params: SurfParams) -> Result<Self, SurfParamsError> {
        params.validate()?;
        Ok(Self {
            params,
            integral: IntegralImage::default(),
            octaves: Vec::new(),
            scratch: detect::DetectScratch::default(),
            orientation: OrientationPattern::default(),
            descriptor: DescriptorPattern::default(),
            boxes: BoxImages::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SurfParams {
        &self.params
    }

    /// Detects and describes the keypoints of a frame.
    pub fn extract(&mut self, frame: &GrayFrame) -> Features {
        self.extract_pixels(
            frame.width() as usize,
            frame.height() as usize,
            frame.pixels(),
        )
    }

    /// Detects and describes the keypoints of `width × height` row-major 8-bit pixels.
    pub fn extract_pixels(&mut self, width: usize, height: usize, pixels: &[u8]) -> Features {
        assert_eq!(
            pixels.len(),
            width * height,
            "pixel buffer does not match the size"
        );
        let dim = self.params.descriptor_len();
        let mut features = Features {
            width: width as u32,
            height: height as u32,
            keypoints: Vec::new(),
            descriptors: Vec::new(),
            descriptor_len: dim,
        };
        if width == 0 || height == 0 {
            return features;
        }
        self.integral.rebuild(width, height, pixels, BORDER_PX);
        self.boxes.invalidate();
        let detections = detect::detect(
            &self.integral,
            self.params.n_octaves,
            self.params.n_octave_layers,
            self.params.hessian_threshold,
            self.params.max_keypoints,
            &mut self.octaves,
            &mut self.scratch,
        );
        features.keypoints.reserve(detections.len());
        features.descriptors.resize(detections.len() * dim, 0.0);
        for (d, out) in detections
            .iter()
            .zip(features.descriptors.chunks_exact_mut(dim))
        {
            let scale = 1.2 * d.filter_size / 9.0;
            let orientation_rad = if self.params.upright {
                0.0
            } else {
                self.orientation
                    .orientation(&self.integral, &mut self.boxes, d.x, d.y, scale)
            };
            self.descriptor.describe(
                &self.integral,
                &mut self.boxes,
                [d.x, d.y],
                scale,
                orientation_rad,
                self.params.extended,
                out,
            );
            features.keypoints.push(Keypoint {
                x: d.x,
                y: d.y,
                scale,
                orientation_rad,
                response: d.response,
                laplacian_sign: d.laplacian_sign,
                octave: d.octave,
            });
        }
        features
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_setting() {
        let p = SurfParams::default();
        assert_eq!(
            (p.hessian_threshold, p.n_octaves, p.n_octave_layers),
            (0.0, 4, 2)
        );
        assert!(p.extended && !p.upright);
        assert_eq!(p.descriptor_len(), 128);
        assert_eq!(p.max_keypoints, 500);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let bad = SurfParams {
            n_octaves: 0,
            ..Default::default()
        };
        assert_eq!(Surf::new(bad).unwrap_err(), SurfParamsError::Octaves(0));
        let bad = SurfParams {
            hessian_threshold: f32::NAN,
            ..Default::default()
        };
        assert!(Surf::new(bad).is_err());
    }

    #[test]
    fn tiny_and_flat_images_give_no_keypoints() {
        let mut surf = Surf::new(SurfParams::default()).unwrap();
        assert!(surf.extract_pixels(5, 3, &[7; 15]).is_empty());
        assert!(surf.extract_pixels(0, 0, &[]).is_empty());
        assert!(surf.extract_pixels(64, 48, &vec![100; 64 * 48]).is_empty());
    }
}

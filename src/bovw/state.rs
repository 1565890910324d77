//! The state vector x ∈ R^(words+3) (thesis §3.3; CONVENTIONS.md, "Learning"):
//!
//! ```text
//!   [h₀ … h_(words−1), ir_near, ir_far, ir_chest] / ‖·‖₂
//!    histogram ÷ largest count   each IR (v − min)/(max − min), clamped to [0, 1]
//! ```
//!
//! Defined for every observation: without an image, or with an image that has no features (or
//! none within a word's distance), the histogram part is all zeros and the IR readings alone
//! are normalised; if those are all zero too (every sensor at its minimum) the state is the
//! zero vector. Never NaN: a non-finite IR reading is taken as the sensor's maximum (+∞, NaN:
//! nothing in range) or minimum (−∞).

use crate::robot::{
    GrayFrame, IR_CHEST_RANGE_MM, IR_FAR_RANGE_MM, IR_NEAR_RANGE_MM, IrReadings, Observation,
};
use crate::vision::{Features, Surf, SurfParams, SurfParamsError};

use super::Dictionary;
use super::histogram::{normalise_by_largest, word_counts};

/// The ranges the IR readings are mapped to [0, 1] over (millimetres, (min, max)); default: the
/// ERS-7's (`robot::IR_*_RANGE_MM`: near 50–500, far 200–1500, chest 100–900).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrRanges {
    /// Head near IR.
    pub near_mm: (f32, f32),
    /// Head far IR.
    pub far_mm: (f32, f32),
    /// Chest (edge) IR.
    pub chest_mm: (f32, f32),
}

impl Default for IrRanges {
    fn default() -> Self {
        Self {
            near_mm: IR_NEAR_RANGE_MM,
            far_mm: IR_FAR_RANGE_MM,
            chest_mm: IR_CHEST_RANGE_MM,
        }
    }
}

impl IrRanges {
    /// The three readings, each mapped to [0, 1] over its range.
    pub fn unit(&self, ir: &IrReadings) -> [f32; 3] {
        [
            unit(ir.near_mm, self.near_mm),
            unit(ir.far_mm, self.far_mm),
            unit(ir.chest_mm, self.chest_mm),
        ]
    }
}

fn unit(v: f32, (min, max): (f32, f32)) -> f32 {
    if v.is_nan() {
        return 1.0;
    }
    let span = max - min;
    if span <= 0.0 {
        return 0.0;
    }
    ((v - min) / span).clamp(0.0, 1.0)
}

/// Why an encoder could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BovwError {
    /// The dictionary was built from descriptors of another length than SURF makes.
    #[error(
        "the dictionary's words have {dictionary} values, SURF's descriptors {surf} (extended = {}): build the dictionary with the same SURF setting",
        *surf == 128
    )]
    DescriptorLength {
        /// The dictionary's descriptor length.
        dictionary: usize,
        /// SURF's.
        surf: usize,
    },
    /// SURF's parameters.
    #[error(transparent)]
    Surf(#[from] SurfParamsError),
}

/// Observation → state: SURF, the dictionary's histogram, the IR readings.
#[derive(Debug, Clone)]
pub struct StateEncoder {
    surf: Surf,
    dictionary: Dictionary,
    ir: IrRanges,
}

impl StateEncoder {
    /// An encoder; refused when SURF's descriptor length is not the dictionary's.
    pub fn new(dictionary: Dictionary, surf: SurfParams) -> Result<StateEncoder, BovwError> {
        if surf.descriptor_len() != dictionary.descriptor_len() {
            return Err(BovwError::DescriptorLength {
                dictionary: dictionary.descriptor_len(),
                surf: surf.descriptor_len(),
            });
        }
        Ok(Self {
            surf: Surf::new(surf)?,
            dictionary,
            ir: IrRanges::default(),
        })
    }

    /// The same encoder with other IR ranges (a world's sensors, say).
    pub fn with_ir_ranges(mut self, ir: IrRanges) -> Self {
        self.ir = ir;
        self
    }

    /// The dictionary.
    pub fn dictionary(&self) -> &Dictionary {
        &self.dictionary
    }

    /// The IR ranges.
    pub fn ir_ranges(&self) -> &IrRanges {
        &self.ir
    }

    /// Length of the state: words + 3.
    pub fn state_len(&self) -> usize {
        self.dictionary.words() + 3
    }

    /// SURF's features of an observation's image (none without an image).
    pub fn features(&mut self, obs: &Observation) -> Features {
        obs.image
            .as_ref()
            .map(|img| self.surf.extract(img))
            .unwrap_or_default()
    }

    /// SURF's features of a frame.
    pub fn features_of(&mut self, frame: &GrayFrame) -> Features {
        self.surf.extract(frame)
    }

    /// The state of an observation (module docs).
    pub fn encode(&mut self, obs: &Observation) -> Vec<f32> {
        let features = self.features(obs);
        self.encode_features(&features, &obs.ir)
    }

    /// The state from features already extracted (the vision module's, say) and the IR readings.
    pub fn encode_features(&mut self, features: &Features, ir: &IrReadings) -> Vec<f32> {
        let mut x = self.histogram(features);
        x.extend_from_slice(&self.ir.unit(ir));
        l2_normalise(&mut x);
        x
    }

    /// The histogram of a frame's features, divided by its largest count; all zeros without
    /// features.
    ///
    /// # Panics
    ///
    /// When the features' descriptors are not of the dictionary's length (features from another
    /// SURF setting than the encoder's: a bug in the caller).
    pub fn histogram(&mut self, features: &Features) -> Vec<f32> {
        if features.is_empty() {
            return vec![0.0; self.dictionary.words()];
        }
        normalise_by_largest(&word_counts(&self.dictionary, &features.descriptors))
    }
}

/// Divides by the L2 norm; an all-zero vector stays zero.
pub fn l2_normalise(x: &mut [f32]) {
    let n2: f64 = x.iter().map(|&v| f64::from(v) * f64::from(v)).sum();
    if n2 > 0.0 {
        let inv = (1.0 / n2.sqrt()) as f32;
        x.iter_mut().for_each(|v| *v *= inv);
    }
}

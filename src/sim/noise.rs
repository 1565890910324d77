//! Seeded random sources: one named ChaCha8 sub-stream per component.
//!
//! Every stream is `ChaCha8Rng::seed_from_u64(seed)` with its stream number set to a fixed
//! 64-bit FNV-1a hash of the component's name, so that adding a consumer never shifts the numbers
//! another one draws. Gaussian samples use Box–Muller with `libm`'s `log` and `cos`, so they do
//! not depend on the host's C library.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::world::fnv1a64;

/// The episode seed of experiment `experiment` of the run of `seed`: FNV-1a-64 of both,
/// little-endian (`seed` then `experiment`), so experiments of one run, and runs of
/// neighbouring seeds, share no episode. The one definition: the learning's simulated backend
/// (`Simulator::new(world, experiment_seed(seed, e))`) and the fake robot's lockstep reset both
/// call it, so the two backends start each experiment alike.
pub fn experiment_seed(seed: u64, experiment: u32) -> u64 {
    let mut bytes = [0u8; 12];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..].copy_from_slice(&experiment.to_le_bytes());
    fnv1a64(&bytes)
}

/// A named, seeded random stream.
#[derive(Debug, Clone)]
pub struct NoiseStream {
    rng: ChaCha8Rng,
}

impl NoiseStream {
    /// The stream `name` of the episode seeded with `seed`.
    pub fn new(seed: u64, name: &str) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(fnv1a64(name.as_bytes()));
        Self { rng }
    }

    /// A standard normal sample (Box–Muller, one sample per call).
    pub fn standard_normal(&mut self) -> f64 {
        // u1 in (0, 1] so that the logarithm stays finite.
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
    }

    /// A normal sample with mean 0 and standard deviation `sigma` (0 when `sigma` is 0, without
    /// drawing: a noise-free world consumes nothing).
    pub fn normal(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            0.0
        } else {
            sigma * self.standard_normal()
        }
    }

    /// A uniform sample in [−half_width, half_width] (0 without drawing when `half_width` is 0).
    pub fn uniform_symmetric(&mut self, half_width: f64) -> f64 {
        if half_width == 0.0 {
            0.0
        } else {
            (2.0 * self.rng.random::<f64>() - 1.0) * half_width
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn experiment_seeds_hash_seed_then_experiment_little_endian() {
        let mut bytes = 5u64.to_le_bytes().to_vec();
        bytes.extend_from_slice(&2u32.to_le_bytes());
        assert_eq!(experiment_seed(5, 2), fnv1a64(&bytes));
        assert_ne!(experiment_seed(5, 2), experiment_seed(5, 3));
        assert_ne!(experiment_seed(5, 2), experiment_seed(6, 2));
    }

    #[test]
    fn streams_are_reproducible_and_independent() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut s = NoiseStream::new(3, "walk");
                move |_| s.standard_normal()
            })
            .collect();
        let b: Vec<f64> = (0..4)
            .map({
                let mut s = NoiseStream::new(3, "walk");
                move |_| s.standard_normal()
            })
            .collect();
        assert_eq!(a, b);
        let mut other = NoiseStream::new(3, "ir_near");
        assert_ne!(a[0], other.standard_normal());
        let mut seed4 = NoiseStream::new(4, "walk");
        assert_ne!(a[0], seed4.standard_normal());
    }

    #[test]
    fn normal_samples_have_the_requested_spread() {
        let mut s = NoiseStream::new(11, "test");
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| s.normal(2.0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.05, "mean {mean}");
        assert!((var.sqrt() - 2.0).abs() < 0.05, "σ {}", var.sqrt());
    }
}

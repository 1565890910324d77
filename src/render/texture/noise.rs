//! Value noise and fractal sums of it, from an integer hash: the same numbers on every machine
//! (no transcendental functions, no platform libm).

/// A well-mixed 32-bit hash of a seed and a lattice point.
pub(crate) fn hash(seed: u32, x: i32, y: i32) -> u32 {
    let mut h = seed ^ 0x9e37_79b9;
    h ^= (x as u32).wrapping_mul(0x85eb_ca6b);
    h = h.rotate_left(13).wrapping_mul(0xc2b2_ae35);
    h ^= (y as u32).wrapping_mul(0x27d4_eb2f);
    h = h.rotate_left(17).wrapping_mul(0x1656_67b1);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^ (h >> 15)
}

/// A uniform number in [0, 1) at a lattice point.
pub(crate) fn lattice(seed: u32, x: i32, y: i32) -> f32 {
    (hash(seed, x, y) >> 8) as f32 / (1u32 << 24) as f32
}

/// Smooth value noise in [0, 1): lattice values at integer points, smoothstep-interpolated.
pub(crate) fn value(seed: u32, x: f32, y: f32) -> f32 {
    let (fx, fy) = (x.floor(), y.floor());
    let (ix, iy) = (fx as i32, fy as i32);
    let (tx, ty) = (x - fx, y - fy);
    let (sx, sy) = (tx * tx * (3.0 - 2.0 * tx), ty * ty * (3.0 - 2.0 * ty));
    let a = lattice(seed, ix, iy);
    let b = lattice(seed, ix + 1, iy);
    let c = lattice(seed, ix, iy + 1);
    let d = lattice(seed, ix + 1, iy + 1);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// A fractal sum of `octaves` value noises, each twice the frequency and half the amplitude of
/// the last, normalised to [0, 1). `x`, `y` are in units of the largest feature.
pub(crate) fn fbm(seed: u32, x: f32, y: f32, octaves: u32) -> f32 {
    let (mut sum, mut amplitude, mut total, mut frequency) = (0.0, 1.0, 0.0, 1.0);
    for k in 0..octaves {
        sum += amplitude
            * value(
                seed.wrapping_add(k.wrapping_mul(0x632b_e5ab)),
                x * frequency,
                y * frequency,
            );
        total += amplitude;
        amplitude *= 0.5;
        frequency *= 2.0;
    }
    sum / total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_noise_stays_in_the_unit_interval_and_is_continuous() {
        let mut last = value(3, 0.0, 0.25);
        for i in 1..2000 {
            let v = value(3, i as f32 * 0.01, 0.25);
            assert!((0.0..1.0).contains(&v));
            assert!((v - last).abs() < 0.05, "jump at {i}");
            last = v;
        }
    }

    #[test]
    fn lattice_values_look_uniform() {
        let n = 10_000;
        let mean: f32 = (0..n).map(|i| lattice(11, i, -i)).sum::<f32>() / n as f32;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }
}

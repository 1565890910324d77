//! Colours for procedural textures, kept away from the marker colours.
//!
//! The zenith tracker finds the robot's marker and the goal landmark by their saturated red and
//! blue (thesis §3.3, Figure 3.6), so nothing else in the scene may look like them. Procedural
//! colours are saturated only in the yellow–green–cyan range (hue 50°–170°; any mix of two such
//! colours stays in it); every other hue, reds, purples and blues included, is kept below 35 %
//! saturation. [`is_marker_like`] is the rule the textures are tested against.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::paint::Rgb;

/// An sRGB colour from hue (degrees), saturation and value (HSV, all in [0, 1] but the hue).
pub(crate) fn hsv(hue_deg: f32, s: f32, v: f32) -> Rgb {
    let h = hue_deg.rem_euclid(360.0) / 60.0;
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r + m, g + m, b + m]
}

/// Hue (degrees), saturation and value of an sRGB colour.
pub(crate) fn to_hsv(c: Rgb) -> (f32, f32, f32) {
    let max = c[0].max(c[1]).max(c[2]);
    let min = c[0].min(c[1]).min(c[2]);
    let d = max - min;
    let s = if max > 0.0 { d / max } else { 0.0 };
    let h = if d <= 0.0 {
        0.0
    } else if max == c[0] {
        60.0 * ((c[1] - c[2]) / d).rem_euclid(6.0)
    } else if max == c[1] {
        60.0 * ((c[2] - c[0]) / d + 2.0)
    } else {
        60.0 * ((c[0] - c[1]) / d + 4.0)
    };
    (h, s, max)
}

#[cfg(test)]
/// Whether a colour could pass for the marker's red or blue: saturation above 0.55, value above
/// 0.25 and a hue within 25° of red (0°) or within 205°–265° (blue).
pub(crate) fn is_marker_like(c: Rgb) -> bool {
    let (h, s, v) = to_hsv(c);
    s > 0.55 && v > 0.25 && (!(25.0..=335.0).contains(&h) || (205.0..=265.0).contains(&h))
}

/// A random colour that is never marker-like: saturated only in yellow–green–cyan.
pub(crate) fn safe_colour(rng: &mut ChaCha8Rng, value: (f32, f32)) -> Rgb {
    let v = rng.random_range(value.0..=value.1);
    if rng.random_bool(0.45) {
        hsv(rng.random_range(50.0..170.0), rng.random_range(0.3..0.9), v)
    } else {
        hsv(rng.random_range(0.0..360.0), rng.random_range(0.0..0.35), v)
    }
}

/// A safe colour whose value differs from `against`'s by at least 0.35 (dark on light or light
/// on dark), so that shapes stand out in a greyscale camera.
pub(crate) fn contrasting(rng: &mut ChaCha8Rng, against: Rgb) -> Rgb {
    let (_, _, v) = to_hsv(against);
    if v > 0.5 {
        safe_colour(rng, (0.03, (v - 0.4).max(0.05)))
    } else {
        safe_colour(rng, ((v + 0.4).min(0.95), 0.97))
    }
}

/// A grey of value `v`, tinted slightly (saturation ≤ 0.12).
pub(crate) fn greyish(rng: &mut ChaCha8Rng, v: f32) -> Rgb {
    hsv(rng.random_range(0.0..360.0), rng.random_range(0.0..0.12), v)
}

/// A slightly tinted grey of a random value in `lo..hi`.
pub(crate) fn greyish_in(rng: &mut ChaCha8Rng, lo: f32, hi: f32) -> Rgb {
    let v = rng.random_range(lo..hi);
    greyish(rng, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn safe_colours_are_never_marker_like() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..20_000 {
            let c = safe_colour(&mut rng, (0.0, 1.0));
            assert!(!is_marker_like(c), "{c:?}");
        }
    }

    #[test]
    fn marker_colours_are_marker_like() {
        assert!(is_marker_like([1.0, 0.0, 0.0]));
        assert!(is_marker_like([0.0, 0.0, 1.0]));
        assert!(is_marker_like([0.1, 0.2, 0.8]));
        assert!(
            !is_marker_like([0.6, 0.45, 0.36]),
            "a brownish brick is not"
        );
    }

    #[test]
    fn hsv_round_trips() {
        for (h, s, v) in [(10.0, 0.5, 0.7), (130.0, 0.9, 0.4), (250.0, 0.2, 0.9)] {
            let (h2, s2, v2) = to_hsv(hsv(h, s, v));
            assert!((h - h2).abs() < 1e-3 && (s - s2).abs() < 1e-5 && (v - v2).abs() < 1e-6);
        }
    }
}

//! The camera's luminance coding: the ERS-7 camera's Y channel is gamma-coded; the vision code
//! expects linear luminance (CONVENTIONS.md, "Cameras and pixels").
//!
//! Assumed curve (unverified on hardware, see `hw-bridge/PROTOCOL.md`): the sRGB transfer
//! function of IEC 61966-2-1 on full-range 8-bit values, `V = Y / 255`:
//!
//! ```text
//!   linear = V / 12.92                      V ≤ 0.04045
//!          = ((V + 0.055) / 1.055)^2.4      otherwise
//! ```
//!
//! Conversions go through 256-entry tables built with `libm`, so they are the same bits on every
//! host. Linear → coded → linear is exact up to level 74 and off by at most one above (a coded
//! step in the highlights spans about 2.3 linear steps); lockstep runs therefore send linear
//! frames and skip both tables.

/// Coded 8-bit luminance → linear 8-bit luminance.
pub fn coded_to_linear_table() -> [u8; 256] {
    let mut table = [0u8; 256];
    for (v, out) in table.iter_mut().enumerate() {
        let c = v as f64 / 255.0;
        let l = if c <= 0.04045 {
            c / 12.92
        } else {
            libm::pow((c + 0.055) / 1.055, 2.4)
        };
        *out = to_byte(l);
    }
    table
}

/// Linear 8-bit luminance → coded 8-bit luminance (what the fake robot sends when free running,
/// so that a client treats it as the real camera).
pub fn linear_to_coded_table() -> [u8; 256] {
    let mut table = [0u8; 256];
    for (v, out) in table.iter_mut().enumerate() {
        let l = v as f64 / 255.0;
        let c = if l <= 0.003_130_8 {
            12.92 * l
        } else {
            1.055 * libm::pow(l, 1.0 / 2.4) - 0.055
        };
        *out = to_byte(c);
    }
    table
}

fn to_byte(unit: f64) -> u8 {
    libm::round(unit.clamp(0.0, 1.0) * 255.0) as u8
}

/// Applies a table to every pixel.
pub fn apply(table: &[u8; 256], pixels: &mut [u8]) {
    for p in pixels {
        *p = table[*p as usize];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_fixes_black_and_white_and_darkens_mid_grey() {
        let t = coded_to_linear_table();
        assert_eq!((t[0], t[255]), (0, 255));
        // sRGB 50 % grey is about 21.4 % linear.
        assert_eq!(t[128], 55);
        assert!(t.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn coding_then_decoding_returns_dark_levels_exactly_and_the_rest_within_one() {
        let (to_lin, to_coded) = (coded_to_linear_table(), linear_to_coded_table());
        for l in 0..=74u8 {
            assert_eq!(to_lin[to_coded[l as usize] as usize], l, "linear {l}");
        }
        for l in 0..=255u8 {
            let back = to_lin[to_coded[l as usize] as usize] as i32;
            assert!(
                (back - l as i32).abs() <= 1,
                "linear {l} came back as {back}"
            );
        }
    }
}

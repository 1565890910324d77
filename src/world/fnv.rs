//! 64-bit FNV-1a: the fixed, documented hash that turns a component's name into its random
//! sub-stream (the simulator's noise streams, the renderer's material streams). Fixed, unlike
//! `std`'s hashers, so that streams do not change between Rust versions.

/// FNV-1a, 64 bit, of `bytes`.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_reference_vector() {
        // FNV-1a 64 of "a" (from the FNV reference test vectors).
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}

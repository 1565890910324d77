//! Depth images on disk: 16-bit greyscale PNG in millimetres along the optical axis.

/// The depth in millimetres as a 16-bit image: 0 where nothing was drawn (infinite depth),
/// otherwise `round(depth_mm)` clamped to 1 … 65535.
pub fn depth_to_mm_image(
    depth_m: &[f32],
    width: u32,
    height: u32,
) -> Option<image::ImageBuffer<image::Luma<u16>, Vec<u16>>> {
    let mm: Vec<u16> = depth_m
        .iter()
        .map(|&d| {
            if d.is_finite() {
                (d as f64 * 1000.0).round().clamp(1.0, 65535.0) as u16
            } else {
                0
            }
        })
        .collect();
    image::ImageBuffer::from_raw(width, height, mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_written_in_millimetres_with_zero_for_nothing() {
        let img = depth_to_mm_image(&[0.3, 1.2345, f32::INFINITY, 100.0], 2, 2).unwrap();
        assert_eq!(img.as_raw(), &vec![300, 1235, 0, 65535]);
    }
}

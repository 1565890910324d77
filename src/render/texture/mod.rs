//! Procedural textures, generated from the world's seed, and texture images from files.
//!
//! Every material gets its own random stream, derived from the world seed and the material's
//! name and index, so adding a wall does not change the others. Textures are painted on a
//! [`Canvas`] in sRGB, encoded as RGBA8 sRGB, and mipmapped on the CPU by averaging in linear
//! light (a box filter), so that distant walls and the grass at grazing angles neither shimmer
//! nor darken.
//!
//! Colours stay clear of the marker's saturated red and blue ([`palette`]).

mod bricks;
mod glyph;
mod graffiti;
mod grass;
mod lab;
mod noise;
mod paint;
pub(crate) mod palette;
mod posters;

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub(crate) use paint::{Canvas, Rgb};

use super::error::RenderError;
use crate::world::{Texture, fnv1a64};

/// An RGBA8 sRGB texture with its mip chain (level 0 first).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TextureImage {
    /// Width of level 0 in texels.
    pub(crate) width: u32,
    /// Height of level 0 in texels.
    pub(crate) height: u32,
    /// The levels, each `max(1, width >> k) × max(1, height >> k) × 4` bytes.
    pub(crate) levels: Vec<Vec<u8>>,
}

/// What a procedural painter draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pattern {
    /// Posters on a painted wall.
    Posters,
    /// A brick wall.
    Bricks,
    /// Graffiti on concrete.
    Graffiti,
    /// Artificial grass.
    Grass,
    /// The lab's walls, unrolled.
    LabWalls,
    /// The lab's floor tiles.
    LabFloor,
    /// The lab's ceiling.
    LabCeiling,
}

impl Pattern {
    /// The pattern of a procedural world-file texture (`None` for files and flat grey).
    pub(crate) fn of(texture: &Texture) -> Option<Pattern> {
        match texture {
            Texture::Posters => Some(Pattern::Posters),
            Texture::Bricks => Some(Pattern::Bricks),
            Texture::Graffiti => Some(Pattern::Graffiti),
            Texture::Grass => Some(Pattern::Grass),
            Texture::Lab => Some(Pattern::LabWalls),
            Texture::File(_) | Texture::Flat(_) => None,
        }
    }
}

/// The random stream of one material: a fixed hash of its name mixed into the world seed, and
/// its index as the ChaCha stream.
pub(crate) fn material_rng(world_seed: u64, name: &str, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(world_seed ^ fnv1a64(name.as_bytes()));
    rng.set_stream(index);
    rng
}

/// Paints `pattern` on a new canvas of `width × height` texels of `texel_m` metres each.
pub(crate) fn paint(
    pattern: Pattern,
    width: usize,
    height: usize,
    texel_m: f32,
    rng: &mut ChaCha8Rng,
) -> Canvas {
    let mut canvas = Canvas::new(width, height, [0.5; 3]);
    match pattern {
        Pattern::Posters => posters::paint(&mut canvas, texel_m, rng),
        Pattern::Bricks => bricks::paint(&mut canvas, texel_m, rng),
        Pattern::Graffiti => graffiti::paint(&mut canvas, texel_m, rng),
        Pattern::Grass => grass::paint(&mut canvas, texel_m, rng),
        Pattern::LabWalls => lab::paint_walls(&mut canvas, texel_m, rng),
        Pattern::LabFloor => lab::paint_floor(&mut canvas, texel_m, rng),
        Pattern::LabCeiling => lab::paint_ceiling(&mut canvas, texel_m, rng),
    }
    canvas
}

/// sRGB-encoded value to linear light.
pub(crate) fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        libm::powf((c + 0.055) / 1.055, 2.4)
    }
}

/// Linear light to an sRGB-encoded value.
pub(crate) fn linear_to_srgb(l: f32) -> f32 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * libm::powf(l, 1.0 / 2.4) - 0.055
    }
}

fn encode(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl TextureImage {
    /// A 1 × 1 texture of one sRGB colour (one level).
    pub(crate) fn solid(colour: Rgb) -> TextureImage {
        TextureImage {
            width: 1,
            height: 1,
            levels: vec![vec![
                encode(colour[0]),
                encode(colour[1]),
                encode(colour[2]),
                255,
            ]],
        }
    }

    /// The canvas as level 0, and its mip chain.
    pub(crate) fn from_canvas(canvas: &Canvas) -> TextureImage {
        let mut level0 = Vec::with_capacity(canvas.pixels.len() * 4);
        for p in &canvas.pixels {
            level0.extend_from_slice(&[encode(p[0]), encode(p[1]), encode(p[2]), 255]);
        }
        TextureImage::with_mips(canvas.width as u32, canvas.height as u32, level0)
    }

    /// RGBA8 sRGB level 0 and the mip chain averaged from it in linear light.
    pub(crate) fn with_mips(width: u32, height: u32, level0: Vec<u8>) -> TextureImage {
        let lut: Vec<f32> = (0..256).map(|i| srgb_to_linear(i as f32 / 255.0)).collect();
        let mut levels = vec![level0];
        let (mut w, mut h) = (width as usize, height as usize);
        while w > 1 || h > 1 {
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let prev = levels.last().map(Vec::as_slice).unwrap_or(&[]);
            let mut next = Vec::with_capacity(nw * nh * 4);
            for y in 0..nh {
                for x in 0..nw {
                    let mut acc = [0.0f32; 4];
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (2 * x + dx).min(w - 1);
                        let sy = (2 * y + dy).min(h - 1);
                        let i = (sy * w + sx) * 4;
                        for k in 0..3 {
                            acc[k] += lut[prev[i + k] as usize];
                        }
                        acc[3] += prev[i + 3] as f32;
                    }
                    for a in &acc[..3] {
                        next.push(encode(linear_to_srgb(a / 4.0)));
                    }
                    next.push((acc[3] / 4.0 + 0.5) as u8);
                }
            }
            levels.push(next);
            (w, h) = (nw, nh);
        }
        TextureImage {
            width,
            height,
            levels,
        }
    }

    /// Decodes an image file's bytes (PNG, JPEG, …; taken as sRGB) with its mip chain; `path`
    /// names it in errors.
    pub(crate) fn decode(
        path: &Path,
        bytes: &[u8],
        max_dimension: u32,
    ) -> Result<TextureImage, RenderError> {
        let image = crate::image_file::decode(bytes).map_err(|e| RenderError::TextureFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let rgba = image.to_rgba8();
        let (w, h) = rgba.dimensions();
        if w > max_dimension || h > max_dimension {
            return Err(RenderError::TextureFile {
                path: path.to_path_buf(),
                message: format!(
                    "{w}×{h} exceeds the device's largest texture, {max_dimension}×{max_dimension}"
                ),
            });
        }
        Ok(TextureImage::with_mips(w, h, rgba.into_raw()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_ends_at_one_texel_and_keeps_the_mean() {
        let mut canvas = Canvas::new(6, 4, [0.0; 3]);
        for (i, p) in canvas.pixels.iter_mut().enumerate() {
            *p = if i % 2 == 0 { [1.0; 3] } else { [0.0; 3] };
        }
        let t = TextureImage::from_canvas(&canvas);
        let sizes: Vec<usize> = t.levels.iter().map(Vec::len).collect();
        assert_eq!(sizes, vec![6 * 4 * 4, 3 * 2 * 4, 4]);
        // Half white, half black in linear light is linear 0.5, sRGB ≈ 0.735.
        let v = t.levels[1][0] as f32 / 255.0;
        assert!((srgb_to_linear(v) - 0.5).abs() < 0.01, "{v}");
    }

    #[test]
    fn textures_are_a_function_of_the_seed() {
        let a = paint(
            Pattern::Posters,
            64,
            32,
            0.004,
            &mut material_rng(7, "wall", 0),
        );
        let b = paint(
            Pattern::Posters,
            64,
            32,
            0.004,
            &mut material_rng(7, "wall", 0),
        );
        let c = paint(
            Pattern::Posters,
            64,
            32,
            0.004,
            &mut material_rng(7, "wall", 1),
        );
        assert_eq!(a.pixels, b.pixels);
        assert_ne!(a.pixels, c.pixels);
    }

    #[test]
    fn no_procedural_texture_has_marker_coloured_texels() {
        for (k, pattern) in [
            Pattern::Posters,
            Pattern::Bricks,
            Pattern::Graffiti,
            Pattern::Grass,
            Pattern::LabWalls,
            Pattern::LabFloor,
            Pattern::LabCeiling,
        ]
        .into_iter()
        .enumerate()
        {
            for seed in 0..3 {
                let mut rng = material_rng(seed, "marker-test", k as u64);
                let canvas = paint(pattern, 400, 300, 0.004, &mut rng);
                let bad = canvas
                    .pixels
                    .iter()
                    .filter(|p| palette::is_marker_like(**p))
                    .count();
                assert_eq!(bad, 0, "{pattern:?} seed {seed}: {bad} marker-like texels");
            }
        }
    }
}

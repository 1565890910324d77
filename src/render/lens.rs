//! Lens distortion for the robot camera (`robot_camera.distortion`, e.g. Tekkotsu's 208×160
//! calibration): the scene is drawn through an ideal pinhole wide enough to cover the distorted
//! field of view, then every output pixel takes the value where its ray lands in that image.
//!
//! ```text
//!   output pixel (i + 0.5, j + 0.5) ─ (u − cx)/fx, (v − cy)/fy ─▶ distorted (x_d, y_d)
//!        ─ invert Brown–Conrady ─▶ ideal (x, y) ─ cx' + fx·x, cy' + fy·y ─▶ pixel of the wide
//!        pinhole image: grey sampled bilinearly, depth taken from the nearest pixel
//! ```
//!
//! The model is OpenCV's (Brown–Conrady), coefficients (k1, k2, p1, p2, k3) in that order:
//! r² = x² + y², x_d = x·(1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2x²), and likewise
//! y_d = y·(…) + p1 (r² + 2y²) + 2 p2 x y. The map is computed once, on the CPU.

use super::camera::Pinhole;
use super::error::RenderError;
use super::readback::Readback;

/// Brown–Conrady lens distortion, coefficients as in the world file: (k1, k2, p1, p2, k3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrownConrady {
    /// The coefficients (k1, k2, p1, p2, k3).
    pub coefficients: [f64; 5],
}

impl BrownConrady {
    /// Distorted normalised coordinates of the ideal ones.
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3] = self.coefficients;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        (
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// Ideal normalised coordinates of distorted ones (fixed-point iteration, as OpenCV's
    /// `undistortPoints`), or `None` where it does not converge to 1e-9.
    pub fn undistort(&self, xd: f64, yd: f64) -> Option<(f64, f64)> {
        let [k1, k2, p1, p2, k3] = self.coefficients;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..200 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
            if radial <= 0.0 {
                return None;
            }
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
            (x, y) = ((xd - dx) / radial, (yd - dy) / radial);
        }
        let (ex, ey) = self.distort(x, y);
        ((ex - xd).abs() < 1e-9 && (ey - yd).abs() < 1e-9).then_some((x, y))
    }
}

/// The wide ideal pinhole to draw into, and for every output pixel (row-major) where its
/// centre lands in that pinhole's image (pixels).
pub(crate) fn undistortion_map(
    output: &Pinhole,
    lens: &BrownConrady,
    max_dimension: u32,
) -> Result<(Pinhole, Vec<[f32; 2]>), RenderError> {
    let unsupported = |message: String| RenderError::Unsupported {
        field: "robot_camera.distortion".into(),
        message,
    };
    let (w, h) = (output.width as usize, output.height as usize);
    let mut ideal = Vec::with_capacity(w * h);
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for j in 0..h {
        for i in 0..w {
            let xd = (i as f64 + 0.5 - output.cx) / output.fx;
            let yd = (j as f64 + 0.5 - output.cy) / output.fy;
            let (x, y) = lens.undistort(xd, yd).ok_or_else(|| {
                unsupported(format!(
                    "the lens model cannot be inverted at pixel ({i}, {j}); check the coefficients"
                ))
            })?;
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            ideal.push((x, y));
        }
    }
    // Two pixels of margin around what the output needs, at the output's focal lengths.
    let margin = 2.0;
    let wide = Pinhole {
        width: ((x1 - x0) * output.fx + 2.0 * margin).ceil() as u32,
        height: ((y1 - y0) * output.fy + 2.0 * margin).ceil() as u32,
        fx: output.fx,
        fy: output.fy,
        cx: margin - x0 * output.fx,
        cy: margin - y0 * output.fy,
    };
    if wide.width > max_dimension.min(8 * output.width)
        || wide.height > max_dimension.min(8 * output.height)
    {
        return Err(unsupported(format!(
            "the undistorted view would need {}×{} pixels; the lens bends too much",
            wide.width, wide.height
        )));
    }
    let map = ideal
        .into_iter()
        .map(|(x, y)| {
            [
                (wide.cx + wide.fx * x) as f32,
                (wide.cy + wide.fy * y) as f32,
            ]
        })
        .collect();
    Ok((wide, map))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEKKOTSU: BrownConrady = BrownConrady {
        coefficients: [-0.147005, 0.38485, -0.00347777, 0.00012873, 0.0],
    };

    #[test]
    fn undistortion_inverts_distortion_over_the_image() {
        for (x, y) in [(0.0, 0.0), (0.5, 0.4), (-0.55, 0.42), (0.3, -0.45)] {
            let (xd, yd) = TEKKOTSU.distort(x, y);
            let (bx, by) = TEKKOTSU.undistort(xd, yd).unwrap();
            assert!((bx - x).abs() < 1e-8 && (by - y).abs() < 1e-8);
        }
    }

    #[test]
    fn the_map_sends_each_output_pixel_to_its_ideal_ray() {
        let out = Pinhole {
            width: 208,
            height: 160,
            fx: 198.8,
            fy: 200.3,
            cx: 102.7,
            cy: 85.0,
        };
        let (wide, map) = undistortion_map(&out, &TEKKOTSU, 8192).unwrap();
        for (i, j) in [(0usize, 0usize), (103, 80), (207, 159), (10, 150)] {
            let [u, v] = map[j * 208 + i];
            let (x, y) = (
                (u as f64 - wide.cx) / wide.fx,
                (v as f64 - wide.cy) / wide.fy,
            );
            let (xd, yd) = TEKKOTSU.distort(x, y);
            assert!((out.cx + out.fx * xd - (i as f64 + 0.5)).abs() < 1e-3);
            assert!((out.cy + out.fy * yd - (j as f64 + 0.5)).abs() < 1e-3);
            assert!(u >= 0.0 && v >= 0.0 && (u as u32) < wide.width && (v as u32) < wide.height);
        }
    }
}

/// The remap pass on the device: the map as a texture, the distorted output targets and their
/// staging buffers.
#[derive(Debug)]
pub(crate) struct LensRemap {
    pub(crate) output: Pinhole,
    pub(crate) gray: wgpu::Texture,
    gray_view: wgpu::TextureView,
    pub(crate) depth: wgpu::Texture,
    depth_view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    gray_pipeline: wgpu::RenderPipeline,
    gray_and_depth_pipeline: wgpu::RenderPipeline,
    pub(crate) gray_readback: Readback,
    pub(crate) depth_readback: Readback,
}

impl LensRemap {
    /// Builds the pass from the wide pinhole's grey and depth-bits views.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        output: Pinhole,
        map: &[[f32; 2]],
        wide_gray: &wgpu::TextureView,
        wide_depth: &wgpu::TextureView,
        gray_format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
    ) -> LensRemap {
        let size = wgpu::Extent3d {
            width: output.width,
            height: output.height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let target_usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let gray = texture("distorted grey", gray_format, target_usage);
        let depth = texture("distorted depth", depth_format, target_usage);
        let lookup = texture(
            "undistortion map",
            wgpu::TextureFormat::Rg32Float,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &lookup,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(map),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(8 * output.width),
                rows_per_image: Some(output.height),
            },
            size,
        );
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let tex = |sample_type| wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lens"),
            entries: &[
                entry(0, tex(wgpu::TextureSampleType::Float { filterable: true })),
                entry(1, tex(wgpu::TextureSampleType::Uint)),
                entry(2, tex(wgpu::TextureSampleType::Float { filterable: false })),
                entry(
                    3,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                ),
            ],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("bilinear, clamped"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let lookup_view = lookup.create_view(&Default::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lens"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(wide_gray),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(wide_depth),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&lookup_view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lens.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/lens.wgsl").into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lens"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let target = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let pipeline = |entry: &str, targets: &[Option<wgpu::ColorTargetState>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_fullscreen"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        LensRemap {
            output,
            gray_view: gray.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            gray,
            depth,
            bind_group,
            gray_pipeline: pipeline("fs_gray", &[target(gray_format)]),
            gray_and_depth_pipeline: pipeline(
                "fs_gray_and_depth",
                &[target(gray_format), target(depth_format)],
            ),
            gray_readback: Readback::new(
                device,
                "distorted grey readback",
                output.width,
                output.height,
                gray_format.block_copy_size(None).unwrap_or(1),
            ),
            depth_readback: Readback::new(
                device,
                "distorted depth readback",
                output.width,
                output.height,
                4,
            ),
        }
    }

    /// Records the remap of the wide image (and depth) into the distorted output.
    pub(crate) fn encode(&self, encoder: &mut wgpu::CommandEncoder, with_depth: bool) {
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let attachments = [attachment(&self.gray_view), attachment(&self.depth_view)];
        let used = 1 + usize::from(with_depth);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lens"),
            color_attachments: &attachments[..used],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(if with_depth {
            &self.gray_and_depth_pipeline
        } else {
            &self.gray_pipeline
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

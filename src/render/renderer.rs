//! The renderer: everything on the device is made once in [`Renderer::new`]; a frame only
//! writes uniforms (the camera's, and for the zenith view the robot's and the occluders' model
//! matrices), draws, and reads back.

use nalgebra::{Isometry3, Matrix4};
use wgpu::util::DeviceExt;

use super::camera::{Pinhole, world_from_zenith_camera};
use super::error::RenderError;
use super::lens::{BrownConrady, LensRemap, undistortion_map};
use super::readback::{Readback, submit_and_read_back};
use super::scene::{
    Mesh, Patch, Vertex, build_static_scene, occluder_mesh, patch_mesh, robot_mesh,
};
use super::schedule::{light_scale_at, occluder_position_at};
use super::texture::TextureImage;
use crate::robot::GrayFrame;
use crate::world::{Assets, Lighting, Occluder, World};

/// Near plane of the robot camera (metres): the head can touch a wall.
pub const ROBOT_NEAR_M: f64 = 0.005;
/// Near plane of the zenith camera (metres).
pub const ZENITH_NEAR_M: f64 = 0.05;

/// Colour format of the robot camera: linear 8-bit luminance (the vision code assumes linear
/// intensities, CONVENTIONS.md).
pub const ROBOT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
/// Colour format of the zenith camera: 8-bit sRGB, like a webcam.
pub const ZENITH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth-buffer format of both cameras (reverse-z, so 32-bit float keeps its precision far
/// away).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Format of the robot camera's metric depth: the bits of an f32, metres along the optical axis.
pub const METRIC_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// The moving parts of the scene at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneState {
    /// The robot's body frame in the world (drawn in the zenith view only).
    pub world_from_body: Isometry3<f64>,
    /// Simulated time (seconds): it drives the light schedule and the occluders.
    pub time_s: f64,
}

/// One robot-camera frame: the image and, per pixel, the depth.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotView {
    /// Linear greyscale, 8 bits.
    pub image: GrayFrame,
    /// Metres along the optical axis, row-major like the image; `f32::INFINITY` where nothing
    /// was drawn.
    pub depth_m: Vec<f32>,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CameraUniform {
    clip_from_world: [[f32; 4]; 4],
    to_light: [f32; 4],
    light: [f32; 4],
}

/// A colour + depth target with its pipeline, uniforms and staging buffers.
///
/// The metric depth of the robot camera is a second colour attachment (the bits of the f32 view
/// z of the nearest surface, in `R32Uint`) rather than a copy of the depth buffer: depth-buffer
/// copies and float render targets are not available everywhere (wgpu's GL backend lacks
/// both); integer targets and their copies are.
#[derive(Debug)]
struct Target {
    pinhole: Pinhole,
    near_m: f64,
    colour: wgpu::Texture,
    colour_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    uniform: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
    pipeline: wgpu::RenderPipeline,
    colour_readback: Readback,
    metric: Option<MetricDepth>,
    /// One bind group per texture, with this camera's sampler.
    materials: Vec<wgpu::BindGroup>,
}

/// The metric-depth attachment of a target and the pipeline that writes it.
#[derive(Debug)]
struct MetricDepth {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    pipeline: wgpu::RenderPipeline,
    readback: Readback,
}

/// A vertex and index buffer rewritten from the CPU.
#[derive(Debug)]
struct DynamicMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    vertex_capacity: usize,
    index_capacity: usize,
}

impl DynamicMesh {
    fn new(
        device: &wgpu::Device,
        label: &str,
        vertex_capacity: usize,
        index_capacity: usize,
    ) -> Self {
        let (vertex_capacity, index_capacity) = (vertex_capacity.max(4), index_capacity.max(6));
        Self {
            vertices: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (vertex_capacity * std::mem::size_of::<Vertex>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            indices: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (index_capacity * 4) as u64,
                usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            index_count: 0,
            vertex_capacity,
            index_capacity,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, label: &str, mesh: &Mesh) {
        if mesh.vertices.len() > self.vertex_capacity || mesh.indices.len() > self.index_capacity {
            *self = DynamicMesh::new(
                device,
                label,
                mesh.vertices.len() * 2,
                mesh.indices.len() * 2,
            );
        }
        if !mesh.indices.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&mesh.vertices));
            queue.write_buffer(&self.indices, 0, bytemuck::cast_slice(&mesh.indices));
        }
        self.index_count = mesh.indices.len() as u32;
    }
}

/// Draws one texture's triangles of the static scene.
#[derive(Debug, Clone, Copy)]
struct Batch {
    material: usize,
    first_index: u32,
    index_count: u32,
}

/// The headless renderer of one world: robot camera (linear grey + depth) and zenith camera
/// (sRGB). Build it once per process and render many frames.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use aibo_nav::render::{Renderer, SceneState, request_device};
/// use aibo_nav::world::resolve;
/// let tmaze = resolve("tmaze")?; // a built-in name, or a world file
/// let gpu = request_device()?;
/// let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &tmaze.world, &tmaze.assets)?;
/// let state = SceneState { world_from_body: nalgebra::Isometry3::identity(), time_s: 0.0 };
/// let top = renderer.render_zenith(&state)?;
/// top.save("zenith.png")?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    robot: Target,
    /// The robot camera's lens, when the world gives distortion coefficients.
    lens: Option<LensRemap>,
    zenith: Target,
    world_from_zenith: Isometry3<f64>,
    static_vertices: wgpu::Buffer,
    static_indices: wgpu::Buffer,
    batches: Vec<Batch>,
    patches: DynamicMesh,
    /// The robot's box and marker in its body frame (zenith view only).
    robot_batch: Batch,
    /// Each occluder's rectangle about its own origin (zenith view only).
    occluder_batches: Vec<Batch>,
    /// The occluders present in the current zenith frame (kept to reuse its allocation).
    present: Vec<usize>,
    /// Model matrices: slot 0 identity, slot 1 the robot, slot 2 + i occluder i.
    models: wgpu::Buffer,
    model_group: wgpu::BindGroup,
    model_stride: u32,
    lighting: Lighting,
    occluders: Vec<Occluder>,
}

fn uniform_of(clip_from_world: &Matrix4<f64>, lighting: &Lighting, time_s: f64) -> CameraUniform {
    let m = mat4_f32(clip_from_world);
    // World::load normalises the direction, but a Lighting built in code need not be unit
    // (Lighting::default()'s is about 1.06 long): the shader takes it as a unit vector.
    let (x, y, z) = lighting.direction;
    let n = (x * x + y * y + z * z).sqrt();
    let (x, y, z) = if n > 0.0 {
        (x / n, y / n, z / n)
    } else {
        (x, y, z)
    };
    let scale = light_scale_at(lighting, time_s);
    CameraUniform {
        clip_from_world: m,
        to_light: [-x as f32, -y as f32, -z as f32, 0.0],
        light: [
            (lighting.ambient * scale) as f32,
            (lighting.directional * scale) as f32,
            0.0,
            0.0,
        ],
    }
}

impl Renderer {
    /// Builds the scene of `world` on `device`: textures (procedural ones painted from the
    /// world's seed; `File` images read from `assets`: a folder such as the world file's own,
    /// or a built-in world's compiled-in files, [`crate::world::ResolvedWorld::assets`]),
    /// meshes, pipelines and targets.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        world: &World,
        assets: impl Into<Assets>,
    ) -> Result<Self, RenderError> {
        let assets = assets.into();
        let max_dim = device.limits().max_texture_dimension_2d;
        for (field, w, h) in [
            (
                "robot_camera",
                world.robot_camera.width,
                world.robot_camera.height,
            ),
            (
                "zenith_camera",
                world.zenith_camera.width,
                world.zenith_camera.height,
            ),
        ] {
            if w == 0 || h == 0 || w > max_dim || h > max_dim {
                return Err(RenderError::Unsupported {
                    field: format!("{field}.width/height"),
                    message: format!("{w}×{h} must be between 1 and {max_dim} on this device"),
                });
            }
        }
        // With a lens, the scene is drawn through a wider ideal pinhole and remapped (lens.rs).
        let robot_output = Pinhole::robot(&world.robot_camera);
        let (robot_pinhole, lens_map) = match world.robot_camera.distortion {
            Some(coefficients) => {
                let (wide, map) =
                    undistortion_map(&robot_output, &BrownConrady { coefficients }, max_dim)?;
                (wide, Some(map))
            }
            None => (robot_output, None),
        };
        let scene = build_static_scene(world, &assets, max_dim)?;
        let scope_validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let scope_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);

        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let model_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("model"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(MODEL_BYTES),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[
                Some(&camera_layout),
                Some(&material_layout),
                Some(&model_layout),
            ],
            immediate_size: 0,
        });
        // The robot camera samples trilinearly (its views are oblique and the vision code
        // should not see mip seams); the zenith camera looks straight down at nearly constant
        // scale, where the nearest mip level, filtered bilinearly, looks the same and is cheaper.
        let sampler = |label: &str, mipmap_filter: wgpu::MipmapFilterMode| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(label),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                address_mode_w: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter,
                ..Default::default()
            })
        };
        let robot_sampler = sampler("trilinear, repeating", wgpu::MipmapFilterMode::Linear);
        let zenith_sampler = sampler(
            "bilinear, nearest mip, repeating",
            wgpu::MipmapFilterMode::Nearest,
        );
        let views: Vec<wgpu::TextureView> = scene
            .textures
            .iter()
            .enumerate()
            .map(|(i, t)| {
                upload_texture(device, queue, t, i)
                    .create_view(&wgpu::TextureViewDescriptor::default())
            })
            .collect();
        let materials_with = |sampler: &wgpu::Sampler| -> Vec<wgpu::BindGroup> {
            views
                .iter()
                .map(|view| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("material"),
                        layout: &material_layout,
                        entries: &[
                            wgpu::BindGroupEntry {
                                binding: 0,
                                resource: wgpu::BindingResource::TextureView(view),
                            },
                            wgpu::BindGroupEntry {
                                binding: 1,
                                resource: wgpu::BindingResource::Sampler(sampler),
                            },
                        ],
                    })
                })
                .collect()
        };

        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut batches = Vec::new();
        for (material, mesh) in &scene.parts {
            if mesh.indices.is_empty() {
                continue;
            }
            let base = vertices.len() as u32;
            batches.push(Batch {
                material: *material,
                first_index: indices.len() as u32,
                index_count: mesh.indices.len() as u32,
            });
            vertices.extend_from_slice(&mesh.vertices);
            indices.extend(mesh.indices.iter().map(|i| i + base));
        }
        let mut append = |mesh: &Mesh| {
            let base = vertices.len() as u32;
            let batch = Batch {
                material: WHITE_MATERIAL,
                first_index: indices.len() as u32,
                index_count: mesh.indices.len() as u32,
            };
            vertices.extend_from_slice(&mesh.vertices);
            indices.extend(mesh.indices.iter().map(|i| i + base));
            batch
        };
        let mut robot_local = Mesh::default();
        robot_mesh(&world.robot, &mut robot_local);
        let robot_batch = append(&robot_local);
        let occluder_batches: Vec<Batch> = world
            .occluders
            .iter()
            .map(|o| {
                let mut mesh = Mesh::default();
                occluder_mesh(o, &mut mesh);
                append(&mesh)
            })
            .collect();
        let static_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("static vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let static_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("static indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });

        let mut robot = Target::new(
            device,
            &shader,
            &layout,
            &camera_layout,
            robot_pinhole,
            ROBOT_NEAR_M,
            ROBOT_FORMAT,
            "fs_gray",
            true,
        );
        let mut zenith = Target::new(
            device,
            &shader,
            &layout,
            &camera_layout,
            Pinhole::zenith(&world.zenith_camera),
            ZENITH_NEAR_M,
            ZENITH_FORMAT,
            "fs_color",
            false,
        );
        robot.materials = materials_with(&robot_sampler);
        let lens = match (lens_map, robot.metric.as_ref()) {
            (Some(map), Some(metric)) => Some(LensRemap::new(
                device,
                queue,
                robot_output,
                &map,
                &robot.colour_view,
                &metric.view,
                ROBOT_FORMAT,
                METRIC_DEPTH_FORMAT,
            )),
            _ => None,
        };
        zenith.materials = materials_with(&zenith_sampler);
        let model_stride = (MODEL_BYTES as u32)
            .next_multiple_of(device.limits().min_uniform_buffer_offset_alignment);
        let models = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("models"),
            size: model_stride as u64 * (2 + world.occluders.len() as u64),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(
            &models,
            0,
            bytemuck::cast_slice(&mat4_f32(&Matrix4::identity())),
        );
        let model_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("models"),
            layout: &model_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &models,
                    offset: 0,
                    size: wgpu::BufferSize::new(MODEL_BYTES),
                }),
            }],
        });
        let patches = DynamicMesh::new(device, "patches", 64, 96);

        let memory = pollster::block_on(scope_memory.pop());
        let validation = pollster::block_on(scope_validation.pop());
        if let Some(e) = memory.or(validation) {
            return Err(RenderError::Gpu {
                message: e.to_string(),
            });
        }
        Ok(Renderer {
            device: device.clone(),
            queue: queue.clone(),
            robot,
            lens,
            zenith,
            world_from_zenith: world_from_zenith_camera(&world.zenith_camera),
            static_vertices,
            static_indices,
            batches,
            patches,
            robot_batch,
            occluder_batches,
            present: Vec::with_capacity(world.occluders.len()),
            models,
            model_group,
            model_stride,
            lighting: world.lighting.clone(),
            occluders: world.occluders.clone(),
        })
    }

    /// The robot camera's pinhole (its intrinsics; with a lens, the image is distorted
    /// around it as `robot_camera.distortion` says).
    pub fn robot_pinhole(&self) -> Pinhole {
        self.lens.as_ref().map_or(self.robot.pinhole, |l| l.output)
    }

    /// The zenith camera's pinhole.
    pub fn zenith_pinhole(&self) -> Pinhole {
        self.zenith.pinhole
    }

    /// The zenith camera's pose in the world (computer-vision camera frame).
    pub fn world_from_zenith(&self) -> Isometry3<f64> {
        self.world_from_zenith
    }

    /// Replaces the calibration patches drawn in both cameras (none by default).
    pub fn set_patches(&mut self, patches: &[Patch]) {
        let mut mesh = Mesh::default();
        patch_mesh(patches, &mut mesh);
        self.patches
            .write(&self.device, &self.queue, "patches", &mesh);
    }

    /// Renders the robot camera at `world_from_camera` (a computer-vision camera frame: +z
    /// optical axis, +x image right, +y image down) and reads back the image and the depth.
    /// The robot's own body is never drawn in this view.
    pub fn render_robot(
        &mut self,
        world_from_camera: &Isometry3<f64>,
        state: &SceneState,
    ) -> Result<RobotView, RenderError> {
        let (grey, depth) = self.draw_robot(world_from_camera, state, true)?;
        let p = self.robot_pinhole();
        let depth_bytes = depth.unwrap_or_default();
        let depth_m = depth_bytes
            .chunks_exact(4)
            .map(|b| {
                let z = f32::from_bits(u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
                if z > 0.0 { z } else { f32::INFINITY }
            })
            .collect();
        Ok(RobotView {
            image: gray_frame(p, grey)?,
            depth_m,
        })
    }

    /// Renders the robot camera's image only (no depth readback): what the simulated robot's
    /// observations carry.
    pub fn render_robot_image(
        &mut self,
        world_from_camera: &Isometry3<f64>,
        state: &SceneState,
    ) -> Result<GrayFrame, RenderError> {
        let (grey, _) = self.draw_robot(world_from_camera, state, false)?;
        gray_frame(self.robot_pinhole(), grey)
    }

    /// Renders the zenith camera (sRGB): the plot from above with the robot at
    /// `state.world_from_body`, the occluders and the light of `state.time_s`.
    pub fn render_zenith(&mut self, state: &SceneState) -> Result<image::RgbImage, RenderError> {
        let robot = mat4_f32(&state.world_from_body.to_homogeneous());
        self.queue.write_buffer(
            &self.models,
            self.model_stride as u64,
            bytemuck::cast_slice(&robot),
        );
        // The occluders present now, in a list kept between frames (no allocation per frame).
        let mut present = std::mem::take(&mut self.present);
        present.clear();
        for (i, o) in self.occluders.iter().enumerate() {
            if let Some((x, y)) = occluder_position_at(o, state.time_s) {
                let at = mat4_f32(&Matrix4::new_translation(&nalgebra::Vector3::new(
                    x, y, o.height_m,
                )));
                let slot = 2 + i as u32;
                self.queue.write_buffer(
                    &self.models,
                    (slot * self.model_stride) as u64,
                    bytemuck::cast_slice(&at),
                );
                present.push(i);
            }
        }
        let clip_from_world = self.zenith.pinhole.clip_from_camera(self.zenith.near_m)
            * self.world_from_zenith.inverse().to_homogeneous();
        let uniform = uniform_of(&clip_from_world, &self.lighting, state.time_s);
        self.queue
            .write_buffer(&self.zenith.uniform, 0, bytemuck::bytes_of(&uniform));
        let mut encoder = self.encode(&self.zenith, None, Some(&present));
        self.present = present;
        self.zenith.colour_readback.encode_copy(
            &mut encoder,
            &self.zenith.colour,
            wgpu::TextureAspect::All,
        );
        let mut rgba = submit_and_read_back(
            &self.device,
            &self.queue,
            encoder.finish(),
            &[&self.zenith.colour_readback],
        )?;
        let rgba = rgba.pop().unwrap_or_default();
        let mut rgb = Vec::with_capacity(rgba.len() / 4 * 3);
        for p in rgba.chunks_exact(4) {
            rgb.extend_from_slice(&p[..3]);
        }
        let p = self.zenith.pinhole;
        image::RgbImage::from_raw(p.width, p.height, rgb).ok_or_else(|| RenderError::Readback {
            message: "zenith readback has the wrong size".into(),
        })
    }

    fn draw_robot(
        &mut self,
        world_from_camera: &Isometry3<f64>,
        state: &SceneState,
        with_depth: bool,
    ) -> Result<(Vec<u8>, Option<Vec<u8>>), RenderError> {
        let clip_from_world = self.robot.pinhole.clip_from_camera(self.robot.near_m)
            * world_from_camera.inverse().to_homogeneous();
        let uniform = uniform_of(&clip_from_world, &self.lighting, state.time_s);
        self.queue
            .write_buffer(&self.robot.uniform, 0, bytemuck::bytes_of(&uniform));
        let t = &self.robot;
        // Depth is drawn only when asked: the lens's grey-only remap (`fs_gray` in lens.wgsl)
        // never reads the wide depth bits (its bind group still holds their texture, unread).
        let metric = t.metric.as_ref().filter(|_| with_depth);
        let mut encoder = self.encode(t, metric, None);
        let all = wgpu::TextureAspect::All;
        // The grey's staging buffer, then the depth's when asked for.
        let (grey, depth) = if let Some(lens) = &self.lens {
            lens.encode(&mut encoder, with_depth);
            lens.gray_readback
                .encode_copy(&mut encoder, &lens.gray, all);
            let depth = with_depth.then(|| {
                lens.depth_readback
                    .encode_copy(&mut encoder, &lens.depth, all);
                &lens.depth_readback
            });
            (&lens.gray_readback, depth)
        } else {
            t.colour_readback.encode_copy(&mut encoder, &t.colour, all);
            let depth = metric.map(|m| {
                m.readback.encode_copy(&mut encoder, &m.texture, all);
                &m.readback
            });
            (&t.colour_readback, depth)
        };
        let both = [grey, depth.unwrap_or(grey)];
        let readbacks = &both[..1 + usize::from(depth.is_some())];
        let mut out = submit_and_read_back(&self.device, &self.queue, encoder.finish(), readbacks)?
            .into_iter();
        let grey = out.next().unwrap_or_default();
        Ok((grey, out.next()))
    }

    /// Records the render pass of one target: the static scene, the patches and, for the
    /// zenith view (`movers` given: the occluders present), the robot and those occluders.
    fn encode(
        &self,
        t: &Target,
        metric: Option<&MetricDepth>,
        movers: Option<&[usize]>,
    ) -> wgpu::CommandEncoder {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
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
            let colour_attachments = [
                attachment(&t.colour_view),
                metric.and_then(|m| attachment(&m.view)),
            ];
            let used = 1 + usize::from(metric.is_some());
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &colour_attachments[..used],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(metric.map_or(&t.pipeline, |m| &m.pipeline));
            pass.set_bind_group(0, &t.camera_group, &[]);
            pass.set_bind_group(2, &self.model_group, &[0]);
            pass.set_vertex_buffer(0, self.static_vertices.slice(..));
            pass.set_index_buffer(self.static_indices.slice(..), wgpu::IndexFormat::Uint32);
            for b in &self.batches {
                pass.set_bind_group(1, &t.materials[b.material], &[]);
                pass.draw_indexed(b.first_index..b.first_index + b.index_count, 0, 0..1);
            }
            pass.set_bind_group(1, &t.materials[WHITE_MATERIAL], &[]);
            let draw = |pass: &mut wgpu::RenderPass<'_>, b: &Batch, slot: u32| {
                pass.set_bind_group(2, &self.model_group, &[slot * self.model_stride]);
                pass.draw_indexed(b.first_index..b.first_index + b.index_count, 0, 0..1);
            };
            if let Some(occluders) = movers {
                draw(&mut pass, &self.robot_batch, 1);
                for &i in occluders {
                    draw(&mut pass, &self.occluder_batches[i], 2 + i as u32);
                }
            }
            if self.patches.index_count > 0 {
                pass.set_bind_group(2, &self.model_group, &[0]);
                pass.set_vertex_buffer(0, self.patches.vertices.slice(..));
                pass.set_index_buffer(self.patches.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.patches.index_count, 0, 0..1);
            }
        }
        encoder
    }
}

/// The material of flat colours: the white 1 × 1 texture, first of the static scene's.
const WHITE_MATERIAL: usize = 0;

/// Bytes of one model matrix.
const MODEL_BYTES: u64 = 64;

/// A matrix as WGSL's column-major `mat4x4<f32>`.
fn mat4_f32(m: &Matrix4<f64>) -> [[f32; 4]; 4] {
    // nalgebra stores columns: the array is column-major already.
    m.cast::<f32>().into()
}

fn gray_frame(p: Pinhole, grey: Vec<u8>) -> Result<GrayFrame, RenderError> {
    GrayFrame::new(p.width, p.height, grey).map_err(|e| RenderError::Readback {
        message: e.to_string(),
    })
}

fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    image: &TextureImage,
    index: usize,
) -> wgpu::Texture {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(&format!("material {index}")),
        size: wgpu::Extent3d {
            width: image.width,
            height: image.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: image.levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (level, data) in image.levels.iter().enumerate() {
        let (w, h) = (
            (image.width >> level).max(1),
            (image.height >> level).max(1),
        );
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
    texture
}

impl Target {
    #[allow(clippy::too_many_arguments)]
    fn new(
        device: &wgpu::Device,
        shader: &wgpu::ShaderModule,
        layout: &wgpu::PipelineLayout,
        camera_layout: &wgpu::BindGroupLayout,
        pinhole: Pinhole,
        near_m: f64,
        format: wgpu::TextureFormat,
        fragment_entry: &str,
        with_metric_depth: bool,
    ) -> Target {
        let size = wgpu::Extent3d {
            width: pinhole.width,
            height: pinhole.height,
            depth_or_array_layers: 1,
        };
        let colour = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(fragment_entry),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_for = |entry: &str, targets: &[Option<wgpu::ColorTargetState>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![
                            0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x3
                        ],
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let target = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let pipeline = pipeline_for(fragment_entry, &[target(format)]);
        let metric = with_metric_depth.then(|| {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("metric depth"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: METRIC_DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            MetricDepth {
                view: texture.create_view(&Default::default()),
                texture,
                pipeline: pipeline_for(
                    &format!("{fragment_entry}_and_depth"),
                    &[target(format), target(METRIC_DEPTH_FORMAT)],
                ),
                readback: Readback::new(
                    device,
                    "metric depth readback",
                    pinhole.width,
                    pinhole.height,
                    4,
                ),
            }
        });
        let bpp = format.block_copy_size(None).unwrap_or(4);
        Target {
            pinhole,
            near_m,
            colour_view: colour.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            colour_readback: Readback::new(
                device,
                "colour readback",
                pinhole.width,
                pinhole.height,
                bpp,
            ),
            colour,
            uniform,
            camera_group,
            pipeline,
            metric,
            materials: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_go_to_the_shader_column_by_column() {
        let m = Matrix4::from_fn(|r, c| (10 * r + c) as f64);
        let a = mat4_f32(&m);
        // WGSL's mat4x4 is an array of columns: a[c][r] is row r of column c.
        assert_eq!(a[1], [1.0, 11.0, 21.0, 31.0]);
        assert_eq!(a[3][2], 23.0);
    }

    #[test]
    fn the_light_direction_reaches_the_shader_as_a_unit_vector() {
        let lighting = Lighting::default();
        let (x, y, z) = lighting.direction;
        assert!(
            ((x * x + y * y + z * z).sqrt() - 1.0).abs() > 0.01,
            "default not unit"
        );
        let u = uniform_of(&Matrix4::identity(), &lighting, 0.0);
        let l = u.to_light;
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        assert!((n - 1.0).abs() < 1e-6, "length {n}");
        assert!(l[2] > 0.0, "towards the light: up for a light shining down");
    }
}

//! The scene as triangles: the static part built once from the world (plot, maze walls, goal
//! landmark, the lab), the moving parts (the robot with its marker, the occluders) also built
//! once, each in its own frame, and placed each zenith frame by a model matrix, plus
//! calibration [`Patch`]es.
//!
//! Every vertex carries a texture coordinate and a linear-RGB tint that multiplies the texture;
//! flat-coloured things (the robot, the marker, the goal, flat-grey textures) use a white 1 × 1
//! texture and their colour as the tint.
//!
//! Texture layout of a wall (one texture per wall, both faces, rows top to bottom):
//!
//! ```text
//!   ┌──────────── face A (the left side, seen from start → end) ────────────┐ z = height
//!   │                                                                        │ z = 0
//!   ├──────────── gap: the colour of the wall's top and end caps ────────────┤
//!   ├──────────── face B (the right side) ───────────────────────────────────┤ z = height
//!   └────────────────────────────────────────────────────────────────────────┘ z = 0
//! ```
//!
//! Each face reads left to right for someone standing in front of it. A texture file is
//! stretched over each face whole; the caps take its centre.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::error::RenderError;
use super::texture::{Canvas, Pattern, TextureImage, material_rng, paint};
use crate::world::{Assets, Occluder, RobotBody, Texture, World};

pub use crate::world::{GOAL_HEIGHT_M, TRUNK_TOP_IN_BODY_M};

/// The marker's red patch (linear RGB).
pub const MARKER_RED: [f32; 3] = [1.0, 0.0, 0.0];
/// The marker's blue patch (linear RGB).
pub const MARKER_BLUE: [f32; 3] = [0.0, 0.0, 1.0];

/// Reflectance of the robot's body (linear; the ERS-7's white plastic).
const BODY_TINT: [f32; 3] = [0.7, 0.7, 0.7];
/// Reflectance of the sides of a raised plot.
const PLOT_SIDE_TINT: [f32; 3] = [0.12, 0.1, 0.08];
/// Texel size of wall textures (metres).
const WALL_TEXEL_M: f64 = 0.002;
/// Texel size of the grass (metres).
const GRASS_TEXEL_M: f64 = 0.0025;
/// Most texels along a painted texture's long side (plot, walls, lab walls).
const MAX_PAINTED_TEXELS: f64 = 4096.0;
/// Rows between the faces of a wall texture.
const WALL_GAP_TEXELS: usize = 8;
/// Period of the lab floor's texture (metres) and its size in texels.
const LAB_FLOOR_PERIOD_M: f64 = 2.4;
const LAB_FLOOR_TEXELS: usize = 512;
/// Period of the lab ceiling's texture (metres) and its size in texels.
const LAB_CEILING_PERIOD_M: f64 = 2.4;
const LAB_CEILING_TEXELS: usize = 256;

/// The centres of the marker's red (rear) and blue (front) patches in the body frame (the one
/// definition is `world::marker_centres_in_body`, which the tracker measures against).
pub fn marker_centres_in_body(body: &RobotBody) -> (Point3<f64>, Point3<f64>) {
    let (red, blue) = crate::world::marker_centres_in_body(body);
    (Point3::from(red), Point3::from(blue))
}

/// A flat square drawn in both cameras: a calibration target (and the geometry tests' marker).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    /// Centre in the world frame (metres).
    pub centre_m: Point3<f64>,
    /// The side it faces (need not be normalised). One edge is horizontal unless the normal is
    /// vertical, when the edges run along x and y.
    pub normal: Vector3<f64>,
    /// Side length (metres).
    pub size_m: f64,
    /// Reflectance, linear RGB.
    pub colour: [f32; 3],
}

/// One vertex: position, normal, texture coordinate, tint.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Vertex {
    pub(crate) position: [f32; 3],
    pub(crate) normal: [f32; 3],
    pub(crate) uv: [f32; 2],
    pub(crate) tint: [f32; 3],
}

/// Indexed triangles.
#[derive(Debug, Clone, Default)]
pub(crate) struct Mesh {
    pub(crate) vertices: Vec<Vertex>,
    pub(crate) indices: Vec<u32>,
}

fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Mesh {
    /// A quad from four corners in order around it.
    pub(crate) fn quad(
        &mut self,
        corners: [Point3<f64>; 4],
        normal: Vector3<f64>,
        uvs: [[f32; 2]; 4],
        tint: [f32; 3],
    ) {
        let base = self.vertices.len() as u32;
        let n = f32x3(&normal.normalize());
        for (c, uv) in corners.iter().zip(uvs) {
            self.vertices.push(Vertex {
                position: f32x3(&c.coords),
                normal: n,
                uv,
                tint,
            });
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    /// A quad of one texture coordinate (flat colour).
    fn flat_quad(
        &mut self,
        corners: [Point3<f64>; 4],
        normal: Vector3<f64>,
        uv: [f32; 2],
        tint: [f32; 3],
    ) {
        self.quad(corners, normal, [uv; 4], tint);
    }

    /// A box given by its eight corners `c[i]` with bit 0 of `i` = +x, bit 1 = +y, bit 2 = +z
    /// (in the box's own frame), flat-coloured.
    fn cuboid(&mut self, c: &[Point3<f64>; 8], tint: [f32; 3]) {
        let faces: [([usize; 4], (usize, usize)); 6] = [
            ([1, 3, 7, 5], (1, 0)), // +x: normal from corner 0 to corner 1
            ([0, 4, 6, 2], (1, 0)), // −x
            ([2, 6, 7, 3], (2, 0)), // +y
            ([0, 1, 5, 4], (2, 0)), // −y
            ([4, 5, 7, 6], (4, 0)), // +z
            ([0, 2, 3, 1], (4, 0)), // −z
        ];
        for (k, (idx, (a, b))) in faces.iter().enumerate() {
            let axis = c[*a] - c[*b];
            let normal = if k % 2 == 0 { axis } else { -axis };
            self.flat_quad(
                [c[idx[0]], c[idx[1]], c[idx[2]], c[idx[3]]],
                normal,
                [0.5, 0.5],
                tint,
            );
        }
    }
}

/// How a texture is produced: painted, painted as the two faces of a wall, read from a file, or
/// the white texture of flat colours.
#[derive(Debug, Clone)]
enum TextureJob {
    Paint {
        pattern: Pattern,
        width: usize,
        height: usize,
        texel_m: f64,
        stream: (&'static str, u64),
    },
    WallFaces {
        pattern: Pattern,
        width: usize,
        face_height: usize,
        texel_m: f64,
        stream: u64,
    },
    /// A file reference: where it is (for messages), and the reference as the world gives it.
    File { path: PathBuf, reference: PathBuf },
}

/// The static scene: its textures (index 0 is white) and, per texture, its triangles.
#[derive(Debug)]
pub(crate) struct StaticScene {
    pub(crate) textures: Vec<TextureImage>,
    pub(crate) parts: Vec<(usize, Mesh)>,
}

/// Where a surface's texture coordinates come from.
#[derive(Debug, Clone, Copy)]
enum Look {
    /// A texture (its index in the job list, shifted by one for the white texture).
    Textured(usize),
    /// Flat linear grey on the white texture.
    Flat(f32),
}

struct Builder<'a> {
    world: &'a World,
    assets: &'a Assets,
    jobs: Vec<TextureJob>,
    /// The look of each texture file already registered: a file used by several surfaces is
    /// loaded and mipmapped once.
    files: BTreeMap<PathBuf, Look>,
    parts: Vec<(usize, Mesh)>,
    flat: Mesh,
}

impl Builder<'_> {
    /// Registers the texture of a surface; `job` is only used for a procedural texture.
    fn look(&mut self, texture: &Texture, job: impl FnOnce(Pattern) -> TextureJob) -> Look {
        match texture {
            Texture::Flat(g) => Look::Flat(*g as f32),
            Texture::File(p) => {
                let path = self.assets.locate(Path::new(p));
                if let Some(look) = self.files.get(&path) {
                    return *look;
                }
                self.jobs.push(TextureJob::File {
                    path: path.clone(),
                    reference: PathBuf::from(p),
                });
                let look = Look::Textured(self.jobs.len());
                self.files.insert(path, look);
                look
            }
            t => {
                let pattern = Pattern::of(t).unwrap_or(Pattern::Posters);
                self.jobs.push(job(pattern));
                Look::Textured(self.jobs.len())
            }
        }
    }

    fn mesh(&mut self, look: Look) -> (&mut Mesh, [f32; 3]) {
        match look {
            Look::Flat(g) => (&mut self.flat, [g; 3]),
            Look::Textured(i) => {
                self.parts.push((i, Mesh::default()));
                let last = self.parts.len() - 1;
                (&mut self.parts[last].1, [1.0; 3])
            }
        }
    }

    fn plot(&mut self) {
        let plot = &self.world.plot;
        let (hx, hy) = (plot.length_m / 2.0, plot.width_m / 2.0);
        // At most MAX_PAINTED_TEXELS a side, as the walls and the lab: a large plot gets coarser
        // grass rather than a canvas of gigabytes.
        let texel = GRASS_TEXEL_M
            .max(plot.length_m / MAX_PAINTED_TEXELS)
            .max(plot.width_m / MAX_PAINTED_TEXELS);
        let (w, h) = (
            (plot.length_m / texel).ceil().max(1.0) as usize,
            (plot.width_m / texel).ceil().max(1.0) as usize,
        );
        let texture = plot.texture.clone();
        let look = self.look(&texture, |pattern| TextureJob::Paint {
            pattern,
            width: w,
            height: h,
            texel_m: texel,
            stream: ("plot", 0),
        });
        let (mesh, tint) = self.mesh(look);
        let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
        mesh.quad(
            [p(-hx, -hy), p(hx, -hy), p(hx, hy), p(-hx, hy)],
            Vector3::z(),
            [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            tint,
        );
        let depth = plot.plot_height_m;
        if depth > 0.0 {
            let corners = [p(-hx, -hy), p(hx, -hy), p(hx, hy), p(-hx, hy)];
            for i in 0..4 {
                let (a, b) = (corners[i], corners[(i + 1) % 4]);
                let down = Vector3::new(0.0, 0.0, -depth);
                let normal = (b - a).cross(&Vector3::z());
                self.flat.flat_quad(
                    [a, b, b + down, a + down],
                    normal,
                    [0.5, 0.5],
                    PLOT_SIDE_TINT,
                );
            }
        }
    }

    fn walls(&mut self) {
        for (i, wall) in self.world.walls.iter().enumerate() {
            let length = wall.length_m();
            let texel = WALL_TEXEL_M
                .max(length / MAX_PAINTED_TEXELS)
                .max(wall.height_m / 2000.0);
            let width = (length / texel).ceil().max(1.0) as usize;
            let face_height = (wall.height_m / texel).ceil().max(1.0) as usize;
            let is_file = matches!(wall.texture, Texture::File(_));
            let look = self.look(&wall.texture, |pattern| TextureJob::WallFaces {
                pattern,
                width,
                face_height,
                texel_m: texel,
                stream: i as u64,
            });
            let total = (2 * face_height + WALL_GAP_TEXELS) as f32;
            let (a_v, b_v, cap) = if is_file {
                ((0.0, 1.0), (0.0, 1.0), [0.5, 0.5])
            } else {
                let fh = face_height as f32;
                let g = WALL_GAP_TEXELS as f32;
                (
                    (0.0, fh / total),
                    ((fh + g) / total, 1.0),
                    [0.5, (fh + g / 2.0) / total],
                )
            };
            let (mesh, tint) = self.mesh(look);
            let s = Vector3::new(wall.start.0, wall.start.1, 0.0);
            let e = Vector3::new(wall.end.0, wall.end.1, 0.0);
            let d = (e - s) / length;
            let left = Vector3::new(-d.y, d.x, 0.0);
            let half = left * (wall.thickness_m / 2.0);
            let up = Vector3::new(0.0, 0.0, wall.height_m);
            let pt = |v: Vector3<f64>| Point3::from(v);
            // Face A, on the left: seen from there, the wall's end is on the viewer's left.
            let (sa, ea) = (s + half, e + half);
            mesh.quad(
                [pt(ea), pt(sa), pt(sa + up), pt(ea + up)],
                left,
                [[0.0, a_v.1], [1.0, a_v.1], [1.0, a_v.0], [0.0, a_v.0]],
                tint,
            );
            // Face B, on the right: the start is on the viewer's left.
            let (sb, eb) = (s - half, e - half);
            mesh.quad(
                [pt(sb), pt(eb), pt(eb + up), pt(sb + up)],
                -left,
                [[0.0, b_v.1], [1.0, b_v.1], [1.0, b_v.0], [0.0, b_v.0]],
                tint,
            );
            // Top and end caps.
            mesh.flat_quad(
                [pt(sb + up), pt(eb + up), pt(ea + up), pt(sa + up)],
                Vector3::z(),
                cap,
                tint,
            );
            mesh.flat_quad([pt(sa), pt(sb), pt(sb + up), pt(sa + up)], -d, cap, tint);
            mesh.flat_quad([pt(eb), pt(ea), pt(ea + up), pt(eb + up)], d, cap, tint);
        }
    }

    fn goal(&mut self) {
        let goal = &self.world.goal;
        let n = goal.cells.max(1);
        let cell = goal.size_m / n as f64;
        let (c, s) = (libm::cos(goal.yaw_rad), libm::sin(goal.yaw_rad));
        let at = |u: f64, v: f64| {
            Point3::new(
                goal.x_m + c * u - s * v,
                goal.y_m + s * u + c * v,
                GOAL_HEIGHT_M,
            )
        };
        let half = goal.size_m / 2.0;
        for i in 0..n {
            for j in 0..n {
                let (u0, v0) = (-half + i as f64 * cell, -half + j as f64 * cell);
                let tint = if (i + j) % 2 == 0 {
                    MARKER_RED
                } else {
                    MARKER_BLUE
                };
                self.flat.flat_quad(
                    [
                        at(u0, v0),
                        at(u0 + cell, v0),
                        at(u0 + cell, v0 + cell),
                        at(u0, v0 + cell),
                    ],
                    Vector3::z(),
                    [0.5, 0.5],
                    tint,
                );
            }
        }
    }

    fn lab(&mut self) {
        let world = self.world;
        let room = &world.surroundings;
        let r = room
            .room_half_size_m
            .max(world.plot.length_m / 2.0 + 0.01)
            .max(world.plot.width_m / 2.0 + 0.01);
        let floor_z = -world.plot.plot_height_m;
        let top = room.room_height_m;
        let is_lab = matches!(room.texture, Texture::Lab);
        // Walls, unrolled: south (x from +r to −r), west, north, east.
        let perimeter = 8.0 * r;
        let texel = (perimeter / MAX_PAINTED_TEXELS)
            .max((top - floor_z) / MAX_PAINTED_TEXELS)
            .max(0.005);
        let (w, h) = (
            (perimeter / texel).ceil() as usize,
            ((top - floor_z) / texel).ceil().max(1.0) as usize,
        );
        let texture = room.texture.clone();
        let is_file = matches!(texture, Texture::File(_));
        let look = self.look(&texture, |pattern| TextureJob::Paint {
            pattern: if is_lab { Pattern::LabWalls } else { pattern },
            width: w,
            height: h,
            texel_m: texel,
            stream: ("lab_walls", 0),
        });
        let (mesh, tint) = self.mesh(look);
        let corners = [(r, -r), (-r, -r), (-r, r), (r, r), (r, -r)];
        for k in 0..4 {
            let (a, b) = (corners[k], corners[k + 1]);
            let (u0, u1) = if is_file {
                (0.0, 1.0)
            } else {
                (k as f32 / 4.0, (k + 1) as f32 / 4.0)
            };
            let pa = Point3::new(a.0, a.1, floor_z);
            let pb = Point3::new(b.0, b.1, floor_z);
            let up = Vector3::new(0.0, 0.0, top - floor_z);
            let normal = Vector3::z().cross(&(pb - pa));
            mesh.quad(
                [pa, pb, pb + up, pa + up],
                normal,
                [[u0, 1.0], [u1, 1.0], [u1, 0.0], [u0, 0.0]],
                tint,
            );
        }
        // Floor around the plot (a frame, so that it never fights the plot for depth).
        let floor_look = if is_lab {
            self.jobs.push(TextureJob::Paint {
                pattern: Pattern::LabFloor,
                width: LAB_FLOOR_TEXELS,
                height: LAB_FLOOR_TEXELS,
                texel_m: LAB_FLOOR_PERIOD_M / LAB_FLOOR_TEXELS as f64,
                stream: ("lab_floor", 0),
            });
            Look::Textured(self.jobs.len())
        } else {
            self.look(&texture, |pattern| TextureJob::Paint {
                pattern,
                width: LAB_FLOOR_TEXELS,
                height: LAB_FLOOR_TEXELS,
                texel_m: LAB_FLOOR_PERIOD_M / LAB_FLOOR_TEXELS as f64,
                stream: ("lab_floor", 0),
            })
        };
        let (hx, hy) = (world.plot.length_m / 2.0, world.plot.width_m / 2.0);
        let (mesh, tint) = self.mesh(floor_look);
        let period = if is_file { 2.0 * r } else { LAB_FLOOR_PERIOD_M };
        let uv = |x: f64, y: f64| [(x / period) as f32, (-y / period) as f32];
        for (x0, y0, x1, y1) in [
            (-r, -r, -hx, r),
            (hx, -r, r, r),
            (-hx, -r, hx, -hy),
            (-hx, hy, hx, r),
        ] {
            let c = [
                Point3::new(x0, y0, floor_z),
                Point3::new(x1, y0, floor_z),
                Point3::new(x1, y1, floor_z),
                Point3::new(x0, y1, floor_z),
            ];
            mesh.quad(
                c,
                Vector3::z(),
                [uv(x0, y0), uv(x1, y0), uv(x1, y1), uv(x0, y1)],
                tint,
            );
        }
        // Ceiling.
        let ceiling_look = if is_lab {
            self.jobs.push(TextureJob::Paint {
                pattern: Pattern::LabCeiling,
                width: LAB_CEILING_TEXELS,
                height: LAB_CEILING_TEXELS,
                texel_m: LAB_CEILING_PERIOD_M / LAB_CEILING_TEXELS as f64,
                stream: ("lab_ceiling", 0),
            });
            Look::Textured(self.jobs.len())
        } else {
            floor_look
        };
        let (mesh, tint) = self.mesh(ceiling_look);
        let period = if is_file {
            2.0 * r
        } else {
            LAB_CEILING_PERIOD_M
        };
        let uv = |x: f64, y: f64| [(x / period) as f32, (y / period) as f32];
        let c = [
            Point3::new(-r, -r, top),
            Point3::new(r, -r, top),
            Point3::new(r, r, top),
            Point3::new(-r, r, top),
        ];
        mesh.quad(
            c,
            -Vector3::z(),
            [uv(-r, -r), uv(r, -r), uv(r, r), uv(-r, r)],
            tint,
        );
    }
}

impl TextureJob {
    fn run(
        &self,
        world_seed: u64,
        assets: &Assets,
        max_dimension: u32,
    ) -> Result<TextureImage, RenderError> {
        match self {
            TextureJob::Paint {
                pattern,
                width,
                height,
                texel_m,
                stream,
            } => {
                let mut rng = material_rng(world_seed, stream.0, stream.1);
                let canvas = paint(*pattern, *width, *height, *texel_m as f32, &mut rng);
                Ok(TextureImage::from_canvas(&canvas))
            }
            TextureJob::WallFaces {
                pattern,
                width,
                face_height,
                texel_m,
                stream,
            } => {
                let texel = *texel_m as f32;
                let mut a_rng = material_rng(world_seed, "wall_face_a", *stream);
                let mut b_rng = material_rng(world_seed, "wall_face_b", *stream);
                let a = paint(*pattern, *width, *face_height, texel, &mut a_rng);
                let b = paint(*pattern, *width, *face_height, texel, &mut b_rng);
                let total = 2 * face_height + WALL_GAP_TEXELS;
                let mut canvas = Canvas::new(*width, total, [0.55, 0.53, 0.5]);
                canvas.blit(&a, 0, 0);
                canvas.blit(&b, 0, face_height + WALL_GAP_TEXELS);
                Ok(TextureImage::from_canvas(&canvas))
            }
            TextureJob::File { path, reference } => {
                let bytes = assets
                    .read(reference)
                    .map_err(|e| RenderError::TextureFile {
                        path: path.clone(),
                        message: e.to_string(),
                    })?;
                TextureImage::decode(path, &bytes, max_dimension)
            }
        }
    }
}

/// Builds the static scene of a world; texture files are read from `assets`.
/// Textures are painted in parallel (each from its own random stream, so the result does not
/// depend on the order).
pub(crate) fn build_static_scene(
    world: &World,
    assets: &Assets,
    max_texture_dimension: u32,
) -> Result<StaticScene, RenderError> {
    let mut b = Builder {
        world,
        assets,
        jobs: Vec::new(),
        files: BTreeMap::new(),
        parts: Vec::new(),
        flat: Mesh::default(),
    };
    b.plot();
    b.walls();
    b.goal();
    b.lab();
    let painted: Result<Vec<TextureImage>, RenderError> = b
        .jobs
        .par_iter()
        .map(|job| job.run(world.seed, assets, max_texture_dimension))
        .collect();
    let mut textures = vec![TextureImage::solid([1.0; 3])];
    textures.extend(painted?);
    let mut parts = b.parts;
    parts.push((0, b.flat));
    Ok(StaticScene { textures, parts })
}

/// The robot's box and its marker in the body frame (zenith view only; the renderer places it
/// at the body's pose): the footprint of the simulator's collider (`length_m` × `width_m`,
/// centred `footprint_center_x_m` ahead of the body origin), `trunk_height_m` tall with its top
/// at [`TRUNK_TOP_IN_BODY_M`].
pub(crate) fn robot_mesh(body: &RobotBody, mesh: &mut Mesh) {
    let (hx, hy) = (body.length_m / 2.0, body.width_m / 2.0);
    let cx = body.footprint_center_x_m;
    let (z0, z1) = (
        TRUNK_TOP_IN_BODY_M - body.trunk_height_m,
        TRUNK_TOP_IN_BODY_M,
    );
    let corners: [Point3<f64>; 8] = std::array::from_fn(|i| {
        let x = cx + if i & 1 == 1 { hx } else { -hx };
        let y = if i & 2 == 2 { hy } else { -hy };
        let z = if i & 4 == 4 { z1 } else { z0 };
        Point3::new(x, y, z)
    });
    mesh.cuboid(&corners, BODY_TINT);
    let (red, blue) = marker_centres_in_body(body);
    for (centre, size, colour) in [
        (red, body.marker.red_size_m, MARKER_RED),
        (blue, body.marker.blue_size_m, MARKER_BLUE),
    ] {
        let h = size / 2.0;
        let c =
            [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(dx, dy)| centre + Vector3::new(dx, dy, 0.0));
        mesh.flat_quad(c, Vector3::z(), [0.5, 0.5], colour);
    }
}

/// An occluder as a horizontal rectangle centred on its own origin (zenith view only; the
/// renderer places it at its path's position and height).
pub(crate) fn occluder_mesh(occluder: &Occluder, mesh: &mut Mesh) {
    let (hx, hy) = (occluder.size_m.0 / 2.0, occluder.size_m.1 / 2.0);
    let c = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)].map(|(x, y)| Point3::new(x, y, 0.0));
    let g = occluder.grey as f32;
    mesh.flat_quad(c, Vector3::z(), [0.5, 0.5], [g; 3]);
}

/// Calibration patches (both cameras).
pub(crate) fn patch_mesh(patches: &[Patch], mesh: &mut Mesh) {
    for p in patches {
        let n = p.normal.normalize();
        let across = n.cross(&Vector3::z());
        let a = if across.norm() < 1e-9 {
            Vector3::x()
        } else {
            across.normalize()
        };
        let b = n.cross(&a);
        let h = p.size_m / 2.0;
        let c = [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(s, t)| p.centre_m + a * s + b * t);
        mesh.flat_quad(c, n, [0.5, 0.5], p.colour);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The size of the plot's painted texture for `world` (planned only: nothing is painted).
    fn builder(world: &World) -> Builder<'_> {
        static HERE: std::sync::LazyLock<Assets> =
            std::sync::LazyLock::new(|| Assets::Dir(".".into()));
        Builder {
            world,
            assets: &HERE,
            jobs: Vec::new(),
            files: BTreeMap::new(),
            parts: Vec::new(),
            flat: Mesh::default(),
        }
    }

    fn plot_texture_size(world: &World) -> (usize, usize, f64) {
        let mut b = builder(world);
        b.plot();
        match b.jobs.as_slice() {
            [
                TextureJob::Paint {
                    width,
                    height,
                    texel_m,
                    ..
                },
            ] => (*width, *height, *texel_m),
            other => panic!("expected one painted plot texture, got {other:?}"),
        }
    }

    fn tmaze() -> World {
        World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap()
    }

    #[test]
    fn the_default_plot_keeps_its_two_and_a_half_millimetre_grass() {
        assert_eq!(plot_texture_size(&tmaze()), (1360, 1000, GRASS_TEXEL_M));
    }

    #[test]
    fn a_hundred_metre_plot_is_painted_coarser_within_the_texel_cap() {
        // Uncapped, 2.5 mm texels would make a 40 000 × 40 000 canvas (about 19 GB).
        let mut world = tmaze();
        world.plot.length_m = 100.0;
        world.plot.width_m = 100.0;
        let (w, h, texel) = plot_texture_size(&world);
        assert!(w <= 4097 && h <= 4097, "{w} × {h} texels");
        assert!((texel - 100.0 / 4096.0).abs() < 1e-12, "{texel} m texels");
        // A long, narrow plot: capped along its length only.
        world.plot.width_m = 2.5;
        let (w, h, texel) = plot_texture_size(&world);
        assert!(w <= 4097, "{w} texels long");
        assert_eq!(h, (2.5 / texel).ceil() as usize);
    }

    #[test]
    fn a_tall_lab_is_painted_within_the_texel_cap() {
        // 100 m of room over a 100 m deep plot: 40 000 rows at the lab's 5 mm texels, uncapped.
        let mut world = tmaze();
        world.surroundings.room_height_m = 100.0;
        world.plot.plot_height_m = 100.0;
        let mut b = builder(&world);
        b.lab();
        let TextureJob::Paint { width, height, .. } = &b.jobs[0] else {
            panic!("the lab walls are painted");
        };
        assert!(
            *width <= 4097 && *height <= 4097,
            "{width} × {height} texels"
        );
    }

    #[test]
    fn a_texture_file_on_several_surfaces_is_loaded_once() {
        let mut world = tmaze();
        for wall in &mut world.walls {
            wall.texture = Texture::File("poster.png".into());
        }
        world.walls[0].texture = Texture::File("other.png".into());
        let mut b = builder(&world);
        b.walls();
        let files: Vec<&PathBuf> = b
            .jobs
            .iter()
            .filter_map(|j| match j {
                TextureJob::File { path, .. } => Some(path),
                _ => None,
            })
            .collect();
        assert_eq!(files, [Path::new("./other.png"), Path::new("./poster.png")]);
        // Every wall still gets its own part, drawn with its file's texture.
        assert_eq!(b.parts.len(), world.walls.len());
        assert!(b.parts[1..].iter().all(|(t, _)| *t == 2) && b.parts[0].0 == 1);
    }

    #[test]
    fn a_cuboid_has_outward_normals() {
        let body = RobotBody::default();
        let mut mesh = Mesh::default();
        robot_mesh(&body, &mut mesh);
        // Every face's normal points away from the box centre.
        let centre = Vector3::new(
            body.footprint_center_x_m,
            0.0,
            TRUNK_TOP_IN_BODY_M - body.trunk_height_m / 2.0,
        );
        for quad in mesh.vertices.chunks(4).take(6) {
            let mid: Vector3<f64> = quad
                .iter()
                .map(|v| {
                    Vector3::new(
                        v.position[0] as f64,
                        v.position[1] as f64,
                        v.position[2] as f64,
                    )
                })
                .sum::<Vector3<f64>>()
                / 4.0;
            let n = Vector3::new(
                quad[0].normal[0] as f64,
                quad[0].normal[1] as f64,
                quad[0].normal[2] as f64,
            );
            assert!((mid - centre).dot(&n) > 0.0, "{n:?} at {mid:?}");
        }
    }
}

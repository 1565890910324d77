// The one shader of aibo-nav's renderer: textured, tinted surfaces lit by ambient plus one
// directional light (no shadows). Two fragment entry points share it:
//   fs_gray  — the robot camera: linear luminance (Rec. 709 weights) into an R8Unorm target;
//   fs_gray_and_depth — the same, plus the metres along the optical axis, as the bits of an f32
//              in an R32Uint target (exact, and renderable on every backend, GL included);
//   fs_color — the zenith camera: linear RGB into an Rgba8UnormSrgb target (the hardware
//              encodes sRGB on store).
// Textures are Rgba8UnormSrgb, so sampling returns linear reflectance.

struct Camera {
    // Clip coordinates from world coordinates (infinite reverse-z; see src/render/camera.rs).
    clip_from_world: mat4x4<f32>,
    // Unit vector from a surface towards the light, world frame (w unused).
    to_light: vec4<f32>,
    // x: ambient, y: directional intensity, both already scaled by the light schedule.
    light: vec4<f32>,
};

// Where a mesh is: identity for the static scene, the body pose for the robot, a translation
// for each occluder (a dynamic offset into one buffer of models).
struct Model {
    world_from_local: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var albedo: texture_2d<f32>;
@group(1) @binding(1) var albedo_sampler: sampler;
@group(2) @binding(0) var<uniform> model: Model;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tint: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // Tint times the light falling on the surface. Every surface of the scene is a flat quad
    // with one normal, so shading at the vertices is exact and saves the fragments the work.
    @location(0) lit_tint: vec3<f32>,
    @location(1) uv: vec2<f32>,
    // Camera-frame z (metres along the optical axis): clip w of the reverse-z pinhole.
    @location(2) view_z: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_world * (model.world_from_local * vec4<f32>(v.position, 1.0));
    let normal = (model.world_from_local * vec4<f32>(v.normal, 0.0)).xyz;
    let diffuse = max(dot(normalize(normal), camera.to_light.xyz), 0.0);
    out.lit_tint = v.tint * (camera.light.x + camera.light.y * diffuse);
    out.uv = v.uv;
    out.view_z = out.clip.w;
    return out;
}

fn shade(in: VertexOut) -> vec3<f32> {
    return textureSample(albedo, albedo_sampler, in.uv).rgb * in.lit_tint;
}

fn luminance(in: VertexOut) -> vec4<f32> {
    let y = dot(shade(in), vec3<f32>(0.2126, 0.7152, 0.0722));
    return vec4<f32>(y, 0.0, 0.0, 1.0);
}

@fragment
fn fs_gray(in: VertexOut) -> @location(0) vec4<f32> {
    return luminance(in);
}

struct GrayAndDepth {
    @location(0) gray: vec4<f32>,
    @location(1) depth_bits: vec4<u32>,
};

@fragment
fn fs_gray_and_depth(in: VertexOut) -> GrayAndDepth {
    var out: GrayAndDepth;
    out.gray = luminance(in);
    out.depth_bits = vec4<u32>(bitcast<u32>(in.view_z), 0u, 0u, 0u);
    return out;
}

@fragment
fn fs_color(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(in), 1.0);
}

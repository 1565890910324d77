// The robot camera's lens (src/render/lens.rs): every output pixel reads, from the undistortion
// map, where its ray lands in the wide ideal-pinhole image, and takes the grey there (bilinear)
// and the depth of the nearest pixel (depth is not interpolated across edges).

@group(0) @binding(0) var wide_gray: texture_2d<f32>;
@group(0) @binding(1) var wide_depth_bits: texture_2d<u32>;
@group(0) @binding(2) var undistortion_map: texture_2d<f32>;
@group(0) @binding(3) var bilinear: sampler;

// One triangle covering the whole target.
@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// The pixel coordinates (not texel indices) in the wide image of this fragment's ray.
fn source(position: vec4<f32>) -> vec2<f32> {
    return textureLoad(undistortion_map, vec2<i32>(position.xy), 0).xy;
}

fn gray_at(uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(wide_gray));
    return vec4<f32>(textureSampleLevel(wide_gray, bilinear, uv / size, 0.0).r, 0.0, 0.0, 1.0);
}

@fragment
fn fs_gray(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return gray_at(source(position));
}

struct GrayAndDepth {
    @location(0) gray: vec4<f32>,
    @location(1) depth_bits: vec4<u32>,
};

@fragment
fn fs_gray_and_depth(@builtin(position) position: vec4<f32>) -> GrayAndDepth {
    let uv = source(position);
    var out: GrayAndDepth;
    out.gray = gray_at(uv);
    out.depth_bits = textureLoad(wide_depth_bits, vec2<i32>(floor(uv)), 0);
    return out;
}

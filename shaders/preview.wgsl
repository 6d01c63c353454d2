// The mesh preview (docs/preview.md#what-it-draws), drawn as Blender's Workbench draws a matcap: one draw
// per object into a supersampled RGBA32F target with a depth test (nearer wins, the first
// drawn on a tie), averaged down afterwards on the host. Its CPU twin is the preview renderer
// (native/core/src/preview/render/), whose stages each part repeats: `transform` (the
// vertex stage: model-view, the 10-bit normals Blender hands the GPU, the normal matrix, the
// projection), `Scene::chunk`, `through_normal_buffer` and `matcap_uv` (the fragment stage), `Pass::sample_lanes` (our own
// bilinear lookup, clamped to the edge, one level).

struct Globals {
    projection: mat4x4<f32>,
    perspective: u32,
    flip: u32,
    // Each pass's size; a specular width of 0: no specular pass.
    diffuse_width: u32,
    diffuse_height: u32,
    specular_width: u32,
    specular_height: u32,
    // What the incident vector's depth is scaled by in perspective (`incident_depth_scale`).
    incident_depth_scale: f32,
    _pad: u32,
}

struct Object {
    model_view: mat4x4<f32>,
    // The inverse transpose of model-view's upper 3×3, by columns (xyz).
    normal_matrix: array<vec4<f32>, 3>,
    // Linear RGB (xyz): what the diffuse pass is multiplied by.
    base_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> globals: Globals;
// Linear RGB texels, rows from the file's top.
@group(0) @binding(1) var<storage, read> diffuse_pass: array<f32>;
@group(0) @binding(2) var<storage, read> specular_pass: array<f32>;
@group(1) @binding(0) var<uniform> object: Object;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let length = length(v);
    return select(vec3<f32>(0.0), v / length, length > 0.0);
}

@vertex
fn place(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    let view = (object.model_view * vec4<f32>(position, 1.0)).xyz;
    // Each component truncated to 10 bits, as Blender packs corner normals (GPU_COMP_I10).
    let packed = trunc(normal * 511.0) / 511.0;
    let m = object.normal_matrix;
    let turned = m[0].xyz * packed.x + m[1].xyz * packed.y + m[2].xyz * packed.z;
    var clip = globals.projection * vec4<f32>(view, 1.0);
    // GL's depth range −w ≤ z ≤ w (the projection's) to wgpu's 0 ≤ z ≤ w: the same near and
    // far planes, clipped by the hardware.
    clip.z = (clip.z + clip.w) * 0.5;
    return VertexOut(clip, view, normalize_or_zero(turned));
}

fn texel(pass_: u32, index: u32) -> vec3<f32> {
    let at = index * 3u;
    if pass_ == 0u {
        return vec3<f32>(diffuse_pass[at], diffuse_pass[at + 1u], diffuse_pass[at + 2u]);
    }
    return vec3<f32>(specular_pass[at], specular_pass[at + 1u], specular_pass[at + 2u]);
}

// Workbench's lookup at uv (v = 0 is the file's bottom row): bilinear between texel centres,
// clamped to the edge, as `Pass::sample_lanes`.
fn sample(pass_: u32, width: u32, height: u32, uv: vec2<f32>) -> vec3<f32> {
    let fx = clamp(uv.x * f32(width) - 0.5, 0.0, f32(width - 1u));
    let fy = clamp((1.0 - uv.y) * f32(height) - 0.5, 0.0, f32(height - 1u));
    let x0 = u32(fx);
    let y0 = u32(fy);
    let tx = fx - f32(x0);
    let ty = fy - f32(y0);
    let x1 = min(x0 + 1u, width - 1u);
    let y1 = min(y0 + 1u, height - 1u);
    let a = texel(pass_, y0 * width + x0);
    let b = texel(pass_, y0 * width + x1);
    let c = texel(pass_, y1 * width + x0);
    let d = texel(pass_, y1 * width + x1);
    let top = a + (b - a) * tx;
    let bottom = c + (d - c) * tx;
    return top + (bottom - top) * ty;
}

// Workbench's `matcap_uv_compute`: the normal in a basis turned towards the incident vector,
// scaled to the disk, v up.
fn matcap_uv(i: vec3<f32>, n: vec3<f32>) -> vec2<f32> {
    let a = 1.0 / max(1.0 + i.z, 1e-6);
    let b = -i.x * i.y * a;
    let b1 = vec3<f32>(1.0 - i.x * i.x * a, b, -i.x);
    let b2 = vec3<f32>(b, 1.0 - i.y * i.y * a, -i.y);
    var mx = dot(b1, n);
    let my = dot(b2, n);
    if globals.flip != 0u {
        mx = -mx;
    }
    return vec2<f32>(0.496 * mx + 0.5, 0.496 * my + 0.5);
}

// A value in [0, 1] as a half float truncated toward zero keeps it, as `half_toward_zero`.
fn half_toward_zero(v: f32) -> f32 {
    if v < 1.0 / 16384.0 {
        return floor(v * 16777216.0) / 16777216.0;
    }
    return bitcast<f32>(bitcast<u32>(v) & ~0x1fffu);
}

// The normal as Workbench reads it back from its sphere-mapped RG16F normal buffer, a back
// face's turned to the viewer and back, as `through_normal_buffer`.
fn through_normal_buffer(normal: vec3<f32>, back_facing: bool) -> vec3<f32> {
    let n = select(normal, -normal, back_facing);
    let p = max(sqrt(n.z * 8.0 + 8.0), 1e-6);
    let x = half_toward_zero(clamp(n.x / p + 0.5, 0.0, 1.0)) * 4.0 - 2.0;
    let y = half_toward_zero(clamp(n.y / p + 0.5, 0.0, 1.0)) * 4.0 - 2.0;
    let f = x * x + y * y;
    let g = sqrt(max(1.0 - f / 4.0, 0.0));
    let decoded = vec3<f32>(x * g, y * g, 1.0 - f / 2.0);
    return select(decoded, -decoded, back_facing);
}

@fragment
fn shade(in: VertexOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let n = through_normal_buffer(normalize_or_zero(in.normal), !front_facing);
    var i = vec3<f32>(0.0, 0.0, 1.0);
    if globals.perspective != 0u {
        let to_eye = -in.view;
        i = normalize_or_zero(vec3<f32>(to_eye.xy, to_eye.z * globals.incident_depth_scale));
    }
    let uv = matcap_uv(i, n);
    let diffuse = sample(0u, globals.diffuse_width, globals.diffuse_height, uv);
    var specular = vec3<f32>(0.0);
    if globals.specular_width > 0u {
        specular = sample(1u, globals.specular_width, globals.specular_height, uv);
    }
    return vec4<f32>(diffuse * object.base_color.xyz + specular, 1.0);
}

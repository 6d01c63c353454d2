// The GPU bake (docs/conventions.md#matcap-pixel-and-normal, docs/conventions.md#texture-on-the-sphere, docs/conventions.md#lighting, docs/conventions.md#colour): one invocation per matcap pixel of a band of rows, the
// mean of k×k stratified sub-samples at the strata's centres, (i + ½)/k. Its CPU twin is the
// fixed k×k bake's fast path, `Setup::pixels` (native/core/src/bake/vectorised.rs), whose
// formulas each function below repeats: `matcap_normal` and `equirect_uv`
// (geometry.rs), `acos_approx` and `atan2_approx` (real.rs), `sample` (texture/taps.rs's
// `taps_lanes`), `shade` (shading.rs). The texture is a buffer of linear RGB texels read
// with our own bilinear filter: no sampler, so no derivative-based mip choice at the seam.

struct Params {
    size: u32,
    k: u32,
    // The band: rows first_row..first_row + rows of the image.
    first_row: u32,
    rows: u32,
    flip: u32,
    light_count: u32,
    // 0 × 0: no texture.
    texture_width: u32,
    texture_height: u32,
    shininess: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
    // ka · material.ambient ⊙ ambient_light (xyz).
    ambient: vec4<f32>,
    // R's rows (xyz): sphere space to view space.
    rotation: array<vec4<f32>, 3>,
}

struct Light {
    // xyz: the unit vector towards a directional light (w = 0) or a point light's position
    // (w = 1).
    source: vec4<f32>,
    // xyz: kd · material.diffuse ⊙ colour · intensity; w: the N·H below which the highlight
    // is negligible.
    diffuse: vec4<f32>,
    // xyz: ks · material.specular ⊙ colour · intensity; w: 1 for a point light whose light
    // falls off as 1/d², else 0.
    specular: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
// Linear RGB, rows from the top (row 0 is the north pole).
@group(0) @binding(2) var<storage, read> texels: array<f32>;
// Per pixel of the band: diffuse RGB, then specular RGB.
@group(0) @binding(3) var<storage, read_write> passes: array<f32>;

const INV_SCALE: f32 = 2.0161290322580645; // 1 / 0.496, Blender's matcap scale
const PI: f32 = 3.14159265358979;
const HALF_PI: f32 = 1.5707963267948966;
const DEGENERATE: f32 = 1e-6;
// The least squared distance an inverse-square falloff divides by (shading.rs).
const NEAREST_SQUARED: f32 = 1e-12;

// The view normal at image position (x, y) in pixels; past the disk, the rim normal.
fn matcap_normal(x: f32, y: f32) -> vec3<f32> {
    let size = f32(params.size);
    var mx = (x / size - 0.5) * INV_SCALE;
    let my = (0.5 - y / size) * INV_SCALE;
    if params.flip != 0u {
        mx = -mx;
    }
    let r2 = mx * mx + my * my;
    if r2 <= 1.0 {
        return vec3<f32>(mx, my, sqrt(1.0 - r2));
    }
    let r = sqrt(r2);
    return vec3<f32>(mx / r, my / r, 0.0);
}

// Abramowitz & Stegun 4.4.46, as `acos_approx`.
fn acos_approx(x: f32) -> f32 {
    let ax = min(abs(x), 1.0);
    var poly = -0.0012624911;
    poly = poly * ax + 0.0066700901;
    poly = poly * ax - 0.0170881256;
    poly = poly * ax + 0.0308918810;
    poly = poly * ax - 0.0501743046;
    poly = poly * ax + 0.0889789874;
    poly = poly * ax - 0.2145988016;
    poly = poly * ax + 1.5707963050;
    let r = sqrt(1.0 - ax) * poly;
    return select(r, PI - r, x < 0.0);
}

// Abramowitz & Stegun 4.4.49 with octant reduction, as `atan2_approx`; atan2(0, 0) = 0.
fn atan2_approx(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let steep = ay > ax;
    let big = select(ax, ay, steep);
    let small = select(ay, ax, steep);
    let t = small / select(big, 1.0, big == 0.0);
    let t2 = t * t;
    var poly = 0.0028662257;
    poly = poly * t2 - 0.0161657367;
    poly = poly * t2 + 0.0429096138;
    poly = poly * t2 - 0.0752896400;
    poly = poly * t2 + 0.1065626393;
    poly = poly * t2 - 0.1420889944;
    poly = poly * t2 + 0.1999355085;
    poly = poly * t2 - 0.3333314528;
    var r = t + t * t2 * poly;
    r = select(r, HALF_PI - r, steep);
    r = select(r, PI - r, x < 0.0);
    return select(r, -r, y < 0.0);
}

// The equirectangular coordinate of a sphere-space unit normal (docs/conventions.md#texture-on-the-sphere).
fn equirect_uv(n: vec3<f32>) -> vec2<f32> {
    let u = 0.5 + atan2_approx(n.x, n.z) / (PI + PI);
    let v = acos_approx(clamp(n.y, -1.0, 1.0)) / PI;
    return vec2<f32>(u, v);
}

fn texel(index: i32) -> vec3<f32> {
    let at = u32(index) * 3u;
    return vec3<f32>(texels[at], texels[at + 1u], texels[at + 2u]);
}

// Bilinear, texel centres at i + ½, u wrapping and v clamped.
fn sample(uv: vec2<f32>) -> vec3<f32> {
    let w = i32(params.texture_width);
    let h = i32(params.texture_height);
    let fx = uv.x * f32(w) - 0.5;
    let fy = uv.y * f32(h) - 0.5;
    let x0 = floor(fx);
    let y0 = floor(fy);
    let tx = fx - x0;
    let ty = fy - y0;
    // u in [0, 1] puts x0 in [−1, w − 1]; a rounding past either end wraps too.
    var xi = i32(x0);
    if xi < 0 {
        xi += w;
    } else if xi >= w {
        xi -= w;
    }
    xi = clamp(xi, 0, w - 1);
    let x1 = select(xi + 1, 0, xi + 1 == w);
    let yi = i32(y0);
    let row0 = clamp(yi, 0, h - 1) * w;
    let row1 = clamp(yi + 1, 0, h - 1) * w;
    let top = texel(row0 + xi) * (1.0 - tx) + texel(row0 + x1) * tx;
    let bottom = texel(row1 + xi) * (1.0 - tx) + texel(row1 + x1) * tx;
    return top * (1.0 - ty) + bottom * ty;
}

struct Shade {
    // ambient + diffuse: what the texture tints.
    diffuse: vec3<f32>,
    specular: vec3<f32>,
}

// x^e for x in [0, 1], e ≥ 0: 0^0 = 1, as `pow_unit`.
fn lobe(x: f32, e: f32) -> f32 {
    if e == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    return exp2(e * log2(x));
}

// Phong at view-space unit normal n, which is also the surface point (docs/conventions.md#lighting).
fn shade(n: vec3<f32>) -> Shade {
    var diffuse = params.ambient.xyz;
    var specular = vec3<f32>(0.0);
    for (var i = 0u; i < params.light_count; i++) {
        let light = lights[i];
        var l = light.source.xyz;
        // The share of the light's intensity that arrives: 1/d² for an inverse-square light.
        var arriving = 1.0;
        if light.source.w != 0.0 {
            // A point light on the surface lights it head-on (L = N).
            let d = light.source.xyz - n;
            let squared = dot(d, d);
            let len = sqrt(squared);
            l = select(d / len, n, len < DEGENERATE);
            arriving = select(1.0, 1.0 / max(squared, NEAREST_SQUARED), light.specular.w != 0.0);
        }
        let n_dot_l = dot(n, l);
        if n_dot_l <= 0.0 {
            continue;
        }
        diffuse += light.diffuse.xyz * (n_dot_l * arriving);
        let h = vec3<f32>(l.x, l.y, l.z + 1.0);
        let h_len = length(h);
        if h_len < DEGENERATE {
            continue;
        }
        let n_dot_h = max(dot(n, h) / h_len, 0.0);
        if n_dot_h < light.diffuse.w {
            continue;
        }
        specular += light.specular.xyz * (lobe(n_dot_h, params.shininess) * arriving);
    }
    return Shade(diffuse, specular);
}

@compute @workgroup_size(8, 8)
fn bake(@builtin(global_invocation_id) id: vec3<u32>) {
    let c = id.x;
    let r = id.y;
    if c >= params.size || r >= params.rows {
        return;
    }
    let k = params.k;
    let inv_k = 1.0 / f32(k);
    let textured = params.texture_width > 0u;
    var diffuse = vec3<f32>(0.0);
    var specular = vec3<f32>(0.0);
    for (var j = 0u; j < k; j++) {
        let y = f32(params.first_row + r) + (f32(j) + 0.5) * inv_k;
        for (var i = 0u; i < k; i++) {
            let x = f32(c) + (f32(i) + 0.5) * inv_k;
            let n = matcap_normal(x, y);
            let light = shade(n);
            var lit = light.diffuse;
            if textured {
                let sphere = params.rotation[0].xyz * n.x + params.rotation[1].xyz * n.y + params.rotation[2].xyz * n.z;
                lit *= sample(equirect_uv(sphere));
            }
            diffuse += lit;
            specular += light.specular;
        }
    }
    let w = inv_k * inv_k;
    let at = (r * params.size + c) * 6u;
    passes[at] = diffuse.x * w;
    passes[at + 1u] = diffuse.y * w;
    passes[at + 2u] = diffuse.z * w;
    passes[at + 3u] = specular.x * w;
    passes[at + 4u] = specular.y * w;
    passes[at + 5u] = specular.z * w;
}

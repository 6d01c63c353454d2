//! The seed's method, as the report's accuracy anchor: Phong evaluated once per vertex of a UV
//! sphere, the colours Gouraud-interpolated across its triangles, rasterised at pixel centres
//! onto the matcap image. Report-only: the product bakes per pixel.

use std::f64::consts::PI;

use matcap_core::geometry::{equirect_uv, Rotation, BLENDER_MATCAP_SCALE};
use matcap_core::real::V3;
use matcap_core::shading::Lighting;
use matcap_core::texture::Texture;
use matcap_core::Recipe;
use rayon::prelude::*;

/// A unit UV sphere in sphere space (docs/conventions.md#spaces), poles on ±y, the front (+z) at u = 0.5
/// as the texture convention puts it (docs/conventions.md#texture-on-the-sphere).
pub struct UvSphere {
    /// Unit normals, which on the unit sphere are also the positions.
    normals: Vec<V3<f32>>,
    /// Counter-clockwise seen from outside.
    triangles: Vec<[u32; 3]>,
}

impl UvSphere {
    /// `slices` meridians and `slices / 2` stacks: 2·slices·(stacks − 1) triangles, each pole a
    /// single vertex.
    pub fn new(slices: usize) -> UvSphere {
        let stacks = slices / 2;
        let mut normals = vec![V3::new(0.0, 1.0, 0.0)];
        for i in 1..stacks {
            let theta = PI * i as f64 / stacks as f64;
            for j in 0..slices {
                let phi = 2.0 * PI * j as f64 / slices as f64;
                let n = [theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos()];
                normals.push(V3::of(n));
            }
        }
        normals.push(V3::new(0.0, -1.0, 0.0));
        let (north, south) = (0, normals.len() as u32 - 1);
        let ring = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
        let mut triangles = Vec::with_capacity(2 * slices * (stacks - 1));
        for j in 0..slices {
            triangles.push([north, ring(1, j), ring(1, j + 1)]);
            for i in 1..stacks - 1 {
                let (a, b, c, d) = (ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1));
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
            triangles.push([ring(stacks - 1, j), south, ring(stacks - 1, j + 1)]);
        }
        UvSphere { normals, triangles }
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
}

/// Rows of the image one rayon task rasterises.
const BAND_ROWS: usize = 16;

/// The combined image (linear RGB, rows from the top, `recipe.size`²) of `sphere` lit per vertex
/// by the recipe's lights and material, with the texture looked up per vertex. Pixels the mesh
/// does not cover keep the clear colour, black, as the seed's renders did: the polygon
/// silhouette falls short of the disk between its rim vertices. Vertices are shaded in
/// parallel, then bands of rows are rasterised in parallel, each over the triangles binned to it.
pub fn render(recipe: &Recipe, texture: Option<&Texture>, sphere: &UvSphere) -> Vec<f32> {
    let size = recipe.size as usize;
    let rotation = Rotation::<f32>::from_euler_xyz_degrees(recipe.rotation);
    let lighting = Lighting::<f32>::new(recipe);
    let colours: Vec<V3<f32>> = sphere
        .normals
        .par_iter()
        .map(|&n| {
            let shade = lighting.shade(rotation.apply(n));
            let tint = texture.map_or(V3::splat(1.0), |t| {
                let (u, v) = equirect_uv(n);
                t.sample(u, v)
            });
            tint.hadamard(shade.diffuse) + shade.specular
        })
        .collect();
    // The inverse of the matcap's pixel → normal mapping (geometry::matcap_normal), so the
    // sphere's outline is the disk's: the view point (x, y) lands at pixel
    // ((0.5 ± 0.496·x)·W, (0.5 − 0.496·y)·W).
    let scale = BLENDER_MATCAP_SCALE * size as f64;
    let scale_x = if recipe.flip { -scale } else { scale };
    let screen: Vec<[f64; 2]> = sphere
        .normals
        .iter()
        .map(|&n| {
            let v = rotation.apply(n);
            [size as f64 / 2.0 + scale_x * v.x as f64, size as f64 / 2.0 - scale * v.y as f64]
        })
        .collect();
    // Front faces are counter-clockwise in view space; the image's y points down (and flip
    // mirrors x), so in pixels their signed area is negative (positive when flipped).
    let front = if recipe.flip { 1.0 } else { -1.0 };
    let prepared: Vec<Prepared> = sphere
        .triangles
        .par_iter()
        .filter_map(|&t| Prepared::new(t.map(|i| screen[i as usize]), t.map(|i| colours[i as usize]), front, size))
        .collect();
    let mut bins = vec![Vec::new(); size.div_ceil(BAND_ROWS)];
    for (i, triangle) in prepared.iter().enumerate() {
        for bin in &mut bins[triangle.rows[0] / BAND_ROWS..=triangle.rows[1] / BAND_ROWS] {
            bin.push(i as u32);
        }
    }
    let mut image = vec![0.0f32; size * size * 3];
    image.par_chunks_mut(BAND_ROWS * size * 3).zip(&bins).enumerate().for_each(|(band, (pixels, triangles))| {
        let rows = band * BAND_ROWS..(band * BAND_ROWS + BAND_ROWS).min(size);
        for &t in triangles {
            prepared[t as usize].rasterise(rows.clone(), size, pixels);
        }
    });
    image
}

/// An edge function A·x + B·y + C, positive on the triangle's inner side.
#[derive(Clone, Copy)]
struct Edge {
    a: f64,
    b: f64,
    c: f64,
    /// Whether a pixel centre exactly on the edge belongs to this triangle (the top-left rule).
    owns_ties: bool,
}

impl Edge {
    /// The edge from `p` to `q` of a triangle whose signed area in pixels is positive.
    fn new(p: [f64; 2], q: [f64; 2]) -> Edge {
        // Set up from the endpoints in one fixed order, so that the two triangles sharing an
        // edge get exactly opposite functions and a pixel centre on it is drawn once.
        let (lo, hi, sign) = if (p[0], p[1]) < (q[0], q[1]) { (p, q, 1.0) } else { (q, p, -1.0) };
        let (dx, dy) = (hi[0] - lo[0], hi[1] - lo[1]);
        let (a, b, c) = (-dy, dx, dy * lo[0] - dx * lo[1]);
        // With y down, the inside lies below a top edge (horizontal, going right) and right of
        // a left edge (going up).
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        Edge { a: sign * a, b: sign * b, c: sign * c, owns_ties: dy < 0.0 || (dy == 0.0 && dx > 0.0) }
    }

    fn at(&self, x: f64, y: f64) -> f64 {
        self.a * x + self.b * y + self.c
    }

    fn covers(&self, e: f64) -> bool {
        e > 0.0 || (e == 0.0 && self.owns_ties)
    }
}

/// A front-facing triangle ready to rasterise: its edges, vertex colours and pixel bounds.
struct Prepared {
    /// Edge i is opposite vertex i, so its function is that vertex's barycentric weight × area.
    edges: [Edge; 3],
    colours: [V3<f32>; 3],
    inv_area: f64,
    /// First and last pixel column and row whose centre the bounding box holds.
    cols: [usize; 2],
    rows: [usize; 2],
}

impl Prepared {
    fn new(mut p: [[f64; 2]; 3], mut colours: [V3<f32>; 3], front: f64, size: usize) -> Option<Prepared> {
        let area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if area * front <= 0.0 {
            return None; // back-facing or edge-on: the sphere is convex, so no depth test is needed
        }
        if area < 0.0 {
            p.swap(1, 2);
            colours.swap(1, 2);
        }
        // Pixel k's centre is k + 0.5: the first inside [lo, hi] is ceil(lo − 0.5).
        let span = |axis: usize| {
            let lo = p.iter().map(|v| v[axis]).fold(f64::MAX, f64::min);
            let hi = p.iter().map(|v| v[axis]).fold(f64::MIN, f64::max);
            let first = (lo - 0.5).ceil().max(0.0);
            let last = (hi - 0.5).floor().min(size as f64 - 1.0);
            (first <= last).then_some([first as usize, last as usize])
        };
        Some(Prepared {
            edges: [Edge::new(p[1], p[2]), Edge::new(p[2], p[0]), Edge::new(p[0], p[1])],
            colours,
            inv_area: 1.0 / area.abs(),
            cols: span(0)?,
            rows: span(1)?,
        })
    }

    /// Its pixels in `rows` into `pixels`, which holds those rows of the image.
    fn rasterise(&self, rows: std::ops::Range<usize>, size: usize, pixels: &mut [f32]) {
        let [e0, e1, e2] = self.edges;
        for r in rows.start.max(self.rows[0])..rows.end.min(self.rows[1] + 1) {
            let y = r as f64 + 0.5;
            for c in self.cols[0]..=self.cols[1] {
                let x = c as f64 + 0.5;
                let (w0, w1, w2) = (e0.at(x, y), e1.at(x, y), e2.at(x, y));
                if !(e0.covers(w0) && e1.covers(w1) && e2.covers(w2)) {
                    continue;
                }
                let [c0, c1, c2] = self.colours;
                let colour = c0.scale((w0 * self.inv_area) as f32)
                    + c1.scale((w1 * self.inv_area) as f32)
                    + c2.scale((w2 * self.inv_area) as f32);
                let at = ((r - rows.start) * size + c) * 3;
                pixels[at..at + 3].copy_from_slice(&[colour.x, colour.y, colour.z]);
            }
        }
    }
}

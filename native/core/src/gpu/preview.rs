//! The host side of shaders/preview.wgsl: each object's mesh and matrices in buffers, drawn in
//! order into a supersampled RGBA32F target with a depth buffer a band of rows at a time, read
//! back and averaged down by the CPU renderer's own `resolve`. Its CPU twin is
//! `preview::render`.

use std::time::Instant;

use glam::{DMat4, DVec4, Mat4};

use super::buffers::{
    buffer_limit, floats, floats_of, read_back, scoped, texels, upload, wait, words, Pacer, CANCELLED, TIMEOUT,
};
use super::device::Device;
use crate::job::Job;
use crate::preview::render::{resolve, transforms};
use crate::preview::{Camera, Image, MatcapImage, Object, Settings};

/// The kernel, with the WGSL it is built from (naga-validated in this crate's tests).
const SHADER: &str = include_str!("../../../../shaders/preview.wgsl");

const TARGET: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

pub(crate) struct PreviewPipeline {
    pipeline: wgpu::RenderPipeline,
    globals: wgpu::BindGroupLayout,
    object: wgpu::BindGroupLayout,
}

impl PreviewPipeline {
    pub fn new(device: &wgpu::Device) -> Result<Self, String> {
        let pipeline = scoped(device, "the preview kernel", || Ok(build(device)))?;
        let (globals, object) = (pipeline.get_bind_group_layout(0), pipeline.get_bind_group_layout(1));
        Ok(PreviewPipeline { pipeline, globals, object })
    }
}

/// The preview's render pipeline: both stages, two vertex buffers (positions, normals), the
/// depth test.
fn build(device: &wgpu::Device) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("preview.wgsl"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let attribute = |location| wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 0,
        shader_location: location,
    };
    let (positions, normals) = ([attribute(0)], [attribute(1)]);
    let layout =
        |attributes| wgpu::VertexBufferLayout { array_stride: 12, step_mode: wgpu::VertexStepMode::Vertex, attributes };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("preview"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("place"),
            compilation_options: Default::default(),
            buffers: &[Some(layout(&positions)), Some(layout(&normals))],
        },
        // Both faces drawn, as Workbench draws them.
        primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            // Nearer wins; on a tie, the first drawn.
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("shade"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: TARGET,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Bytes of a band's read-back at most (and about as much of the colour target): a band of
/// sample rows is drawn, read back and averaged down at a time, so that no buffer or texture
/// nears the adapter's limits (a 16384² picture of samples is 4 GiB) and the host holds the
/// picture's pixels, never all its samples.
const BAND_BYTES: u64 = 1 << 27;
/// Triangles of the first submission: milliseconds even on a software adapter, each
/// triangle covering the whole band. (The pieces after it grow as fast as the device draws:
/// fourfold a submission at most, and a triangle's cost is only known once drawn.)
const FIRST_PIECE_TRIANGLES: u64 = 16;
/// Bytes of a sample of the colour target (RGBA32F).
const SAMPLE_BYTES: u64 = 16;

/// Bytes of a row of `width` samples as a copy into a buffer lays it out.
fn padded_row_bytes(width: u64) -> u64 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
    (width * SAMPLE_BYTES).div_ceil(align) * align
}

/// Sample rows a band holds: whole output rows (`samples` sample rows each), as many as
/// `BAND_BYTES`, the adapter's buffers and textures allow, at least one output row.
fn band_rows(settings: &Settings, limits: &wgpu::Limits) -> u64 {
    let s = settings.samples as u64;
    let row = padded_row_bytes(settings.width as u64 * s);
    let most = (BAND_BYTES.min(limits.max_buffer_size) / row).min(limits.max_texture_dimension_2d as u64);
    ((most / s).max(1) * s).min(settings.height as u64 * s)
}

/// Why this render cannot run on an adapter with `limits`, if it cannot.
pub(crate) fn over_limits(
    objects: &[Object],
    matcap: &MatcapImage,
    settings: &Settings,
    limits: &wgpu::Limits,
) -> Option<String> {
    // (The height is drawn in bands of rows.)
    let side = settings.width * settings.samples;
    if side > limits.max_texture_dimension_2d as usize {
        return Some(format!(
            "a {side}-pixel side (the width times the samples) is over the GPU's limit of {}",
            limits.max_texture_dimension_2d
        ));
    }
    let output_row = padded_row_bytes(side as u64) * settings.samples as u64;
    if output_row > limits.max_buffer_size {
        return Some(format!(
            "a row of {} pixels at {}×{} samples is over the GPU's buffer limit of {} MB",
            settings.width,
            settings.samples,
            settings.samples,
            limits.max_buffer_size >> 20
        ));
    }
    let buffer = buffer_limit(limits) as usize;
    let pass = |p: &crate::preview::matcap::Pass| p.texels.len() * 12;
    if pass(&matcap.diffuse).max(matcap.specular.as_ref().map_or(0, pass)) > buffer {
        return Some(format!("the matcap is over the GPU's buffer limit of {} MB", buffer >> 20));
    }
    let largest = objects.iter().map(|o| (o.mesh.positions.len() * 12).max(o.mesh.indices.len() * 12)).max();
    (largest.unwrap_or(0) > limits.max_buffer_size as usize)
        .then(|| format!("a mesh is over the GPU's buffer limit of {} MB", limits.max_buffer_size >> 20))
}

/// `projection`, then the map of sample rows `first..first + rows` of a `height`-row screen
/// onto a target of `rows` rows: a band drawn as that part of the whole screen (the same
/// map, `rows` = `height`, where there is one band).
fn band_projection(projection: Mat4, height: u64, first: u64, rows: u64) -> Mat4 {
    // NDC y' = a·y + b: the band's top row to +1, its bottom to −1.
    let a = height as f64 / rows as f64;
    let b = 1.0 - a + 2.0 * first as f64 / rows as f64;
    let band = DMat4::from_cols(DVec4::X, DVec4::new(0.0, a, 0.0, 0.0), DVec4::Z, DVec4::new(0.0, b, 0.0, 1.0));
    (band * projection.as_dmat4()).as_mat4()
}

/// One object's draw: its bind group, buffers and triangle count.
struct Draw {
    bind_group: wgpu::BindGroup,
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    indices: wgpu::Buffer,
    triangles: u64,
}

/// Render `objects` with `matcap` from `camera` on `gpu` with `pipeline` (built on it; checked as `preview::render`
/// checks), as `job`'s work: in bands of rows, each drawn in submissions of as many triangles
/// as last about a submission's time (`Pacer`), then read back and averaged down; a unit of
/// progress a triangle drawn in a band and one a band read back, and `CANCELLED` once `job`
/// is cancelled (within a submission's time).
pub(crate) fn render(
    gpu: &Device,
    pipeline: &PreviewPipeline,
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    job: &Job,
) -> Result<Image, String> {
    if let Some(reason) = over_limits(objects, matcap, settings, &gpu.limits) {
        return Err(reason);
    }
    let (device, queue) = (&gpu.device, &gpu.queue);
    let s = settings.samples;
    let (width, height) = ((settings.width * s) as u64, (settings.height * s) as u64);
    let band = band_rows(settings, &gpu.limits);
    let mut rgba = vec![0.0; settings.width * settings.height * 4];
    scoped(device, "the preview", || {
        let buffer = |label: &str, contents: &[u8], usage| upload(device, queue, label, contents, usage);
        let specular = matcap.specular.as_ref();
        let (sw, sh) = specular.map_or((0, 0), |p| (p.width as u32, p.height as u32));
        let flags = [
            u32::from(camera.is_perspective()),
            u32::from(settings.flip),
            matcap.diffuse.width as u32,
            matcap.diffuse.height as u32,
            sw,
            sh,
            camera.incident_depth_scale().to_bits(),
            0,
        ];
        let globals_of = |projection: Mat4| {
            let mut globals = floats(projection.to_cols_array());
            globals.extend(words(flags));
            globals
        };
        let globals = buffer("globals", &globals_of(camera.projection), wgpu::BufferUsages::UNIFORM);
        let diffuse = buffer("diffuse", &texels(&matcap.diffuse.texels), wgpu::BufferUsages::STORAGE);
        let specular = buffer("specular", &specular.map_or(vec![], |p| texels(&p.texels)), wgpu::BufferUsages::STORAGE);
        let shared = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("preview"),
            layout: &pipeline.globals,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: diffuse.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: specular.as_entire_binding() },
            ],
        });
        let mut draws = Vec::with_capacity(objects.len());
        for (i, object) in objects.iter().enumerate() {
            let (model_view, normal_matrix) = transforms(object, camera, i).map_err(|e| e.to_string())?;
            let mut uniform = floats(model_view.to_cols_array());
            let columns = normal_matrix.to_cols_array_2d();
            uniform.extend(floats(columns.iter().flat_map(|c| [c[0], c[1], c[2], 0.0])));
            let [r, g, b] = object.base_color;
            uniform.extend(floats([r, g, b, 0.0]));
            let uniform = buffer("object", &uniform, wgpu::BufferUsages::UNIFORM);
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("object"),
                layout: &pipeline.object,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
            });
            let mesh = object.mesh;
            draws.push(Draw {
                bind_group,
                positions: buffer("positions", &texels(&mesh.positions), wgpu::BufferUsages::VERTEX),
                normals: buffer("normals", &texels(&mesh.normals), wgpu::BufferUsages::VERTEX),
                indices: buffer("indices", &words(mesh.indices.iter().flatten().copied()), wgpu::BufferUsages::INDEX),
                triangles: mesh.indices.len() as u64,
            });
        }
        let target = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: width as u32, height: band as u32, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = target("colour", TARGET, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC);
        let depth = target("depth", DEPTH, wgpu::TextureUsages::RENDER_ATTACHMENT);
        let (colour_view, depth_view) =
            (colour.create_view(&Default::default()), depth.create_view(&Default::default()));
        let (row_bytes, padded) = (width * SAMPLE_BYTES, padded_row_bytes(width));
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded * band,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let triangles: u64 = draws.iter().map(|d| d.triangles).sum();
        let bands = height.div_ceil(band);
        job.expect(bands * (triangles + 1));
        let mut pacer = Pacer::new(FIRST_PIECE_TRIANGLES, triangles);
        let mut samples: Vec<[f32; 4]> = Vec::with_capacity((width * band) as usize);
        for first_row in (0..height).step_by(band as usize) {
            let rows = band.min(height - first_row);
            queue.write_buffer(&globals, 0, &globals_of(band_projection(camera.projection, height, first_row, band)));
            // The band's triangles in order, a submission at a time: the first clears the
            // target, each after it draws over what the ones before left.
            let mut drawn = 0;
            loop {
                let piece = drawn..(drawn + pacer.next()).min(triangles);
                let started = Instant::now();
                let mut encoder =
                    device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("preview") });
                draw(&mut encoder, pipeline, &shared, &draws, piece.clone(), (&colour_view, &depth_view), settings);
                wait(device, queue.submit([encoder.finish()]), TIMEOUT)?;
                pacer.took(piece.end - piece.start, started.elapsed());
                job.advance(piece.end - piece.start);
                if job.is_cancelled() {
                    return Err(CANCELLED.to_owned());
                }
                drawn = piece.end;
                if drawn == triangles {
                    break;
                }
            }
            let mut encoder =
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
            encoder.copy_texture_to_buffer(
                colour.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded as u32),
                        rows_per_image: None,
                    },
                },
                wgpu::Extent3d { width: width as u32, height: rows as u32, depth_or_array_layers: 1 },
            );
            let submission = queue.submit([encoder.finish()]);
            samples.clear();
            read_back(device, &readback, padded * rows, submission, TIMEOUT, |bytes| {
                for row in bytes.chunks_exact(padded as usize) {
                    let values: Vec<f32> = floats_of(&row[..row_bytes as usize]).collect();
                    samples.extend(values.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]));
                }
            })?;
            let out_rows = (first_row / s as u64) as usize..((first_row + rows) / s as u64) as usize;
            let out = &mut rgba[out_rows.start * settings.width * 4..out_rows.end * settings.width * 4];
            if s == 1 {
                out.copy_from_slice(samples.as_flattened());
            } else {
                resolve(&samples, width as usize, s, out);
            }
            job.advance(1);
            if job.is_cancelled() {
                return Err(CANCELLED.to_owned());
            }
        }
        Ok(())
    })?;
    Ok(Image { width: settings.width, height: settings.height, rgba })
}

/// A render pass drawing triangles `piece` of the scene (the objects' triangles one object
/// after another) into `target`: cleared to the background first where the piece starts the
/// band, else drawn over it.
fn draw(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &PreviewPipeline,
    shared: &wgpu::BindGroup,
    draws: &[Draw],
    piece: std::ops::Range<u64>,
    (colour, depth): (&wgpu::TextureView, &wgpu::TextureView),
    settings: &Settings,
) {
    let [r, g, b, a] = settings.background.map(f64::from);
    let starts = piece.start == 0;
    let load = |clear| if starts { wgpu::LoadOp::Clear(clear) } else { wgpu::LoadOp::Load };
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("preview"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: load(wgpu::Color { r, g, b, a }), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: if starts { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load },
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(&pipeline.pipeline);
    pass.set_bind_group(0, shared, &[]);
    let mut first = 0;
    for d in draws {
        let (lo, hi) = (piece.start.max(first), piece.end.min(first + d.triangles));
        if lo < hi {
            pass.set_bind_group(1, &d.bind_group, &[]);
            pass.set_vertex_buffer(0, d.positions.slice(..));
            pass.set_vertex_buffer(1, d.normals.slice(..));
            pass.set_index_buffer(d.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(((lo - first) * 3) as u32..((hi - first) * 3) as u32, 0, 0..1);
        }
        first += d.triangles;
    }
}

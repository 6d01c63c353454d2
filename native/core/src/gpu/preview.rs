//! The host side of shaders/preview.wgsl: each object's mesh and matrices in buffers, one draw
//! each into a supersampled RGBA32F target with a depth buffer, read back and averaged down by
//! the CPU renderer's own `resolve`. Its CPU twin is `preview::render`.

use super::buffers::{buffer_limit, floats, floats_of, read_back, scoped, texels, upload, words, TIMEOUT};
use super::device::Gpu;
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

/// Why this render cannot run on an adapter with `limits`, if it cannot.
pub(crate) fn over_limits(
    objects: &[Object],
    matcap: &MatcapImage,
    settings: &Settings,
    limits: &wgpu::Limits,
) -> Option<String> {
    let side = settings.width.max(settings.height) * settings.samples;
    if side > limits.max_texture_dimension_2d as usize {
        return Some(format!(
            "a {side}-pixel side (the size times the samples) is over the GPU's limit of {}",
            limits.max_texture_dimension_2d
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

/// Render `objects` with `matcap` from `camera` on `gpu` (checked as `preview::render` checks).
pub(crate) fn render(
    gpu: &Gpu,
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
) -> Result<Image, String> {
    if let Some(reason) = over_limits(objects, matcap, settings, &gpu.limits) {
        return Err(reason);
    }
    let (device, queue, pipeline) = (&gpu.device, &gpu.queue, &gpu.preview);
    let s = settings.samples;
    let (width, height) = ((settings.width * s) as u32, (settings.height * s) as u32);
    let samples = scoped(device, "the preview", || {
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
        let mut globals = floats(camera.projection.to_cols_array());
        globals.extend(words(flags));
        let globals = buffer("globals", &globals, wgpu::BufferUsages::UNIFORM);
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
        // Each object's buffers and bind group.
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
            let positions = buffer("positions", &texels(&mesh.positions), wgpu::BufferUsages::VERTEX);
            let normals = buffer("normals", &texels(&mesh.normals), wgpu::BufferUsages::VERTEX);
            let indices = buffer("indices", &words(mesh.indices.iter().flatten().copied()), wgpu::BufferUsages::INDEX);
            draws.push((bind_group, positions, normals, indices, mesh.indices.len() as u32 * 3));
        }
        let target = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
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
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("preview") });
        {
            let [r, g, b, a] = settings.background.map(f64::from);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("preview"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &colour_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline.pipeline);
            pass.set_bind_group(0, &shared, &[]);
            for (bind_group, positions, normals, indices, count) in &draws {
                pass.set_bind_group(1, bind_group, &[]);
                pass.set_vertex_buffer(0, positions.slice(..));
                pass.set_vertex_buffer(1, normals.slice(..));
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
        // Rows padded to the copy's alignment.
        let row_bytes = width as u64 * 16;
        let padded =
            row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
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
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        let submission = queue.submit([encoder.finish()]);
        let mut samples: Vec<[f32; 4]> = Vec::with_capacity(width as usize * height as usize);
        read_back(device, &readback, padded * height as u64, submission, TIMEOUT, |bytes| {
            for row in bytes.chunks_exact(padded as usize) {
                let values: Vec<f32> = floats_of(&row[..row_bytes as usize]).collect();
                samples.extend(values.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]));
            }
        })?;
        Ok(samples)
    })?;
    let rgba = if s == 1 {
        samples.into_iter().flatten().collect()
    } else {
        let mut out = vec![0.0; settings.width * settings.height * 4];
        resolve(&samples, width as usize, s, &mut out);
        out
    };
    Ok(Image { width: settings.width, height: settings.height, rgba })
}

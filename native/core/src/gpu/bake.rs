//! The host side of shaders/bake.wgsl: the recipe's constants packed as the shader reads them,
//! the texture and the passes in storage buffers, the image baked a band of rows at a time,
//! each band its own submission: the job's cancel is looked at and its progress counted
//! between them. Its CPU twin is the fixed k×k bake (`Setup::pixels`), which tests hold it to.

use std::time::Instant;

use super::buffers::{buffer_limit, floats_of, read_back, scoped, texels, upload, words, Pacer, CANCELLED, TIMEOUT};
use super::device::Device;
use crate::bake::{Matcap, Setup};
use crate::job::Job;
use crate::recipe::{Falloff, Recipe};
use crate::shading::Source;
use crate::texture::Texture;

/// The kernel, with the WGSL it is built from (naga-validated in this crate's tests).
pub(crate) const SHADER: &str = include_str!("../../../../shaders/bake.wgsl");

/// Sub-samples one dispatch may hold: far under a second on any GPU, so that no band trips
/// a driver's watchdog (Windows resets a GPU busy for two seconds). Bands are smaller where
/// the device is slow (`Pacer`).
const SUB_SAMPLES_PER_DISPATCH: u64 = 1 << 27;
/// Sub-samples of the first band: milliseconds even on a software adapter.
const FIRST_BAND_SUB_SAMPLES: u64 = 1 << 20;

/// Bytes per pixel of the passes' buffer: diffuse RGB, specular RGB, f32.
const PIXEL_BYTES: u64 = 24;

pub(crate) struct BakePipeline {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl BakePipeline {
    pub fn new(device: &wgpu::Device) -> Result<Self, String> {
        let pipeline = scoped(device, "the bake kernel", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("bake.wgsl"),
                source: wgpu::ShaderSource::Wgsl(SHADER.into()),
            });
            Ok(device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("bake"),
                layout: None,
                module: &module,
                entry_point: Some("bake"),
                compilation_options: Default::default(),
                cache: None,
            }))
        })?;
        let layout = pipeline.get_bind_group_layout(0);
        Ok(BakePipeline { pipeline, layout })
    }
}

fn vec4(v: [f32; 3], w: f32) -> [u32; 4] {
    [v[0].to_bits(), v[1].to_bits(), v[2].to_bits(), w.to_bits()]
}

/// The shader's `Light` array (at least one entry: a storage buffer may not be empty).
fn lights(setup: &Setup<'_, f32>) -> Vec<u8> {
    let packed = setup.lighting.lights.iter().flat_map(|light| {
        let (source, w, inverse_square) = match light.source {
            Source::Towards(l) => ([l.x, l.y, l.z], 0.0, 0.0),
            Source::Position(p, Falloff::None) => ([p.x, p.y, p.z], 1.0, 0.0),
            Source::Position(p, Falloff::InverseSquare) => ([p.x, p.y, p.z], 1.0, 1.0),
        };
        let (d, s) = (light.diffuse, light.specular);
        [vec4(source, w), vec4([d.x, d.y, d.z], light.n_dot_h_cutoff), vec4([s.x, s.y, s.z], inverse_square)].concat()
    });
    let mut words: Vec<u32> = packed.collect();
    words.resize(words.len().max(12), 0);
    self::words(words)
}

/// The shader's `Params` for rows `first_row..first_row + rows`.
fn params_bytes(setup: &Setup<'_, f32>, k: u32, first_row: u32, rows: u32) -> Vec<u8> {
    let (w, h) = setup.texture.map_or((0, 0), |t| (t.width as u32, t.height as u32));
    let lighting = &setup.lighting;
    let head = [
        setup.size as u32,
        k,
        first_row,
        rows,
        u32::from(setup.flip),
        lighting.lights.len() as u32,
        w,
        h,
        lighting.shininess.to_bits(),
        0,
        0,
        0,
    ];
    let a = lighting.ambient;
    let rotation = setup.rotation.rows.iter().flat_map(|r| vec4([r.x, r.y, r.z], 0.0));
    words(head.into_iter().chain(vec4([a.x, a.y, a.z], 0.0)).chain(rotation))
}

/// Rows a band may hold: as many as the adapter's buffers and `SUB_SAMPLES_PER_DISPATCH`
/// allow.
pub(crate) fn band_rows(size: u64, k: u64, limits: &wgpu::Limits) -> u64 {
    let by_buffer = buffer_limit(limits) / (size * PIXEL_BYTES);
    let by_work = SUB_SAMPLES_PER_DISPATCH / (size * k * k);
    let by_dispatch = limits.max_compute_workgroups_per_dimension as u64 * 8;
    by_buffer.min(by_work).min(by_dispatch).clamp(1, size)
}

/// Why a `size`² bake with `texture` cannot run on an adapter with `limits`, if it cannot:
/// the texture or a row of the passes would exceed its largest buffer.
pub(crate) fn over_limits(size: u64, texture: Option<&Texture>, limits: &wgpu::Limits) -> Option<String> {
    let buffer_limit = buffer_limit(limits);
    let texel_bytes = texture.map_or(0, |t| t.texels.len() as u64 * 12);
    if let Some(t) = texture.filter(|_| texel_bytes > buffer_limit) {
        return Some(format!(
            "the {}×{} texture needs {} MB, over the GPU's buffer limit of {} MB",
            t.width,
            t.height,
            texel_bytes >> 20,
            buffer_limit >> 20
        ));
    }
    (size * PIXEL_BYTES > buffer_limit)
        .then(|| format!("a row of {size} pixels is over the GPU's buffer limit of {} MB", buffer_limit >> 20))
}

/// Bake a validated recipe with `k`×`k` sub-samples a pixel on `gpu` with `pipeline` (built
/// on it), as `job`'s work: a unit of progress a row; `CANCELLED` once `job` is cancelled
/// (within a band's time).
pub(crate) fn bake(
    gpu: &Device,
    pipeline: &BakePipeline,
    recipe: &Recipe,
    texture: Option<&Texture>,
    k: u32,
    job: &Job,
) -> Result<Matcap, String> {
    if recipe.environment.is_some() {
        return Err("an environment is baked on the CPU: the GPU kernel has no lobe maps".into());
    }
    if let Some(reason) = over_limits(recipe.size as u64, texture, &gpu.limits) {
        return Err(reason);
    }
    bake_in_bands(gpu, pipeline, recipe, texture, k, band_rows(recipe.size as u64, k as u64, &gpu.limits), job)
}

/// `bake`, in bands of at most `most_rows` rows, each a dispatch sized to last about a
/// submission's time (`Pacer`).
pub(crate) fn bake_in_bands(
    gpu: &Device,
    pipeline: &BakePipeline,
    recipe: &Recipe,
    texture: Option<&Texture>,
    k: u32,
    most_rows: u64,
    job: &Job,
) -> Result<Matcap, String> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let setup = Setup::<f32>::new(recipe, texture);
    let size = setup.size as u64;
    scoped(device, "the bake", || {
        let storage =
            |label: &str, contents: &[u8]| upload(device, queue, label, contents, wgpu::BufferUsages::STORAGE);
        let lights = storage("lights", &lights(&setup));
        let texels = storage("texels", &texture.map_or(vec![], |t| texels(&t.texels)));
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: params_bytes(&setup, k, 0, 0).len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let band_bytes = most_rows * size * PIXEL_BYTES;
        let passes = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("passes"),
            size: band_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: band_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bake"),
            layout: &pipeline.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: lights.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: texels.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: passes.as_entire_binding() },
            ],
        });
        let pixels = (size * size) as usize;
        let (mut diffuse, mut specular) = (Vec::with_capacity(pixels * 3), Vec::with_capacity(pixels * 3));
        job.expect(size);
        let mut pacer = Pacer::new(FIRST_BAND_SUB_SAMPLES / (size * k as u64 * k as u64), most_rows);
        let mut first_row = 0;
        while first_row < size {
            let rows = pacer.next().min(size - first_row);
            let started = Instant::now();
            queue.write_buffer(&params, 0, &params_bytes(&setup, k, first_row as u32, rows as u32));
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bake") });
            {
                let mut pass = encoder
                    .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("bake"), timestamp_writes: None });
                pass.set_pipeline(&pipeline.pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(size.div_ceil(8) as u32, rows.div_ceil(8) as u32, 1);
            }
            let bytes = rows * size * PIXEL_BYTES;
            encoder.copy_buffer_to_buffer(&passes, 0, &readback, 0, bytes);
            let submission = queue.submit([encoder.finish()]);
            read_back(device, &readback, bytes, submission, TIMEOUT, |view| {
                let values: Vec<f32> = floats_of(view).collect();
                for pixel in values.chunks_exact(6) {
                    diffuse.extend_from_slice(&pixel[..3]);
                    specular.extend_from_slice(&pixel[3..]);
                }
            })?;
            pacer.took(rows, started.elapsed());
            job.advance(rows);
            first_row += rows;
            if job.is_cancelled() {
                return Err(CANCELLED.to_owned());
            }
        }
        let combined = diffuse.iter().zip(&specular).map(|(d, s)| d + s).collect();
        Ok(Matcap { size: setup.size, diffuse, specular, combined })
    })
}

//! The GPU bake against its CPU twin and against the f64 reference, on a software adapter in
//! CI (lavapipe). With MATCAP_REQUIRE_GPU set (`make test` sets it) a missing adapter fails
//! every test here; without it they say they were skipped.

use std::sync::Arc;

use super::bake::{bake_in_bands, band_rows, over_limits};
use super::shared::{device, device_in, Gpu};
use super::*;
use crate::backend::{bake_on, gpu_samples_per_axis, Backend, MadeBy};
use crate::bake::bake_with_texture;
use crate::recipe::{Samples, ValidRecipe};
use crate::reference::{bake_reference, recipes, srgb8_error};
use crate::{Job, Recipe};

/// `recipe`, validated, as the backends take it.
fn valid(recipe: &Recipe) -> ValidRecipe {
    ValidRecipe::new(recipe.clone()).unwrap()
}

/// The device the tests run on (any adapter), logged; None (with a message) only where no
/// adapter is found and MATCAP_REQUIRE_GPU is unset.
fn gpu() -> Option<Arc<Gpu>> {
    match device(AdapterChoice::Any) {
        Ok(Some(gpu)) => {
            eprintln!(
                "GPU tests on {} ({}, {}, {})",
                gpu.adapter.name, gpu.adapter.kind, gpu.adapter.api, gpu.adapter.driver
            );
            Some(gpu)
        }
        Ok(None) => unreachable!("the Gpu choice opens any adapter or says why not"),
        Err(e) if std::env::var_os("MATCAP_REQUIRE_GPU").is_some() => panic!("MATCAP_REQUIRE_GPU is set, but {e}"),
        Err(e) => {
            eprintln!("SKIPPED (set MATCAP_REQUIRE_GPU=1 to fail instead): {e}");
            None
        }
    }
}

/// Every case of the reference set and the hard cases at `size`², `samples` a pixel.
fn cases(size: u32, samples: Samples) -> impl Iterator<Item = (&'static str, Recipe, bool)> {
    recipes::CASES.into_iter().map(move |name| {
        let (recipe, textured) = recipes::case(name);
        (name, Recipe { size, samples, ..recipe }, textured)
    })
}

fn the_gpu_bake(gpu: &Gpu, recipe: &Recipe, texture: Option<&Texture>) -> Matcap {
    let matcap = bake::bake(gpu, &gpu.bake, recipe, texture, gpu_samples_per_axis(recipe.samples), &Job::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let finite = matcap.diffuse.iter().chain(&matcap.specular).chain(&matcap.combined).all(|v| v.is_finite());
    assert!(finite, "no NaN or Inf");
    matcap
}

/// The kernel against its twin, the CPU's fixed 4×4 bake: RMSE ≤ 0.1 and max ≤ 2 (8-bit sRGB
/// steps) on every case at 128².
#[test]
fn the_bake_kernel_matches_its_cpu_twin() {
    let Some(gpu) = gpu() else { return };
    let checker = recipes::checker_texture();
    for (name, recipe, textured) in cases(128, Samples::Fixed(4)) {
        let texture = textured.then_some(&checker);
        let on_gpu = the_gpu_bake(&gpu, &recipe, texture);
        let on_cpu = bake_with_texture(&recipe, texture);
        for (pass, (g, c)) in [
            ("diffuse", (&on_gpu.diffuse, &on_cpu.diffuse)),
            ("specular", (&on_gpu.specular, &on_cpu.specular)),
            ("combined", (&on_gpu.combined, &on_cpu.combined)),
        ] {
            let twin: Vec<f64> = c.iter().map(|v| *v as f64).collect();
            let e = srgb8_error(g, &twin, 128);
            eprintln!("{name}, {pass}: rmse {:.4} max {:.3} against the CPU", e.rmse, e.max);
            assert!(e.rmse <= 0.1 && e.max <= 2.0, "{name}, {pass}: rmse {:.3} max {:.3}", e.rmse, e.max);
        }
    }
}

/// What the GPU gives an adaptive recipe (fixed `ADAPTIVE_ON_GPU`²) meets the CPU default's
/// bound against the f64 reference, RMSE ≤ 0.25 and p99 ≤ 1.0, on every case: at 128², or at
/// MATCAP_GPU_CHECK_SIZE (scripts/gpu_check.sh checks 512²).
#[test]
fn adaptive_on_the_gpu_meets_the_default_bound() {
    let Some(gpu) = gpu() else { return };
    let size = std::env::var("MATCAP_GPU_CHECK_SIZE").map_or(128, |s| s.parse().expect("a size"));
    let checker = recipes::checker_texture();
    for (name, recipe, textured) in cases(size, Samples::Adaptive) {
        let texture = textured.then_some(&checker);
        let on_gpu = the_gpu_bake(&gpu, &recipe, texture);
        let e = srgb8_error(&on_gpu.combined, &bake_reference(&recipe, texture).combined, size as usize);
        eprintln!("{name}: rmse {:.3} p99 {:.3} max {:.3} against the reference", e.rmse, e.p99, e.max);
        assert!(e.rmse <= 0.25 && e.p99 <= 1.0, "{name}: rmse {:.3} p99 {:.3} (max {:.3})", e.rmse, e.p99, e.max);
    }
}

/// Inverse-square lights, close to the sphere and far, on the GPU and its CPU twin (fixed
/// 4×4): within 10⁻⁴ of each other in linear light, relatively, in both passes; and one on the
/// surface (10¹² times its intensity under it) stays finite.
#[test]
fn an_inverse_square_falloff_matches_its_cpu_twin() {
    let Some(gpu) = gpu() else { return };
    let checker = recipes::checker_texture();
    let material = crate::recipe::Material { shininess: 120.0, ks: 1.0, ..crate::recipe::Material::default() };
    let lights = vec![
        recipes::close_light([0.0, 0.0, 1.05], 0.001),
        recipes::close_light([0.45, 0.45, 0.8], 3e-4),
        recipes::close_light([-3.0, 1.0, 2.0], 6.0),
    ];
    let recipe = Recipe { size: 128, samples: Samples::Fixed(4), material, lights, ..Recipe::default() };
    for texture in [None, Some(&checker)] {
        let (on_gpu, on_cpu) = (the_gpu_bake(&gpu, &recipe, texture), bake_with_texture(&recipe, texture));
        let mut worst = 0.0f32;
        for (g, c) in on_gpu.diffuse.iter().chain(&on_gpu.specular).zip(on_cpu.diffuse.iter().chain(&on_cpu.specular)) {
            worst = worst.max((g - c).abs() / (c.abs() + 1e-3));
        }
        eprintln!("textured {}: the largest difference from the CPU, relative, {worst:.2e}", texture.is_some());
        assert!(worst <= 1e-4, "{worst}");
    }
    let on_surface = Recipe { lights: vec![recipes::close_light([0.0, 0.6, 0.8], 1.0)], ..recipe };
    the_gpu_bake(&gpu, &on_surface, None);
}

/// A bake split into bands of rows is the same, bit for bit, as one band: the bands' rows and
/// offsets line up.
#[test]
fn bands_join_without_a_seam() {
    let Some(gpu) = gpu() else { return };
    let checker = recipes::checker_texture();
    let recipe =
        Recipe { size: 61, samples: Samples::Fixed(3), rotation: [10.0, 40.0, 0.0], ..recipes::three_lights() };
    let whole = bake_in_bands(&gpu, &gpu.bake, &recipe, Some(&checker), 3, 61, &Job::default()).unwrap();
    for rows in [1, 7, 60] {
        let banded = bake_in_bands(&gpu, &gpu.bake, &recipe, Some(&checker), 3, rows, &Job::default()).unwrap();
        assert_eq!(banded, whole, "at most {rows} rows a band");
    }
}

#[test]
fn one_pixel_and_no_lights_are_baked() {
    let Some(gpu) = gpu() else { return };
    let recipe = Recipe { size: 1, samples: Samples::Fixed(5), lights: vec![], ..Recipe::default() };
    let on_gpu = the_gpu_bake(&gpu, &recipe, None);
    let on_cpu = bake_with_texture(&recipe, None);
    for (g, c) in on_gpu.combined.iter().zip(&on_cpu.combined) {
        assert!((g - c).abs() <= 1e-5, "{g} vs {c}");
    }
}

/// The backend choices on this machine: `Gpu` says which adapter made the result; `Auto`
/// takes the CPU where there is no hardware GPU (a software one is never picked) or the job is
/// small.
#[test]
fn the_choice_of_backend_is_honoured_and_reported() {
    let Some(gpu) = gpu() else { return };
    let recipe = Recipe { size: 64, samples: Samples::Fixed(2), ..recipes::three_lights() };
    let (_, made_by) = bake_on(&valid(&recipe), None, Backend::Gpu, &Job::default()).unwrap();
    assert_eq!(made_by, MadeBy::Gpu(gpu.adapter.clone()));
    assert!(made_by.to_string().starts_with("gpu: "), "{made_by}");
    let (_, small) = bake_on(&valid(&recipe), None, Backend::Auto, &Job::default()).unwrap();
    assert_eq!(small, MadeBy::Cpu { reason: None }, "a 64² 2×2 bake is left to the CPU");
    let large = Recipe { size: 512, samples: Samples::Fixed(4), ..recipe };
    let (_, made_by) = bake_on(&valid(&large), None, Backend::Auto, &Job::default()).unwrap();
    let hardware = adapters().into_iter().find(|a| a.is_hardware());
    match hardware {
        None => assert_eq!(made_by, MadeBy::Cpu { reason: None }, "no hardware GPU here"),
        Some(_) => assert!(matches!(made_by, MadeBy::Gpu(ref a) if a.is_hardware()), "{made_by}"),
    }
    assert!(adapters().contains(&gpu.adapter), "the adapter in use is listed");
}

/// A lost device (a driver reset or a removed GPU; here one destroyed) fails the job it was
/// given with a message, neither a panic nor a hang, and the next call gets a new device whose
/// bake is the same as the shared device's.
#[test]
fn a_lost_device_is_replaced_at_the_next_call() {
    let Some(shared) = gpu() else { return };
    // A slot of its own: the shared device goes on serving the other tests.
    let slot = std::sync::Mutex::new(None);
    let first = device_in(&slot, AdapterChoice::Any).unwrap().expect("an adapter");
    assert!(Arc::ptr_eq(&first, &device_in(&slot, AdapterChoice::Any).unwrap().unwrap()), "kept while it works");
    let recipe = Recipe { size: 32, samples: Samples::Fixed(2), ..recipes::three_lights() };
    first.device.destroy();
    let failed =
        bake::bake(&first, &first.bake, &recipe, None, 2, &Job::default()).expect_err("a bake on a lost device fails");
    eprintln!("on the lost device: {failed}");
    // (A destroyed device is lost once its queue is empty, the WebGPU rule, seen at a poll.)
    let _ = first.device.poll(wgpu::PollType::Poll);
    let second = device_in(&slot, AdapterChoice::Any).unwrap().expect("an adapter");
    assert!(!Arc::ptr_eq(&first, &second), "the lost device was replaced");
    assert_eq!(the_gpu_bake(&second, &recipe, None), the_gpu_bake(&shared, &recipe, None));
}

/// Jobs over the adapter's buffers are refused with the reason (which `Auto` bakes on the CPU
/// and reports), and bands shrink to fit the buffers and the work a dispatch may hold.
#[test]
fn limits_are_respected() {
    let limits = wgpu::Limits { max_storage_buffer_binding_size: 1 << 20, ..wgpu::Limits::default() };
    let small = Texture::new(4, 2, vec![[0.5; 3]; 8]).unwrap();
    assert_eq!(over_limits(1024, Some(&small), &limits), None);
    let wide = Texture::new(512, 256, vec![[0.5; 3]; 512 * 256]).unwrap();
    let reason = over_limits(64, Some(&wide), &limits).expect("1.5 MB of texels over a 1 MB buffer");
    assert!(reason.contains("512×256 texture") && reason.contains("limit of 1 MB"), "{reason}");
    assert!(over_limits(1 << 16, None, &limits).is_some(), "a 65,536-pixel row is 1.5 MB");
    // 1 MB holds 43 rows of 1024 pixels; 2^27 sub-samples hold 8 rows of 1024 at 128×128.
    assert_eq!(band_rows(1024, 1, &limits), 42);
    assert_eq!(band_rows(1024, 128, &limits), 8);
    assert_eq!(band_rows(8, 1, &limits), 8);
    // A preview's supersampled target must fit the adapter's textures.
    use crate::preview::{MatcapImage, Object, Settings};
    let mesh = crate::reference::uv_sphere(2, 1.0, [0.0; 3]);
    let objects = [Object { mesh: &mesh, matrix: glam::Mat4::IDENTITY, base_color: [1.0; 3] }];
    let matcap = MatcapImage::of_passes(4, &[0.5; 48], &[0.0; 48]);
    let small = wgpu::Limits { max_texture_dimension_2d: 1024, ..wgpu::Limits::default() };
    let settings = Settings { width: 600, height: 100, background: [0.0; 4], flip: false, samples: 1 };
    assert_eq!(super::preview::over_limits(&objects, &matcap, &settings, &small), None);
    let supersampled = Settings { samples: 2, ..settings };
    let reason = super::preview::over_limits(&objects, &matcap, &supersampled, &small).expect("1200 > 1024");
    assert!(reason.contains("1200-pixel side") && reason.contains("limit of 1024"), "{reason}");
    // Its height is drawn in bands of rows.
    let tall = Settings { width: 100, height: 600, ..supersampled };
    assert_eq!(super::preview::over_limits(&objects, &matcap, &tall, &small), None);
}

/// The share of pixels whose every channel is within 1/255 of the CPU's, display-encoded
/// (sRGB colour, alpha as it is).
fn share_within_one_code(gpu: &crate::preview::Image, cpu: &crate::preview::Image) -> f64 {
    let code = |v: f32| crate::colour::linear_to_srgb(v) * 255.0;
    let close =
        gpu.rgba.chunks_exact(4).zip(cpu.rgba.chunks_exact(4)).filter(|(g, c)| {
            (0..3).all(|k| (code(g[k]) - code(c[k])).abs() <= 1.0) && (g[3] - c[3]).abs() * 255.0 <= 1.0
        });
    close.count() as f64 / (gpu.rgba.len() / 4) as f64
}

/// The preview kernel against its twin, the CPU renderer: at least 99.5 % of pixels within
/// 1/255, on scenes that exercise each part: perspective and orthographic, supersampling,
/// flip, a transparent background, overlapping objects (depth), non-uniform scale (the normal
/// matrix), back faces, base colours, a one-pass matcap.
#[test]
fn the_preview_kernel_matches_its_cpu_twin() {
    use crate::preview::{render, Camera, MatcapImage, Object, Settings};
    use glam::{Mat4, Quat, Vec3};
    let Some(gpu) = gpu() else { return };
    let checker = recipes::checker_texture();
    let baked =
        bake_with_texture(&Recipe { size: 128, samples: Samples::Fixed(2), ..recipes::three_lights() }, Some(&checker));
    let two_pass = MatcapImage::of_bake(&baked);
    let one_pass = MatcapImage { specular: None, ..two_pass.clone() };
    let sphere = crate::reference::uv_sphere(24, 1.0, [0.0; 3]);
    let cube_ish = crate::reference::uv_sphere(3, 0.8, [0.0; 3]);
    // Cut open: the inside (back faces) shows through.
    let open =
        crate::preview::Mesh { indices: sphere.indices[..sphere.indices.len() * 2 / 3].to_vec(), ..sphere.clone() };
    let framed = Camera::frame(&sphere, 240, 180, Vec3::new(0.3, -1.0, 0.4)).unwrap();
    // GL's orthographic projection of x in ±2, y in ±1.5, depth 0.1 to 20, by columns.
    let (near, far) = (0.1, 20.0);
    let ortho = [
        0.5,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0 / 1.5,
        0.0,
        0.0,
        0.0,
        0.0,
        -2.0 / (far - near),
        0.0,
        0.0,
        0.0,
        -(far + near) / (far - near),
        1.0,
    ];
    let orthographic = Camera::new(framed.view, Mat4::from_cols_array(&ortho)).unwrap();
    let lts = framed.for_workbench(crate::preview::Workbench::Blender4_2);
    let squashed = Mat4::from_scale_rotation_translation(
        Vec3::new(1.6, 0.5, 0.9),
        Quat::from_rotation_z(0.6),
        Vec3::new(0.5, 0.2, 0.3),
    );
    let settings = |samples, flip, background| Settings { width: 240, height: 180, background, flip, samples };
    let scenes: Vec<(&str, Vec<Object>, &MatcapImage, &Camera, Settings)> = vec![
        (
            "sphere, perspective",
            vec![Object { mesh: &sphere, matrix: Mat4::IDENTITY, base_color: [1.0; 3] }],
            &two_pass,
            &framed,
            settings(1, false, [0.05, 0.05, 0.05, 1.0]),
        ),
        (
            "sphere, 3×3 samples, flip, transparent",
            vec![Object { mesh: &sphere, matrix: Mat4::IDENTITY, base_color: [0.8, 0.6, 0.4] }],
            &two_pass,
            &framed,
            settings(3, true, [0.0; 4]),
        ),
        (
            "two objects, orthographic, squashed",
            vec![
                Object {
                    mesh: &sphere,
                    matrix: Mat4::from_translation(Vec3::new(-0.6, 0.0, 0.0)),
                    base_color: [1.0; 3],
                },
                Object { mesh: &cube_ish, matrix: squashed, base_color: [0.3, 0.9, 0.5] },
            ],
            &two_pass,
            &orthographic,
            settings(2, false, [0.2, 0.3, 0.4, 1.0]),
        ),
        (
            "sphere, perspective, as Blender 4.2",
            vec![Object { mesh: &sphere, matrix: Mat4::IDENTITY, base_color: [1.0; 3] }],
            &two_pass,
            &lts,
            settings(1, false, [0.05, 0.05, 0.05, 1.0]),
        ),
        (
            "open sphere, back faces, one pass",
            vec![Object { mesh: &open, matrix: Mat4::IDENTITY, base_color: [1.0; 3] }],
            &one_pass,
            &framed,
            settings(2, false, [0.0, 0.0, 0.0, 1.0]),
        ),
    ];
    for (name, objects, matcap, camera, settings) in scenes {
        let on_gpu = super::preview::render(&gpu, &gpu.preview, &objects, matcap, camera, &settings, &Job::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let on_cpu = render(&objects, matcap, camera, &settings).unwrap();
        assert!(on_gpu.rgba.iter().all(|v| v.is_finite()), "{name}: no NaN or Inf");
        let drawn = on_cpu.rgba.chunks_exact(4).filter(|p| **p != settings.background).count();
        assert!(drawn * 10 > on_cpu.rgba.len() / 4, "{name}: the meshes cover a tenth of the picture at least");
        let share = share_within_one_code(&on_gpu, &on_cpu);
        eprintln!("{name}: {:.3} % of pixels within 1/255 of the CPU", share * 100.0);
        assert!(share >= 0.995, "{name}: {:.3} % within 1/255", share * 100.0);
    }
}

/// Exports: up to `GPU_EXPORT_MAX_SIZE` baked whole on the GPU and written as `save` writes
/// that bake; an existing file refused before anything is baked; larger ones streamed from
/// the CPU, saying so.
#[test]
fn exports_bake_on_the_gpu_up_to_their_size_limit() {
    use crate::backend::{bake_to_file_on, GPU_EXPORT_MAX_SIZE};
    use crate::files::{save, Format};
    let Some(gpu) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let recipe = Recipe { size: 48, samples: Samples::Fixed(3), ..recipes::three_lights() };
    let exported = dir.path().join("gpu.exr");
    let made_by =
        bake_to_file_on(&valid(&recipe), None, &exported, Format::BlenderExr, false, Backend::Gpu, &Job::default())
            .unwrap();
    assert_eq!(made_by, MadeBy::Gpu(gpu.adapter.clone()));
    let (matcap, _) = bake_on(&valid(&recipe), None, Backend::Gpu, &Job::default()).unwrap();
    let saved = dir.path().join("saved.exr");
    save(matcap.passes(), &saved, Format::BlenderExr, false).unwrap();
    assert_eq!(std::fs::read(&exported).unwrap(), std::fs::read(&saved).unwrap());
    let again =
        bake_to_file_on(&valid(&recipe), None, &exported, Format::BlenderExr, false, Backend::Gpu, &Job::default());
    assert!(matches!(again, Err(crate::Error::Exists { .. })), "{again:?}");
    let large =
        Recipe { size: GPU_EXPORT_MAX_SIZE + 1, samples: Samples::Fixed(1), lights: vec![], ..Recipe::default() };
    let made_by = bake_to_file_on(
        &valid(&large),
        None,
        &dir.path().join("large.png"),
        Format::Png8,
        false,
        Backend::Gpu,
        &Job::default(),
    )
    .unwrap();
    assert_eq!(
        made_by,
        MadeBy::Cpu { reason: Some(format!("exports over {GPU_EXPORT_MAX_SIZE}² stream from the CPU")) }
    );
}

#[test]
fn an_environment_is_baked_on_the_cpu() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("sky.exr");
    recipes::write_exr(&image, 8, 4, &[[1.0; 3]; 32]);
    let recipe = Recipe { size: 16, environment: Some(crate::recipe::Environment::image(&image)), ..Recipe::default() };
    let job = Job::default();
    let e = bake_on(&valid(&recipe), None, crate::Backend::Gpu, &job).unwrap_err().to_string();
    // "backend: <the adapter>: ...".
    assert!(
        e.starts_with("backend: ")
            && e.ends_with(": an environment is baked on the CPU: the GPU kernel has no lobe maps"),
        "{e}"
    );
    let (matcap, made_by) = bake_on(&valid(&recipe), None, crate::Backend::Auto, &job).unwrap();
    assert!(matches!(made_by, MadeBy::Cpu { .. }), "{made_by}");
    assert_eq!(matcap, crate::bake(&recipe).unwrap());
}

/// `work` on a thread of its own as `job`'s work: waits until some progress is reported (and
/// says so), cancels, and returns what the work returned and how long after the cancel; None
/// where a hardware GPU finished the work before it could be cancelled.
fn cancelled_midway<T: Send>(
    gpu: &Gpu,
    job: &Job,
    work: impl FnOnce() -> crate::Result<T> + Send,
) -> Option<(crate::Result<T>, std::time::Duration)> {
    use std::time::{Duration, Instant};
    std::thread::scope(|scope| {
        let running = scope.spawn(work);
        let started = Instant::now();
        while job.progress() == 0.0 && !running.is_finished() && started.elapsed() < Duration::from_secs(60) {
            std::thread::yield_now();
        }
        let progress = job.progress();
        if running.is_finished() && gpu.adapter.is_hardware() {
            eprintln!("{} finished in {:?}, before it could be cancelled", gpu.adapter.name, started.elapsed());
            return None;
        }
        assert!(progress > 0.0 && progress < 0.5, "progress is reported as the work goes: {progress}");
        eprintln!("progress {:.3} after {:?}", progress, started.elapsed());
        job.cancel();
        let cancelled_at = Instant::now();
        let done = running.join().unwrap();
        Some((done, cancelled_at.elapsed()))
    })
}

/// A GPU bake reports its progress a band at a time and stops within a band once cancelled:
/// 2048² at 16×16 takes many seconds on a software adapter, its first band milliseconds.
#[test]
fn a_gpu_bake_reports_progress_and_stops_when_cancelled() {
    let Some(gpu) = gpu() else { return };
    let recipe = Recipe { size: 2048, samples: Samples::Fixed(16), ..recipes::three_lights() };
    let job = Job::default();
    let Some((done, waited)) = cancelled_midway(&gpu, &job, || bake_on(&valid(&recipe), None, Backend::Gpu, &job))
    else {
        return;
    };
    eprintln!("the cancel took {waited:?}");
    assert!(matches!(done, Err(crate::Error::Cancelled)), "{:?}", done.map(|(_, made_by)| made_by));
    // A generous safety net (other tests share the device and the cores): the whole bake
    // takes many seconds more.
    assert!(waited < std::time::Duration::from_secs(5), "the cancel took {waited:?}");
}

/// `count` copies of one triangle covering the whole screen of `full_screen_camera`.
fn coincident_full_screen_triangles(count: usize) -> crate::preview::Mesh {
    let p = vec![[-3.0, -3.0, 0.0], [6.0, -3.0, 0.0], [-3.0, 6.0, 0.0]];
    crate::preview::Mesh::new("overdraw", p, None, vec![[0, 1, 2]; count]).unwrap()
}

/// An orthographic camera looking down −z at ±1 of the plane z = 0.
fn full_screen_camera() -> crate::preview::Camera {
    let view = glam::Mat4::from_translation(glam::Vec3::new(0.0, 0.0, -10.0));
    let projection = glam::camera::rh::proj::opengl::orthographic(-1.0, 1.0, -1.0, 1.0, 0.1, 100.0);
    crate::preview::Camera::new(view, projection).unwrap()
}

/// A GPU preview reports its progress as it draws and stops within a submission once
/// cancelled, however many triangles overlap: 6,000 full-screen faces at 1024² (6.3 billion
/// samples, within the drawing bound) are seconds on a software adapter.
#[test]
fn a_gpu_preview_reports_progress_and_stops_when_cancelled() {
    use crate::preview::{MatcapImage, Object, Settings};
    let Some(gpu) = gpu() else { return };
    let mesh = coincident_full_screen_triangles(6_000);
    let objects = [Object { mesh: &mesh, matrix: glam::Mat4::IDENTITY, base_color: [1.0; 3] }];
    let matcap = MatcapImage::of_passes(4, &[0.5; 48], &[0.0; 48]);
    let settings = Settings { width: 1024, height: 1024, background: [0.0; 4], flip: false, samples: 1 };
    let job = Job::default();
    let render = || crate::render_on(&objects, &matcap, &full_screen_camera(), &settings, Backend::Gpu, &job);
    let Some((done, waited)) = cancelled_midway(&gpu, &job, render) else { return };
    eprintln!("the cancel took {waited:?}");
    assert!(matches!(done, Err(crate::Error::Cancelled)), "{:?}", done.map(|(_, made_by)| made_by));
    assert!(waited < std::time::Duration::from_secs(5), "the cancel took {waited:?}");
}

/// The drawing bound holds on every backend, in the same words: 9,000 full-screen faces at
/// 1024² (9.4 billion samples) are refused before the GPU draws any.
#[test]
fn a_gpu_preview_past_the_drawing_bound_is_refused_as_the_cpu_refuses_it() {
    use crate::preview::{MatcapImage, Object, Settings};
    let Some(_) = gpu() else { return };
    let mesh = coincident_full_screen_triangles(9_000);
    let objects = [Object { mesh: &mesh, matrix: glam::Mat4::IDENTITY, base_color: [1.0; 3] }];
    let matcap = MatcapImage::of_passes(4, &[0.5; 48], &[0.0; 48]);
    let settings = Settings { width: 1024, height: 1024, background: [0.0; 4], flip: false, samples: 1 };
    let camera = full_screen_camera();
    let cpu = crate::preview::render(&objects, &matcap, &camera, &settings).unwrap_err().to_string();
    assert!(cpu.starts_with("meshes: cover 9.4 billion samples in all"), "{cpu}");
    for backend in [Backend::Gpu, Backend::Auto] {
        let job = Job::default();
        let e = crate::render_on(&objects, &matcap, &camera, &settings, backend, &job).unwrap_err();
        assert!(matches!(e, crate::Error::Invalid { .. }), "{backend:?}: {e}");
        assert_eq!(e.to_string(), cpu, "{backend:?}");
        assert_eq!(job.progress(), 0.0, "{backend:?}: nothing drawn");
    }
}

/// A preview whose picture of samples is over the device's largest buffer is drawn and read
/// back in bands of rows, and matches its CPU twin. On lavapipe the picture's buffer is over
/// its limit from 16384² samples (a 16384² preview, or 8192² at 2×2: 4 GiB), which failed
/// ("Tried to wait using a submission index … that has not been returned"): here a device
/// whose buffers hold 1 MiB, and a 300×200 preview at 3×3 samples (8.6 MB of samples).
#[test]
fn a_preview_over_the_buffer_limit_is_drawn_in_bands_of_rows() {
    use crate::preview::{render, Camera, MatcapImage, Object, Settings};
    let Some(gpu) = gpu() else { return };
    eprintln!(
        "{}: buffers of at most {} bytes, textures of {} a side",
        gpu.adapter.name, gpu.limits.max_buffer_size, gpu.limits.max_texture_dimension_2d
    );
    let narrowed = |limits| wgpu::Limits { max_buffer_size: 1 << 20, ..limits };
    let small = shared::open_within(AdapterChoice::Any, narrowed).unwrap().expect("an adapter");
    let baked = bake_with_texture(&Recipe { size: 64, ..recipes::three_lights() }, None);
    let matcap = MatcapImage::of_bake(&baked);
    let sphere = crate::reference::uv_sphere(24, 1.0, [0.0; 3]);
    let objects = [Object { mesh: &sphere, matrix: glam::Mat4::IDENTITY, base_color: [1.0; 3] }];
    let camera = Camera::frame(&sphere, 300, 200, glam::Vec3::new(0.3, -1.0, 0.4)).unwrap();
    for samples in [1, 3] {
        let settings = Settings { width: 300, height: 200, background: [0.05, 0.05, 0.05, 1.0], flip: false, samples };
        let on_gpu =
            super::preview::render(&small, &small.preview, &objects, &matcap, &camera, &settings, &Job::default())
                .unwrap_or_else(|e| panic!("{samples}×{samples}: {e}"));
        let on_cpu = render(&objects, &matcap, &camera, &settings).unwrap();
        let share = share_within_one_code(&on_gpu, &on_cpu);
        eprintln!("{samples}×{samples} in bands: {:.3} % of pixels within 1/255 of the CPU", share * 100.0);
        assert!(share >= 0.995, "{samples}×{samples}: {:.3} % within 1/255", share * 100.0);
    }
}

/// Bakes on many threads at once over the one shared device all read back their own results:
/// one thread's poll may run another's mapping callback, and the other still gets its result.
#[test]
fn bakes_on_many_threads_share_the_device_and_each_reads_back_its_own() {
    let Some(gpu) = gpu() else { return };
    let recipes: Vec<Recipe> =
        (0..16).map(|i| Recipe { size: 16 + i, samples: Samples::Fixed(1), ..recipes::three_lights() }).collect();
    let alone: Vec<Matcap> = recipes.iter().map(|r| the_gpu_bake(&gpu, r, None)).collect();
    std::thread::scope(|scope| {
        for (recipe, alone) in recipes.iter().zip(&alone) {
            let gpu = &gpu;
            scope.spawn(move || {
                for _ in 0..400 {
                    assert_eq!(&the_gpu_bake(gpu, recipe, None), alone, "{}²", recipe.size);
                }
            });
        }
    });
}

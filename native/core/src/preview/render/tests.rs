//! The renderer on small scenes: what each stage draws, and what it refuses before drawing.

use super::raster::{screen_box, Bins, Cost};
use super::shade::through_normal_buffer;
use super::*;
use crate::geometry::BLENDER_MATCAP_SCALE;
use crate::limits::{MAX_BINNED_TRIANGLES, MAX_DRAWN_SAMPLES};
use crate::preview::matcap::Pass;
use crate::preview::Workbench;
use glam::{Vec2, Vec3};

/// A matcap whose diffuse is its own texture coordinate (R = u, G = v at texel centres), so
/// a render shows which uv each pixel looked up; no specular pass.
fn uv_matcap(size: usize) -> MatcapImage {
    let texels = (0..size * size)
        .map(|i| {
            let (x, y) = (i % size, i / size);
            [(x as f32 + 0.5) / size as f32, 1.0 - (y as f32 + 0.5) / size as f32, 0.0]
        })
        .collect();
    MatcapImage { diffuse: Pass { width: size, height: size, texels }, specular: None }
}

/// A square in the plane z = `z`, facing +z, ±`half` wide.
fn square(half: f32, z: f32) -> Mesh {
    let p = vec![[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]];
    Mesh::new("square", p, None, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
}

fn orthographic(half: f32) -> Camera {
    // Looking down −z from z = 10 at the origin, ±half visible.
    let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -10.0));
    let projection = glam::camera::rh::proj::opengl::orthographic(-half, half, -half, half, 0.1, 100.0);
    Camera::new(view, projection).unwrap()
}

fn settings(size: usize) -> Settings {
    Settings { width: size, height: size, background: [0.1, 0.2, 0.3, 1.0], flip: false, samples: 1 }
}

fn object(mesh: &Mesh) -> Object<'_> {
    Object { mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] }
}

fn pixel(image: &Image, x: usize, y: usize) -> [f32; 4] {
    let at = (y * image.width + x) * 4;
    image.rgba[at..at + 4].try_into().unwrap()
}

#[test]
fn an_orthographic_sphere_looks_up_its_normal() {
    // The sphere fills the image's inscribed disk; each pixel's uv is 0.496·N.xy + 0.5
    // for the sphere's normal at that pixel (a fine mesh: within its facets' error).
    let mesh = Mesh::uv_sphere(96, 192);
    let size = 64;
    let image = render(&[object(&mesh)], &uv_matcap(512), &orthographic(1.0), &settings(size)).unwrap();
    let mut covered = 0;
    for y in 0..size {
        for x in 0..size {
            let m = Vec2::new((x as f32 + 0.5) / size as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / size as f32 * 2.0);
            let p = pixel(&image, x, y);
            if m.length() > 0.98 {
                continue;
            }
            covered += 1;
            assert_eq!(p[3], 1.0);
            let expected = m * BLENDER_MATCAP_SCALE as f32 + Vec2::splat(0.5);
            assert!((Vec2::new(p[0], p[1]) - expected).length() < 2e-3, "({x}, {y}): {p:?} vs {expected}");
        }
    }
    assert!(covered > 3000);
    assert_eq!(pixel(&image, 0, 0), [0.1, 0.2, 0.3, 1.0], "the corner is background");
}

#[test]
fn perspective_looks_up_through_the_incident_vector() {
    // A square facing the camera: N = +z everywhere, so m = (−I.x, −I.y) (docs/preview.md#what-it-draws).
    let mesh = square(1.0, 0.0);
    let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -2.0));
    let projection = glam::camera::rh::proj::opengl::perspective(1.2, 1.0, 0.1, 10.0);
    let size = 32;
    let inverse = (projection * view).inverse();
    // Blender 4.2 takes the ray's depth as −(P₂₂ + P₂₃) = (f + n + 2fn)/(f − n) where 1 is right.
    let (n, f) = (0.1, 10.0);
    for (workbench, depth) in [(Workbench::Blender5, 1.0), (Workbench::Blender4_2, (f + n + 2.0 * f * n) / (f - n))] {
        let camera = Camera::new(view, projection).unwrap().for_workbench(workbench);
        let image = render(&[object(&mesh)], &uv_matcap(1024), &camera, &settings(size)).unwrap();
        for (x, y) in [(16, 16), (6, 8), (25, 20), (10, 24)] {
            // The pixel centre's ray to the plane z = 0, and I from there back to the eye.
            let ndc = Vec2::new((x as f32 + 0.5) / 16.0 - 1.0, 1.0 - (y as f32 + 0.5) / 16.0);
            let near = inverse.project_point3(ndc.extend(-1.0));
            let far = inverse.project_point3(ndc.extend(1.0));
            let hit = near + (far - near) * (-near.z / (far.z - near.z));
            let to_eye = Vec3::new(0.0, 0.0, 2.0) - hit;
            let i = (to_eye * Vec3::new(1.0, 1.0, depth)).normalize();
            let expected = Vec2::new(-i.x, -i.y) * BLENDER_MATCAP_SCALE as f32 + Vec2::splat(0.5);
            let p = pixel(&image, x, y);
            assert!(
                (Vec2::new(p[0], p[1]) - expected).length() < 1e-3,
                "{workbench:?} ({x}, {y}): {p:?} vs {expected}"
            );
        }
    }
}

#[test]
fn the_normal_buffer_moves_lookups_by_under_half_a_texel_and_keeps_a_facing_normal() {
    assert_eq!(through_normal_buffer(Vec3::Z, false), Vec3::Z, "faces the viewer: stored exactly");
    // Truncating the sphere map's half floats moves a normal by under a half-float step of
    // the map (4·2⁻¹¹: half a texel of a 512² matcap at most), on the whole lowering both
    // components of a front face's (its lookup moves towards −u and −v), a back face's the
    // other way.
    let step = 4.0 / 2048.0;
    let (mut front, mut back, mut count) = (Vec3::ZERO, Vec3::ZERO, 0.0);
    for i in 0..=40 {
        for j in 0..=40 {
            let (x, y) = (i as f32 / 20.0 - 1.0, j as f32 / 20.0 - 1.0);
            if x * x + y * y >= 0.999 {
                continue;
            }
            let n = Vec3::new(x, y, (1.0 - x * x - y * y).sqrt());
            for (normal, back_facing, sum) in [(n, false, &mut front), (-n, true, &mut back)] {
                let stored = through_normal_buffer(normal, back_facing);
                let moved = stored - normal;
                assert!(moved.x.abs().max(moved.y.abs()) < step, "{normal} (back: {back_facing}) moved {moved}");
                assert!((stored.length() - 1.0).abs() < 1e-5, "the sphere map decodes unit normals: {stored}");
                *sum += moved;
            }
            count += 1.0;
        }
    }
    let (front, back) = (front / count, back / count);
    assert!(front.x < -step / 8.0 && front.y < -step / 8.0, "{front}");
    assert!(back.x > step / 8.0 && back.y > step / 8.0, "{back}");
    // A zero normal (a degenerate corner) and one facing straight away stay finite.
    for (normal, back) in [(Vec3::ZERO, false), (Vec3::NEG_Z, false), (Vec3::Z, true)] {
        assert!(through_normal_buffer(normal, back).is_finite(), "{normal}");
    }
}

#[test]
fn the_nearer_surface_wins_whatever_the_order() {
    let (near, far) = (square(1.0, 1.0), square(1.0, -1.0));
    let red = Object { base_color: [1.0, 0.0, 0.0], ..object(&near) };
    let green = Object { base_color: [0.0, 1.0, 0.0], ..object(&far) };
    let white = MatcapImage { diffuse: Pass { width: 1, height: 1, texels: vec![[1.0; 3]] }, specular: None };
    for objects in [[red, green], [green, red]] {
        let image = render(&objects, &white, &orthographic(2.0), &settings(8)).unwrap();
        assert_eq!(pixel(&image, 4, 4), [1.0, 0.0, 0.0, 1.0]);
    }
}

#[test]
fn a_back_face_is_shaded_with_its_own_normal() {
    // A square tilted to face up and towards us, N = (0, sin 30°, cos 30°): m = (0, ½). Turned
    // half a turn about y it tilts down and away, its winding now clockwise on screen:
    // N = (0, −½, −cos 30°), m = (0, −½), as Workbench shows it.
    let mesh = square(1.0, 0.0);
    let front = Object { matrix: Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_6), ..object(&mesh) };
    let back = Object {
        matrix: Mat4::from_rotation_y(std::f32::consts::PI) * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_6),
        ..object(&mesh)
    };
    let half = 0.5 * BLENDER_MATCAP_SCALE as f32;
    for (o, v) in [(front, 0.5 + half), (back, 0.5 - half)] {
        let p = pixel(&render(&[o], &uv_matcap(1024), &orthographic(2.0), &settings(8)).unwrap(), 4, 4);
        assert!((p[0] - 0.5).abs() < 1e-3 && (p[1] - v).abs() < 1e-3, "{p:?}");
    }
}

#[test]
fn specular_is_added_untinted_and_diffuse_takes_the_base_colour_and_flip_mirrors() {
    let mesh = Mesh::uv_sphere(32, 64);
    let mut matcap = uv_matcap(64);
    matcap.specular = Some(Pass { width: 1, height: 1, texels: vec![[0.0, 0.0, 0.25]] });
    let tinted = Object { base_color: [0.5, 2.0, 1.0], ..object(&mesh) };
    let plain = render(&[object(&mesh)], &matcap, &orthographic(1.0), &settings(32)).unwrap();
    let lit = render(&[tinted], &matcap, &orthographic(1.0), &settings(32)).unwrap();
    let flipped =
        render(&[object(&mesh)], &matcap, &orthographic(1.0), &Settings { flip: true, ..settings(32) }).unwrap();
    let (a, b) = (pixel(&plain, 8, 12), pixel(&lit, 8, 12));
    assert_eq!([b[0], b[1], b[2]], [a[0] * 0.5, a[1] * 2.0, 0.25]);
    // Flip mirrors the lookup: the left pixel's u is the right one's 1 − u.
    let (left, right) = (pixel(&flipped, 8, 12), pixel(&plain, 23, 12));
    assert!((left[0] - right[0]).abs() < 2e-3 && (left[1] - right[1]).abs() < 2e-3, "{left:?} {right:?}");
}

#[test]
fn supersampling_averages_coverage_and_a_transparent_background_keeps_its_colour() {
    // The square's edge on the middle of pixel column 4 of 8: half covered.
    let mesh = Mesh::new(
        "half",
        vec![[0.0, -2.0, 0.0], [2.0, -2.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]],
        None,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let s = Settings { background: [0.2, 0.2, 0.2, 0.0], samples: 4, ..settings(8) };
    let white = MatcapImage { diffuse: Pass { width: 1, height: 1, texels: vec![[1.0; 3]] }, specular: None };
    let camera = orthographic(2.0);
    let image = render(&[object(&mesh)], &white, &camera, &s).unwrap();
    assert_eq!(pixel(&image, 1, 4), [0.2, 0.2, 0.2, 0.0], "background");
    assert_eq!(pixel(&image, 6, 4), [1.0, 1.0, 1.0, 1.0], "inside");
    let shifted = Object { matrix: Mat4::from_translation(Vec3::new(-0.25, 0.0, 0.0)), ..object(&mesh) };
    let image = render(&[shifted], &white, &camera, &s).unwrap();
    // Pixel 3 spans x in [−0.5, 0]; the edge at −0.25 covers half of it.
    assert_eq!(pixel(&image, 3, 4), [1.0, 1.0, 1.0, 0.5]);
}

#[test]
fn shared_edges_draw_each_sample_once_and_the_image_is_the_same_on_any_thread_count() {
    // A fine sphere: every sample inside its silhouette lies in some triangle, so none is
    // left as background (opaque, and blue 0 where the background has 0.3).
    let mesh = Mesh::uv_sphere(40, 80);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let render_it = || render(&[object(&mesh)], &uv_matcap(128), &orthographic(1.1), &settings(97)).unwrap();
    let single = one.install(render_it);
    assert_eq!(single, render_it());
    // No holes inside the silhouette.
    let inside = (0..97 * 97).filter(|p| {
        let (x, y) = (p % 97, p / 97);
        let m = Vec2::new((x as f32 + 0.5) / 97.0 * 2.2 - 1.1, 1.1 - (y as f32 + 0.5) / 97.0 * 2.2);
        m.length() < 0.95
    });
    assert!(inside.clone().count() > 5000);
    assert!(inside.clone().all(|p| single.rgba[p * 4 + 3] == 1.0 && single.rgba[p * 4 + 2] == 0.0));
}

#[test]
fn a_triangle_through_the_near_plane_is_clipped_not_lost() {
    // A long strip from behind the camera to far in front, seen in perspective.
    let mesh = Mesh::new(
        "strip",
        vec![[-0.5, -0.5, 5.0], [0.5, -0.5, 5.0], [0.5, -0.5, -20.0], [-0.5, -0.5, -20.0]],
        None,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let projection = glam::camera::rh::proj::opengl::perspective(1.2, 1.0, 0.1, 100.0);
    let camera = Camera::new(Mat4::IDENTITY, projection).unwrap();
    let image = render(&[object(&mesh)], &uv_matcap(64), &camera, &settings(32)).unwrap();
    assert!(image.rgba.iter().all(|v| v.is_finite()));
    // The floor strip covers the image's bottom middle.
    assert_eq!(pixel(&image, 16, 30)[3], 1.0);
    assert_eq!(pixel(&image, 16, 2), [0.1, 0.2, 0.3, 1.0]);
}

/// `count` copies of one triangle reaching past every side of the `orthographic(1.0)`
/// screen: each covers the whole screen, at the same depth.
fn coincident_full_screen_triangles(count: usize) -> Mesh {
    let p = vec![[-3.0, -3.0, 0.0], [6.0, -3.0, 0.0], [-3.0, 6.0, 0.0]];
    Mesh::new("overdraw", p, None, vec![[0, 1, 2]; count]).unwrap()
}

#[test]
fn triangles_covering_more_than_the_drawing_bound_are_refused_before_any_drawing() {
    // 40,000 full-screen faces at 512²: 10.5 billion samples, many seconds of rasterising,
    // where counting them takes a millisecond.
    let mesh = coincident_full_screen_triangles(40_000);
    let job = Job::default();
    let e = render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &settings(512), &job)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "meshes: cover 10.5 billion samples in all (each triangle's box on the 512×512-sample screen, \
         summed); at most 8.6 billion can be drawn: use fewer or smaller triangles, a smaller size or fewer \
         samples"
    );
    assert_eq!(job.progress(), 0.0, "refused before any band was set out");
    // The supersampled screen counts its samples: 4,000 faces are within the bound at 1
    // sample and over it at 8×8 (4,000 · 4096² samples).
    let fewer = coincident_full_screen_triangles(4_000);
    let supersampled = Settings { samples: 8, ..settings(512) };
    let e = render(&[object(&fewer)], &uv_matcap(4), &orthographic(1.0), &supersampled).unwrap_err();
    assert!(e.to_string().starts_with("meshes: cover 67.1 billion samples in all"), "{e}");
    assert!(check_drawing(&[object(&fewer)], &orthographic(1.0), &supersampled).is_err(), "the GPU's check too");
    assert!(check_drawing(&[object(&fewer)], &orthographic(1.0), &settings(512)).is_ok());
}

#[test]
fn tall_triangles_reaching_more_band_lists_than_the_bound_are_refused_before_any_drawing() {
    // 140,000 slivers, each under a sample wide and the image's full height, on a 1×16384
    // image: each is on all 2,048 bands' lists (1.1 GB of lists) while covering only
    // 16,384 samples (2.3 billion in all, within the drawing bound).
    let p = vec![[-0.1, -3.0, 0.0], [0.1, -3.0, 0.0], [0.0, 3.0, 0.0]];
    let mesh = Mesh::new("slivers", p, None, vec![[0, 1, 2]; 140_000]).unwrap();
    let tall = Settings { width: 1, height: 16384, ..settings(1) };
    let job = Job::default();
    let e =
        render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &tall, &job).unwrap_err().to_string();
    assert_eq!(
        e,
        "meshes: reach 286.7 million bands of rows in all (each triangle's box counted once for each band \
         of 8 sample rows it meets); at most 268.4 million can be drawn: use fewer or shorter triangles, a \
         smaller size or fewer samples"
    );
    assert_eq!(job.progress(), 0.0);
    // The lists are for the CPU's bands alone: the GPU's check counts the samples.
    assert!(check_drawing(&[object(&mesh)], &orthographic(1.0), &tall).is_ok());
}

#[test]
fn a_cancel_is_honoured_within_a_band_of_many_overlapping_triangles() {
    // One band of 4096×8 samples under 262,000 full-screen faces: 8.6 billion samples,
    // just within the drawing bound, on one thread (a band is one thread's): seconds of
    // rasterising, which a cancel cuts short within milliseconds.
    let mesh = coincident_full_screen_triangles(262_000);
    let one_band = Settings { width: 4096, height: 8, ..settings(1) };
    let job = Job::default();
    let cancelled_at = std::thread::scope(|scope| {
        let rendering =
            scope.spawn(|| render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &one_band, &job));
        std::thread::sleep(std::time::Duration::from_millis(200));
        job.cancel();
        let cancelled_at = std::time::Instant::now();
        assert!(matches!(rendering.join().unwrap(), Err(Error::Cancelled)));
        cancelled_at
    });
    // A generous safety net: the whole band takes many seconds longer.
    let waited = cancelled_at.elapsed();
    assert!(waited < std::time::Duration::from_secs(2), "the cancel took {waited:?}");
}

#[test]
fn band_lists_hold_each_triangle_in_order_wherever_its_box_meets_a_band() {
    // Triangles of many heights, some off screen, binned in several runs: each band's list
    // is the triangles whose box meets its rows, in the scene's order.
    let mesh = Mesh::uv_sphere(30, 60);
    let camera = orthographic(0.8);
    let (width, height, band_rows) = (90, 77, 8);
    let (vertices, triangles) = set_up(&[object(&mesh)], &camera, width, height).unwrap();
    let bins = Bins::new(&vertices, &triangles, width, height, band_rows).unwrap();
    assert_eq!(bins.count(), 10);
    for band in 0..bins.count() {
        let rows = band * band_rows..((band + 1) * band_rows).min(height);
        let expected: Vec<u32> = (0..triangles.len() as u32)
            .filter(|&t| {
                screen_box(&vertices, &triangles[t as usize], width, height)
                    .is_some_and(|[_, _, y_lo, y_hi]| y_lo < rows.end && y_hi >= rows.start)
            })
            .collect();
        assert!(!expected.is_empty());
        assert_eq!(bins.list(band), expected, "band {band}");
    }
}

/// The largest previews docs/reliability.md's "Scale" measures (a UV sphere framed as
/// `Camera::frame` frames it, 94 % of the picture) are well within both bounds: at most a
/// third of each.
#[test]
fn the_largest_documented_previews_are_within_the_bounds() {
    let cost = |mesh: &Mesh, side: usize, samples: usize| {
        let camera = Camera::frame(mesh, side, side, Vec3::NEG_Y).unwrap();
        let grid = side * samples;
        let (vertices, triangles) = set_up(&[object(mesh)], &camera, grid, grid).unwrap();
        let cost = Cost::of(&vertices, &triangles, grid, grid, BAND_ROWS * samples);
        cost.check(grid, grid, BAND_ROWS * samples).unwrap();
        (cost.samples, cost.entries)
    };
    let (fine, sphere) = (Mesh::uv_sphere(1024, 2048), Mesh::uv_sphere(181, 362));
    for (name, mesh, side, samples) in [
        ("4,194,304 triangles at 1024²", &fine, 1024, 1),
        ("131,072 triangles at 16384²", &sphere, 16384, 1),
        ("131,072 triangles at 4096², 8×8 samples", &sphere, 4096, 8),
    ] {
        let (samples, entries) = cost(mesh, side, samples);
        eprintln!("{name}: {samples} samples, {entries} band entries");
        assert!(samples * 3 < MAX_DRAWN_SAMPLES && entries * 3 < MAX_BINNED_TRIANGLES, "{name}");
    }
}

#[test]
fn an_empty_scene_is_background_and_bad_settings_are_refused_by_name() {
    let empty = Mesh::default();
    let image = render(&[object(&empty)], &uv_matcap(4), &orthographic(1.0), &settings(5)).unwrap();
    assert!(image.rgba.chunks(4).all(|p| p == [0.1, 0.2, 0.3, 1.0]));
    let image = render(&[], &uv_matcap(4), &orthographic(1.0), &settings(5)).unwrap();
    assert_eq!(image.rgba.len(), 5 * 5 * 4);
    let err = |s: Settings| render(&[], &uv_matcap(4), &orthographic(1.0), &s).unwrap_err().to_string();
    assert!(err(Settings { width: 0, ..settings(4) }).starts_with("size[0]: must be 1 to 16384"));
    assert!(err(Settings { height: 16385, ..settings(4) }).starts_with("size[1]"));
    assert!(err(Settings { samples: 0, ..settings(4) }).starts_with("samples"));
    assert!(err(Settings { background: [f32::NAN, 0.0, 0.0, 1.0], ..settings(4) }).starts_with("background"));
    assert!(err(Settings { background: [0.0, 0.0, 0.0, 2.0], ..settings(4) }).starts_with("background"));
    let mesh = square(1.0, 0.0);
    let flat = Object { matrix: Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), ..object(&mesh) };
    let e = render(&[object(&mesh), flat], &uv_matcap(4), &orthographic(1.0), &settings(4)).unwrap_err();
    assert!(e.to_string().starts_with("meshes[1].matrix"), "{e}");
}

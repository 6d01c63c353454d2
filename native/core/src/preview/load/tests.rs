//! `load_mesh` on files the tests write: what each kind of file gives, and what each hostile
//! or damaged one is refused with.

use std::fs::File;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::*;
use crate::error::Error;
use crate::preview::mesh::MAX_ELEMENTS;

/// Standard base64 (RFC 4648) with padding, for data: URIs.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk.iter().enumerate().fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
        for k in 0..4 {
            out.push(if k <= chunk.len() { ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    out
}

/// A glTF document over one buffer, built accessor by accessor.
#[derive(Default)]
struct Doc {
    bin: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
}

impl Doc {
    /// A buffer view of `bytes`, four-aligned in the buffer.
    fn view(&mut self, bytes: &[u8]) -> usize {
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        self.views.push(format!(r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#, self.bin.len(), bytes.len()));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    /// An accessor of its own view of `bytes`; `extra` adds JSON members.
    fn accessor(&mut self, bytes: &[u8], component: u32, kind: &str, count: usize, extra: &str) -> usize {
        let view = self.view(bytes);
        self.accessors.push(format!(
            r#"{{"bufferView":{view},"componentType":{component},"type":"{kind}","count":{count}{extra}}}"#
        ));
        self.accessors.len() - 1
    }

    /// A VEC3 float accessor, with the min and max a POSITION needs.
    fn vec3(&mut self, values: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = values.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let (lo, hi) = values.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), v| {
            (std::array::from_fn(|k| lo[k].min(v[k])), std::array::from_fn(|k| hi[k].max(v[k])))
        });
        self.accessor(&bytes, 5126, "VEC3", values.len(), &format!(r#","min":{lo:?},"max":{hi:?}"#))
    }

    fn u16s(&mut self, values: &[u16]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, 5123, "SCALAR", values.len(), "")
    }

    /// The document with scene 0 drawing node 0; `meshes` and `nodes` are JSON arrays;
    /// the buffer is at `uri`, or a GLB's binary chunk when None.
    fn json(&self, uri: Option<&str>, meshes: &str, nodes: &str) -> String {
        let uri = uri.map(|u| format!(r#""uri":"{u}","#)).unwrap_or_default();
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":{nodes},"meshes":{meshes},"buffers":[{{{uri}"byteLength":{}}}],"bufferViews":[{}],"accessors":[{}]}}"#,
            self.bin.len(),
            self.views.join(","),
            self.accessors.join(",")
        )
    }

    /// A sparse accessor's member: `targets` (u8 indices) take `values` (the accessor's
    /// elements' bytes), each in a view of its own.
    fn sparse(&mut self, targets: &[u8], values: &[u8]) -> String {
        let (count, targets, values) = (targets.len(), self.view(targets), self.view(values));
        format!(
            r#","sparse":{{"count":{count},"indices":{{"bufferView":{targets},"componentType":5121}},"values":{{"bufferView":{values}}}}}"#
        )
    }

    fn data_uri(&self) -> String {
        format!("data:application/octet-stream;base64,{}", base64(&self.bin))
    }
}

/// A GLB file: 12-byte header, the JSON chunk padded with spaces, the BIN chunk with zeros.
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut bin = bin.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let length = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((length as u32).to_le_bytes());
    for (kind, data) in [(b"JSON", &json), (b"BIN\0", &bin)] {
        out.extend((data.len() as u32).to_le_bytes());
        out.extend(kind);
        out.extend(data);
    }
    out
}

fn write(dir: &tempfile::TempDir, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn assert_near(got: &[[f32; 3]], want: &[[f32; 3]]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(Vec3::from(*g).abs_diff_eq(Vec3::from(*w), 1e-6), "{got:?} vs {want:?}");
    }
}

/// The message of the error loading `path` gives, which must be about that file.
fn error_of(path: &Path) -> String {
    match load_mesh(path) {
        Err(Error::File { path: p, message, .. }) if p == path => message,
        // A loaded mesh is not printed: a hostile file's may be millions of vertices.
        Ok(mesh) => panic!("{}: expected an error, loaded {} vertices", path.display(), mesh.positions.len()),
        Err(other) => panic!("{}: expected an error about the file, got {other:?}", path.display()),
    }
}

/// One triangle with normals (non-unit in the file) and u16 indices, under a node moved
/// by (1, 2, 3) and turned 90° about +X: the document with its buffer at the URI `uri`
/// gives (None: a GLB's BIN chunk), and the buffer.
fn turned_triangle(uri: impl FnOnce(&Doc) -> Option<String>) -> (String, Vec<u8>) {
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let n = doc.vec3(&[[0.0, 0.0, 2.0]; 3]);
    let i = doc.u16s(&[0, 1, 2]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}},"indices":{i}}}]}}]"#);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = format!(r#"[{{"mesh":0,"translation":[1,2,3],"rotation":[{s},0,0,{s}]}}]"#);
    (doc.json(uri(&doc).as_deref(), &meshes, &nodes), doc.bin)
}

/// Where `turned_triangle` lands: the turn takes (x, y, z) to (x, −z, y), the move adds
/// (1, 2, 3), and Blender's axes take (x, y, z) to (x, −z, y).
fn assert_turned_triangle(mesh: &Mesh) {
    assert_near(&mesh.positions, &[[1.0, -3.0, 2.0], [2.0, -3.0, 2.0], [1.0, -4.0, 2.0]]);
    assert_near(&mesh.normals, &[[0.0, 0.0, -1.0]; 3]);
    assert_eq!(mesh.indices, [[0, 1, 2]]);
}

#[test]
fn a_gltf_triangle_lands_in_world_space_with_blenders_axes() {
    let dir = tempfile::tempdir().unwrap();
    let (json, _) = turned_triangle(|doc| Some(doc.data_uri()));
    assert_turned_triangle(&load_mesh(&write(&dir, "triangle.gltf", json)).unwrap());
}

#[test]
fn a_glb_triangle_reads_as_the_gltf_one() {
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = turned_triangle(|_| None);
    assert_turned_triangle(&load_mesh(&write(&dir, "triangle.glb", glb(&json, &bin))).unwrap());
    // The content decides, not the name.
    assert_turned_triangle(&load_mesh(&write(&dir, "triangle.bin", glb(&json, &bin))).unwrap());
}

#[test]
fn external_buffers_are_read_beside_the_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = turned_triangle(|_| Some("my%20model.bin".into()));
    write(&dir, "my model.bin", &bin);
    assert_turned_triangle(&load_mesh(&write(&dir, "model.gltf", json)).unwrap());
}

#[test]
fn node_transforms_compose_parent_first() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}]"#);
    // The child moves by 1 along x inside a parent that doubles: world = scale · move.
    let nodes = r#"[{"children":[1],"scale":[2,2,2]},{"mesh":0,"translation":[1,0,0]}]"#;
    let json = doc.json(Some(&doc.data_uri()), &meshes, nodes);
    let mesh = load_mesh(&write(&dir, "tree.gltf", &json)).unwrap();
    assert_near(&mesh.positions, &[[2.0, 0.0, 0.0], [4.0, 0.0, 0.0], [2.0, 0.0, 2.0]]);
    // Without scenes, the nodes that are no other's child are the roots.
    let unscened = json.replace(r#""scene":0,"scenes":[{"nodes":[0]}],"#, "");
    assert_eq!(load_mesh(&write(&dir, "unscened.gltf", unscened)).unwrap(), mesh);
    // A cycle ends in an error.
    let cycle = json.replace(r#"{"mesh":0,"translation"#, r#"{"children":[0],"mesh":0,"translation"#);
    assert!(error_of(&write(&dir, "cycle.gltf", cycle)).contains("node 0 is reached twice"));
    // A matrix, column-major: the same and a move by 5 along z.
    let nodes = r#"[{"children":[1],"matrix":[2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,5,1]},{"mesh":0,"translation":[1,0,0]}]"#;
    let mesh = load_mesh(&write(&dir, "matrix.gltf", doc.json(Some(&doc.data_uri()), &meshes, nodes))).unwrap();
    assert_near(&mesh.positions, &[[2.0, -5.0, 0.0], [4.0, -5.0, 0.0], [2.0, -5.0, 2.0]]);
}

#[test]
fn a_mirroring_node_keeps_the_faces_fronts() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}]"#);
    let nodes = r#"[{"mesh":0,"scale":[-1,1,1]}]"#;
    let mesh = load_mesh(&write(&dir, "mirror.gltf", doc.json(Some(&doc.data_uri()), &meshes, nodes))).unwrap();
    // Mirrored in x, the triangle still faces glTF's +z (Blender's −y), and its winding is
    // turned so that it is counter-clockwise seen from there.
    assert_near(&mesh.normals, &[[0.0, -1.0, 0.0]; 3]);
    assert_eq!(mesh.indices, [[0, 2, 1]]);
    let [a, b, c] = mesh.indices[0].map(|i| Vec3::from(mesh.positions[i as usize]));
    assert!((b - a).cross(c - a).normalize().abs_diff_eq(Vec3::NEG_Y, 1e-6));
}

#[test]
fn primitives_without_normals_or_indices_are_completed_and_merged() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = Doc::default();
    // Vertex 0 is in a small triangle facing +z and a large one facing +y (area 4.5).
    let a = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -3.0], [3.0, 0.0, 0.0]]);
    let a_indices = doc.u16s(&[0, 1, 2, 0, 4, 3]);
    let b = doc.vec3(&[[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    let b_normals = doc.vec3(&[[0.0, 0.0, 1.0]; 3]);
    let meshes = format!(
        r#"[{{"primitives":[
            {{"attributes":{{"POSITION":{a}}},"indices":{a_indices}}},
            {{"attributes":{{"POSITION":{b},"NORMAL":{b_normals}}}}},
            {{"attributes":{{"POSITION":{b}}},"mode":0}}]}}]"#
    );
    let mesh =
        load_mesh(&write(&dir, "parts.gltf", doc.json(Some(&doc.data_uri()), &meshes, r#"[{"mesh":0}]"#))).unwrap();
    assert_eq!(mesh.positions.len(), 8, "the points primitive is skipped");
    assert_eq!(mesh.indices, [[0, 1, 2], [0, 4, 3], [5, 6, 7]], "the non-indexed one follows, offset");
    // Area-weighted 1:9 towards glTF's +y, in Blender's axes.
    let weighted = Vec3::new(0.0, -1.0, 9.0).normalize().to_array();
    assert_near(&mesh.normals[..1], &[weighted]);
    assert_near(&mesh.normals[1..3], &[[0.0, -1.0, 0.0]; 2]);
    assert_near(&mesh.normals[5..], &[[0.0, -1.0, 0.0]; 3]);
}

#[test]
fn indices_of_every_width_read_alike() {
    let dir = tempfile::tempdir().unwrap();
    let widths: [(u32, Vec<u8>); 3] = [
        (5121, vec![2, 0, 1]),
        (5123, [2u16, 0, 1].iter().flat_map(|i| i.to_le_bytes()).collect()),
        (5125, [2u32, 0, 1].iter().flat_map(|i| i.to_le_bytes()).collect()),
    ];
    for (component, bytes) in widths {
        let mut doc = Doc::default();
        let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let i = doc.accessor(&bytes, component, "SCALAR", 3, "");
        let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}]"#);
        let json = doc.json(Some(&doc.data_uri()), &meshes, r#"[{"mesh":0}]"#);
        let mesh = load_mesh(&write(&dir, "widths.gltf", json)).unwrap();
        assert_eq!(mesh.indices, [[2, 0, 1]], "component type {component}");
    }
}

#[test]
fn a_sparse_accessor_overrides_its_zeros() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<u8> = [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    let meshes = r#"[{"primitives":[{"attributes":{"POSITION":0}}]}]"#;
    let sparse_over = |targets: &[u8]| {
        let mut doc = Doc::default();
        let sparse = doc.sparse(targets, &values);
        doc.accessors.push(view_less(5126, "VEC3", 3, &format!(r#","min":[0,0,0],"max":[1,1,0]{sparse}"#)));
        load_mesh(&write(&dir, "sparse.gltf", doc.json(Some(&doc.data_uri()), meshes, r#"[{"mesh":0}]"#)))
    };
    assert_near(&sparse_over(&[1, 2]).unwrap().positions, &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    let Err(Error::File { message, .. }) = sparse_over(&[2, 2]) else { panic!("repeated sparse indices") };
    assert!(message.ends_with("sparse entry 1's index is not past the one before it: sparse indices must increase"));
    let Err(Error::File { message, .. }) = sparse_over(&[1, 3]) else { panic!("a sparse index past the end") };
    assert!(message.ends_with("sparse index 3 is past the last of 3 elements"));
}

#[test]
fn a_missing_external_buffer_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (json, _) = turned_triangle(|_| Some("model.bin".into()));
    let path = write(&dir, "model.gltf", json);
    let Err(Error::File { path: p, message, errno }) = load_mesh(&path) else { panic!("expected a file error") };
    assert_eq!(p, path);
    assert_eq!(message, "buffer 0 (\"model.bin\"): cannot open the glTF buffer: No such file or directory");
    assert_eq!(errno, Some(libc::ENOENT));
}

#[test]
fn damaged_gltf_and_glb_files_are_refused_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = turned_triangle(|_| None);
    let whole = glb(&json, &bin);
    for cut in 0..whole.len() {
        let path = write(&dir, "cut.glb", &whole[..cut]);
        assert!(load_mesh(&path).is_err(), "cut at {cut}");
    }
    assert!(error_of(&write(&dir, "cut.glb", &whole[..40])).starts_with("truncated"));
    let mut bad_version = whole.clone();
    bad_version[4] = 1;
    assert!(error_of(&write(&dir, "v1.glb", bad_version)).contains("version 1"));
    let (json, _) = turned_triangle(|doc| Some(doc.data_uri()));
    assert!(error_of(&write(&dir, "cut.gltf", &json[..json.len() / 2])).starts_with("not a valid glTF file"));

    // Sizes beyond the data: an accessor, a view, a buffer's declared length, a sparse
    // accessor's zeros too many to allocate.
    let mut doc = Doc::default();
    doc.vec3(&[[0.0; 3]; 3]);
    let meshes = r#"[{"primitives":[{"attributes":{"POSITION":0}}]}]"#;
    let zeros = r#"{"componentType":5126,"type":"VEC3","count":3000000000,"min":[0,0,0],"max":[0,0,0],
        "sparse":{"count":1,"indices":{"bufferView":0,"componentType":5121},"values":{"bufferView":0}}}"#;
    let cases = [
        ("count", doc.accessors[0].replace(r#""count":3"#, r#""count":999"#), doc.views[0].clone(), 36),
        ("view", doc.accessors[0].clone(), doc.views[0].replace("36", "3600"), 36),
        ("buffer", doc.accessors[0].clone(), doc.views[0].clone(), 1000),
        ("zeros", zeros.into(), doc.views[0].clone(), 36),
    ];
    for (case, accessor, view, length) in cases {
        let broken = Doc { bin: doc.bin.clone(), views: vec![view], accessors: vec![accessor] };
        let json = broken.json(Some(&broken.data_uri()), meshes, r#"[{"mesh":0}]"#);
        let json =
            json.replace(r#""byteLength":36}],"bufferViews""#, &format!(r#""byteLength":{length}}}],"bufferViews""#));
        let message = error_of(&write(&dir, &format!("{case}.gltf"), json));
        let expected = match case {
            "count" => "999 elements of 12 bytes from byte 0 run past the end of buffer view 0",
            "view" => "runs past the end of buffer 0",
            "buffer" => "buffer 0 holds 36 bytes, fewer than the 1000 its byteLength declares",
            _ => "more than",
        };
        assert!(message.contains(expected), "{case}: {message}");
    }
    // gltf-json's validation would look this accessor up past the end of the list.
    let json =
        doc.json(Some(&doc.data_uri()), r#"[{"primitives":[{"attributes":{"POSITION":7}}]}]"#, r#"[{"mesh":0}]"#);
    assert!(error_of(&write(&dir, "nowhere.gltf", json)).contains("POSITION is accessor 7, which does not exist"));
}

#[test]
fn empty_garbage_and_huge_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["empty.obj", "empty.glb", "empty.gltf"] {
        assert_eq!(error_of(&write(&dir, name, b"")), "the file is empty");
    }
    let mut state = 0x2545_f491_u32;
    let garbage: Vec<u8> = (0..4096)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as u8
        })
        .collect();
    for name in ["garbage.glb", "garbage.gltf", "garbage.obj"] {
        error_of(&write(&dir, name, &garbage));
    }
    assert_eq!(error_of(&write(&dir, "garbage.png", &garbage)), "not a glTF or OBJ file");
    let huge = dir.path().join("huge.obj");
    File::create(&huge).unwrap().set_len(MAX_FILE_BYTES + 1).unwrap();
    assert!(error_of(&huge).contains("over the 2147483648 (2 GiB)"));
    let missing = dir.path().join("missing.obj");
    let Err(Error::File { errno, .. }) = load_mesh(&missing) else { panic!("expected a file error") };
    assert_eq!(errno, Some(libc::ENOENT));
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\n";

#[test]
fn obj_quads_are_triangulated_with_their_normals_or_computed_ones() {
    let dir = tempfile::tempdir().unwrap();
    let with_normals = format!("mtllib missing.mtl\no Quad\n{QUAD}vn 0 1 0\nusemtl Nothing\nf 1//1 2//1 3//1 4//1\n");
    let mesh = load_mesh(&write(&dir, "normals.obj", with_normals)).unwrap();
    assert_eq!(mesh.indices, [[0, 1, 2], [0, 2, 3]]);
    // OBJ's +Y up is Blender's +Z: (1, 0, −1) → (1, 1, 0), the normal +Y → +Z.
    assert_eq!(mesh.positions[2], [1.0, 1.0, 0.0]);
    assert_eq!(mesh.normals, [[0.0, 0.0, 1.0]; 4]);
    // Relative indices, and no normals: computed, the same here.
    let without = format!("{QUAD}f -4 -3 -2 -1\n");
    assert_eq!(load_mesh(&write(&dir, "plain.obj", without)).unwrap(), mesh);
    // Two models merge, each with its own normals; a zero-area triangle is kept, a
    // polyline draws nothing.
    let two = format!(
        "o A\n{QUAD}vn 0 1 0\nf 1//1 2//1 3//1 4//1\no B\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 5 6 7\nf 5 5 6\nl 1 2 3\n"
    );
    let merged = load_mesh(&write(&dir, "two.obj", two)).unwrap();
    assert_eq!(merged.indices, [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 4, 5]]);
    assert_eq!(merged.positions[6], [5.0, 0.0, 1.0]);
    assert_eq!(merged.normals[4..], [[0.0, -1.0, 0.0]; 3]);
}

#[test]
fn bad_obj_files_are_refused_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("f 1 2 9\n", "line 5: face index 9 refers past the last of 4 vertices"),
        ("f -5 1 2\n", "line 5: face index -5 refers before the first of the 4 vertices defined so far"),
        (
            "vn 0 1 0\nf 1//1 2//99999999999999999 3//1\n",
            "line 6: face index 99999999999999999 refers past the last of 1 normals",
        ),
        ("f 1 2 0\n", "line 5: face index 0"),
        ("f 1 2 x\n", "line 5: \"x\" is not a face corner"),
        ("l 1 2 3 4\n", "the file holds no triangles"),
    ];
    for (tail, expected) in cases {
        let message = error_of(&write(&dir, "bad.obj", format!("{QUAD}{tail}")));
        assert!(message.starts_with(expected), "{tail:?}: {message}");
    }
}

/// What `load` gives, or a failure after 10 s: a load that blocks must fail the test, not
/// hang it (the blocked thread is left behind).
fn within_seconds<T: Send + 'static>(load: impl FnOnce() -> T + Send + 'static) -> T {
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || send.send(load()));
    receive.recv_timeout(std::time::Duration::from_secs(10)).expect("the load blocked")
}

/// An accessor of `count` elements without a buffer view; `extra` adds JSON members.
fn view_less(component: u32, kind: &str, count: usize, extra: &str) -> String {
    format!(r#"{{"componentType":{component},"type":"{kind}","count":{count}{extra}}}"#)
}

#[test]
fn view_less_accessors_imply_no_more_zeros_than_the_file_holds() {
    let dir = tempfile::tempdir().unwrap();
    // Whole triangles, within MAX_ELEMENTS: only the zeros are wrong.
    let count = MAX_ELEMENTS - 2;
    let mut doc = Doc::default();
    let sparse = doc.sparse(&[0], &[0; 12]);
    doc.accessors.push(view_less(5126, "VEC3", count, &format!(r#","min":[0,0,0],"max":[0,0,0]{sparse}"#)));
    let meshes = r#"[{"primitives":[{"attributes":{"POSITION":0}}]}]"#;
    let bomb = glb(&doc.json(None, meshes, r#"[{"mesh":0}]"#), &doc.bin);
    assert!(bomb.len() < 700, "{}", bomb.len());
    let message = error_of(&write(&dir, "sparse.glb", &bomb));
    assert_eq!(
        message,
        format!(
            "mesh 0 primitive 0: POSITION (accessor 0): {count} elements of 12 bytes without a buffer view would \
             be {} bytes of zeros; view-less accessors may imply at most {} bytes in all, what the file and \
             its buffers hold",
            count * 12,
            bomb.len()
        )
    );
    // The gltf crate refuses a view-less accessor that is not sparse.
    doc.accessors[0] = view_less(5126, "VEC3", count, r#","min":[0,0,0],"max":[0,0,0]"#);
    let zeros = glb(&doc.json(None, meshes, r#"[{"mesh":0}]"#), &doc.bin);
    let message = error_of(&write(&dir, "zeros.glb", &zeros));
    assert!(message.contains("accessors[0].bufferView: Missing data"), "{message}");
    // View-less indices of a real triangle, the first of them 2.
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let sparse = doc.sparse(&[0], &[2]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":1}}]}}]"#);
    let corners = 3 * (MAX_ELEMENTS - 1);
    doc.accessors.push(view_less(5121, "SCALAR", corners, &sparse));
    let indices = glb(&doc.json(None, &meshes, r#"[{"mesh":0}]"#), &doc.bin);
    let message = error_of(&write(&dir, "indices.glb", &indices));
    assert!(message.starts_with(&format!("mesh 0 primitive 0: indices (accessor 1): {corners} elements of 1 bytes")));
    // The same within what the file holds are read.
    doc.accessors[1] = view_less(5121, "SCALAR", 3, &sparse);
    let small = glb(&doc.json(None, &meshes, r#"[{"mesh":0}]"#), &doc.bin);
    assert_eq!(load_mesh(&write(&dir, "small.glb", small)).unwrap().indices, [[2, 0, 0]]);
}

#[test]
fn buffer_uris_that_leave_the_gltfs_folder_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = turned_triangle(|_| Some("URI".into()));
    let secret = write(&dir, "secret.bin", &bin);
    std::fs::create_dir_all(dir.path().join("models/sub")).unwrap();
    write(&dir, "models/sub/part.bin", &bin);
    let absolute = secret.to_str().unwrap();
    let file_uri = format!("file://{absolute}");
    let escaping = [
        "../secret.bin",
        "%2E%2E/secret.bin",
        "..%2Fsecret.bin",
        "sub/../../secret.bin",
        "./sub/%2e%2e/%2e%2e/secret.bin",
        absolute,
        &file_uri,
        "file:../secret.bin",
        "%2Fetc%2Fpasswd",
        "https://example.com/model.bin",
    ];
    for uri in escaping {
        let message = error_of(&write(&dir, "models/model.gltf", json.replace("URI", uri)));
        let expected = format!("buffer 0 ({uri:?}): only data: URIs and files in the glTF file's folder are read");
        assert_eq!(message, expected, "{uri}");
    }
    // Within the folder, however written.
    for uri in ["sub/part.bin", "./sub/part.bin", "sub/../sub/part.bin", "sub%2Fpart.bin"] {
        let mesh = load_mesh(&write(&dir, "models/model.gltf", json.replace("URI", uri)));
        assert_turned_triangle(&mesh.unwrap_or_else(|e| panic!("{uri}: {e}")));
    }
    // A long URI is cut in the message.
    let long = format!("{}/../../../secret.bin", "a".repeat(5000));
    let message = error_of(&write(&dir, "models/model.gltf", json.replace("URI", &long)));
    let cut = "a".repeat(40);
    assert_eq!(message, format!("buffer 0 (\"{cut}…\"): only data: URIs and files in the glTF file's folder are read"));
}

#[test]
fn bad_values_are_named_by_accessor_and_element_without_echoing_them() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[[f32; 3]], &str, &str); 4] = [
        (
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0]],
            r#"[{"mesh":0,"translation":[1,2,3]}]"#,
            "mesh 0 primitive 0: POSITION (accessor 0): element 2 is not a finite number",
        ),
        (
            &[[0.0, 0.0, 0.0], [7.588e31, 1.0, 2.0], [0.0, 1.0, 0.0]],
            r#"[{"mesh":0}]"#,
            "mesh 0 primitive 0: POSITION (accessor 0): element 1 lies beyond ±1e12 once placed in the scene",
        ),
        (
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            r#"[{"mesh":0,"scale":[1e30,1,1]}]"#,
            "mesh 0 primitive 0: POSITION (accessor 0): element 1 lies beyond ±1e12 once placed in the scene",
        ),
        (
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            r#"[{"children":[1],"scale":[3e38,1,1]},{"mesh":0,"scale":[3e38,1,1]}]"#,
            "node 1: its transform and its parents' are too large to place it",
        ),
    ];
    for (positions, nodes, expected) in cases {
        let mut doc = Doc::default();
        let p = doc.vec3(positions);
        let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}]"#);
        let message = error_of(&write(&dir, "values.gltf", doc.json(Some(&doc.data_uri()), &meshes, nodes)));
        assert_eq!(message, expected);
    }
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let n = doc.vec3(&[[0.0, 0.0, 1.0], [f32::NAN, 0.0, 1.0], [0.0, 0.0, 1.0]]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}}}}]}}]"#);
    let message = error_of(&write(&dir, "normal.gltf", doc.json(Some(&doc.data_uri()), &meshes, r#"[{"mesh":0}]"#)));
    assert_eq!(message, "mesh 0 primitive 0: NORMAL (accessor 1): element 1 is not a finite number");
    let i = doc.u16s(&[0, 1, 2, 0, 2, 40000]);
    let meshes = format!(r#"[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}]"#);
    let message = error_of(&write(&dir, "index.gltf", doc.json(Some(&doc.data_uri()), &meshes, r#"[{"mesh":0}]"#)));
    assert_eq!(message, "mesh 0 primitive 0: triangle 1 refers to vertex 40000, past the last of 3 vertices");
}

#[cfg(unix)]
#[test]
fn a_pipe_as_the_mesh_or_a_buffer_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = |name: &str| {
        let path = dir.path().join(name);
        crate::files::make_fifo(&path);
        path
    };
    // Nobody writes to them: an open() that waited would never return.
    let mesh = fifo("pipe.obj");
    let error = within_seconds(move || load_mesh(&mesh).unwrap_err().to_string());
    assert!(error.ends_with("pipe.obj: cannot open the mesh: it is a pipe (FIFO)"), "{error}");
    fifo("pipe.bin");
    let (json, _) = turned_triangle(|_| Some("pipe.bin".into()));
    let gltf = write(&dir, "piped.gltf", json);
    let message = within_seconds(move || error_of(&gltf));
    assert_eq!(message, "buffer 0 (\"pipe.bin\"): cannot open the glTF buffer: it is a pipe (FIFO)");
    // Images are never opened: the preview draws no textures.
    fifo("pipe.png");
    let (json, _) = turned_triangle(|doc| Some(doc.data_uri()));
    let json = json.replacen('{', r#"{"images":[{"uri":"pipe.png"},{"uri":"../../../../etc/passwd"}],"#, 1);
    let gltf = write(&dir, "textured.gltf", json);
    assert_turned_triangle(&within_seconds(move || load_mesh(&gltf)).unwrap());
}

#[test]
fn triangle_strips_and_fans_are_triangulated_facing_one_way() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = Doc::default();
    // A zigzag in glTF's z = 0, every triangle facing +z once the strip's winding alternates.
    let strip = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 2.0, 0.0]]);
    let fan = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    let fan_indices = doc.u16s(&[0, 1, 2, 3]);
    let meshes = format!(
        r#"[{{"primitives":[
            {{"attributes":{{"POSITION":{strip}}},"mode":5}},
            {{"attributes":{{"POSITION":{fan}}},"indices":{fan_indices},"mode":6}}]}}]"#
    );
    let json = doc.json(Some(&doc.data_uri()), &meshes, r#"[{"mesh":0}]"#);
    let mesh = load_mesh(&write(&dir, "strips.gltf", json)).unwrap();
    assert_eq!(mesh.indices, [[0, 1, 2], [1, 3, 2], [2, 3, 4], [5, 6, 7], [5, 7, 8]]);
    for t in &mesh.indices {
        let [a, b, c] = t.map(|i| Vec3::from(mesh.positions[i as usize]));
        assert!((b - a).cross(c - a).normalize().abs_diff_eq(Vec3::NEG_Y, 1e-6), "{t:?}");
    }
    assert_near(&mesh.normals, &[[0.0, -1.0, 0.0]; 9]);
}

#[test]
fn default_morph_weights_are_applied_as_blender_shows_them() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = Doc::default();
    let p = doc.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let n = doc.vec3(&[[0.0, 0.0, 1.0]; 3]);
    let moved = doc.vec3(&[[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let turned = doc.vec3(&[[0.0, 1.0, 0.0]; 3]);
    // The second target moves vertex 2 only, as a sparse accessor without a view.
    let sparse = doc.sparse(&[2], &[0.0f32, 0.0, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>());
    doc.accessors.push(view_less(5126, "VEC3", 3, &sparse));
    let lifted = doc.accessors.len() - 1;
    let short = doc.vec3(&[[0.0; 3]; 2]);
    let meshes = |second: usize| {
        format!(
            r#"[{{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}},
                "targets":[{{"POSITION":{moved},"NORMAL":{turned}}},{{"POSITION":{second}}}]}}],"weights":[0.5,0.25]}}]"#
        )
    };
    // The second instance's own weights override the mesh's.
    let nodes = r#"[{"mesh":0},{"mesh":0,"weights":[0,0]}]"#;
    let json =
        |second| doc.json(Some(&doc.data_uri()), &meshes(second), nodes).replace(r#""nodes":[0]"#, r#""nodes":[0,1]"#);
    let message = error_of(&write(&dir, "short.gltf", json(short)));
    assert_eq!(
        message,
        format!("mesh 0 primitive 0: morph target 1 POSITION (accessor {short}): has 2 elements for 3 vertices")
    );
    let mesh = load_mesh(&write(&dir, "morph.gltf", json(lifted))).unwrap();
    // glTF (0.5, 0, 0), (1, 0, 0), (0, 1, 0.5) in Blender's axes, then the unmorphed triangle.
    let want = [[0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -0.5, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    assert_near(&mesh.positions, &want);
    let turned_normal = Vec3::new(0.0, -1.0, 0.5).normalize().to_array();
    assert_near(
        &mesh.normals,
        &[turned_normal, turned_normal, turned_normal, [0.0, -1.0, 0.0], [0.0, -1.0, 0.0], [0.0, -1.0, 0.0]],
    );
}

#[test]
fn obj_values_that_cannot_be_read_are_named_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("v 1 2\nf 1 2 3\n", "line 5: a vertex needs 3 numbers (x y z)"),
        ("v 1 2 x\n", "line 5: a vertex needs 3 numbers (x y z)"),
        ("vt 0\n", "line 5: a texture coordinate needs 2 numbers (u v)"),
        ("vn 0 1\n", "line 5: a normal needs 3 numbers (x y z)"),
        ("v nan 0 0\nf 5 1 2\n", "line 5: a vertex's coordinates must be finite and within ±1e12"),
        ("v 1e30 0 0\nf 5 1 2\n", "line 5: a vertex's coordinates must be finite and within ±1e12"),
        ("v 1 1 1 1e-30\nf 5 1 2\n", "line 5: a vertex's coordinates must be finite and within ±1e12"),
        ("v 1 2 3 0\n", "line 5: a vertex's w (its 4th number) is 0"),
        ("v 1 2 3 4 5\n", "line 5: a vertex has x y z, then w or r g b, not 2 more values"),
        ("vn 0 inf 0\nf 1//1 2//1 3//1\n", "line 5: a normal's coordinates must be finite"),
    ];
    for (tail, expected) in cases {
        let message = error_of(&write(&dir, "bad.obj", format!("{QUAD}{tail}")));
        assert_eq!(message, expected, "{tail:?}");
    }
    // A w scales the vertex, r g b colours it (not drawn).
    let mesh = load_mesh(&write(&dir, "w.obj", "v 0 0 0 2\nv 2 0 0 2\nv 2 0 -2 2 \nv 0 0 0 1 0 0\nf 1 2 3 4\n"));
    assert_eq!(mesh.unwrap().positions[2], [1.0, 1.0, 0.0]);
}

#[test]
fn long_names_and_text_are_cut_in_messages() {
    let dir = tempfile::tempdir().unwrap();
    let long = "x".repeat(10_000);
    let message = error_of(&write(&dir, "corner.obj", format!("{QUAD}f 1 2 {long}\n")));
    assert!(message.starts_with("line 5: \"xxx") && message.len() < 250, "{message}");
    let (json, _) = turned_triangle(|doc| Some(doc.data_uri()));
    let named = json
        .replace(r#""meshes":[{"#, &format!(r#""meshes":[{{"name":"{long}","#))
        .replace(r#""NORMAL":1"#, r#""NORMAL":2"#);
    let message = error_of(&write(&dir, "named.gltf", named));
    assert!(
        message.starts_with("mesh 0 (\"xxx")
            && message.contains("…\") primitive 0: NORMAL (accessor 2): must be VEC3")
            && message.len() < 250,
        "{message}"
    );
    let required = json.replacen('{', &format!(r#"{{"extensionsRequired":["EXT_{long}"],"#), 1);
    let message = error_of(&write(&dir, "required.gltf", required));
    assert!(message.starts_with("it needs the glTF extension EXT_xxx") && message.len() < 250, "{message}");
    let misplaced = json.replace(r#""scene":0"#, &format!(r#""scene":"{long}""#));
    let message = error_of(&write(&dir, "misplaced.gltf", misplaced));
    assert!(
        message.starts_with("not a valid glTF file: invalid type: string \"xxx") && message.len() < 250,
        "{message}"
    );
    assert!(
        message.ends_with(&format!("at line 1 column {}", json.find(r#""scene":0"#).unwrap() + 8 + long.len() + 2)),
        "{message}"
    );
}

/// The hostile files kept as fuzz regressions (fuzz/regressions/mesh_file/, replayed by
/// tests/fuzz_replay.rs) are each refused for what makes them hostile, written as the fuzz
/// target writes them: the first byte picks the extension (fuzzing::mesh_file).
#[test]
fn the_hostile_fuzz_regressions_are_refused_for_what_they_are() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions/mesh_file");
    let outside = "only data: URIs and files in the glTF file's folder are read";
    let expected = [
        ("view_less_sparse_positions", "POSITION (accessor 0): 134217726 elements of 12 bytes without a buffer view"),
        ("view_less_sparse_indices", "indices (accessor 1): 402653181 elements of 1 bytes without a buffer view"),
        ("view_less_positions_without_sparse", "accessors[0].bufferView: Missing data"),
        ("buffer_uri_dot_dot", &format!("buffer 0 (\"../x\"): {outside}")),
        ("buffer_uri_percent_dot_dot", &format!("buffer 0 (\"%2E%2E/x\"): {outside}")),
        ("buffer_uri_absolute", &format!("buffer 0 (\"/etc/passwd\"): {outside}")),
        ("buffer_uri_file_scheme", &format!("buffer 0 (\"file:///etc/passwd\"): {outside}")),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, message) in expected {
        let data = std::fs::read(folder.join(name)).unwrap();
        assert!(data.len() < 1024, "{name} is {} bytes", data.len());
        let (pick, content) = data.split_first().unwrap();
        let extension = ["glb", "gltf", "obj"][usize::from(*pick) % 3];
        let got = error_of(&write(&dir, &format!("{name}.{extension}"), content));
        assert!(got.contains(message), "{name}: {got}");
    }
}

#[test]
fn positions_without_min_and_max_are_read_as_blender_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let (json, _) = turned_triangle(|doc| Some(doc.data_uri()));
    let bare = json.replace(r#","min":[0.0, 0.0, 0.0],"max":[1.0, 1.0, 0.0]"#, "");
    assert_ne!(bare, json);
    assert_turned_triangle(&load_mesh(&write(&dir, "bare.gltf", bare)).unwrap());
}

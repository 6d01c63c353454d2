//! glTF 2.0 (.gltf with its buffers, .glb): the triangles (lists, strips and fans) of the
//! meshes the scene instances, with their default morph weights applied, in world space.
//!
//! What a file can make us read and allocate is bounded by what it holds: buffers are only
//! data: URIs, the GLB's binary chunk or files in the .gltf's folder; every accessor range is
//! checked against the data present; and the zeros an accessor without a buffer view stands
//! for are counted against the file's bytes (`Store`).

use std::borrow::Cow;
use std::cell::Cell;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::{Mat3, Mat4, Quat, Vec3, Vec4};
use gltf::accessor::sparse::{IndexType, Sparse};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::scene::Transform;
use gltf::{Accessor, Document, Semantic};

use super::parts::{check_triangles, in_bounds, to_blender, Parts};
use super::{Content, MAX_FILE_BYTES, PARSER_MESSAGE_CHARS, QUOTE_CHARS};
use crate::error::{shortened, Error, Result};
use crate::files::open_input;
use crate::preview::mesh::{area_weighted_normals, MAX_COORDINATE, MAX_ELEMENTS};

/// Required glTF extensions that only change materials, textures or lights: the preview draws
/// none of those, so a file that requires them is still read for its triangles.
const APPEARANCE_EXTENSIONS: &[&str] =
    &["KHR_materials_", "KHR_texture_", "EXT_texture_", "MSFT_texture_", "KHR_lights_"];

/// What a buffer URI may name, told when it names anything else.
const BUFFER_SOURCES: &str = "only data: URIs and files in the glTF file's folder are read";

/// A GLB chunk: its type and its data.
type Chunk<'a> = ([u8; 4], &'a [u8]);

/// The JSON and BIN chunks of a binary glTF file (the glTF 2.0 specification, #glb-file-format-specification), every length checked
/// against the bytes present. The gltf crate's own reader subtracts the header's length
/// unchecked, so the container is taken apart here.
pub(super) fn split_glb(bytes: &[u8]) -> Content<(&[u8], Option<&[u8]>)> {
    if !bytes.starts_with(b"glTF") {
        return Err("not a binary glTF file: it does not start with \"glTF\"".into());
    }
    let word = |at: usize| bytes.get(at..at + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]));
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err("truncated: the GLB header is incomplete".into());
    };
    if version != 2 {
        return Err(format!("GLB version {version} is not supported (only 2 is)"));
    }
    let mut rest = bytes.get(12..length as usize).ok_or_else(|| {
        format!("truncated or damaged: the GLB header declares {length} bytes, the file holds {}", bytes.len())
    })?;
    let json = match next_chunk(&mut rest)? {
        Some((kind, json)) if kind == *b"JSON" => json,
        _ => return Err("the GLB's first chunk is not its JSON".into()),
    };
    let mut bin = None;
    // Chunks of other types are for extensions: the spec says to skip them.
    while let Some((kind, data)) = next_chunk(&mut rest)? {
        if kind == *b"BIN\0" && bin.is_none() {
            bin = Some(data);
        }
    }
    Ok((json, bin))
}

/// The next chunk of a GLB body, its type and data, moving `rest` past it and its padding to
/// four bytes; None at the end.
fn next_chunk<'a>(rest: &mut &'a [u8]) -> Content<Option<Chunk<'a>>> {
    if rest.is_empty() {
        return Ok(None);
    }
    let Some(&[l0, l1, l2, l3, k0, k1, k2, k3]) = rest.first_chunk::<8>() else {
        return Err("truncated: a GLB chunk header is incomplete".into());
    };
    let (length, kind) = (u32::from_le_bytes([l0, l1, l2, l3]) as usize, [k0, k1, k2, k3]);
    let data = rest.get(8..8usize.saturating_add(length)).ok_or_else(|| {
        let name = String::from_utf8_lossy(&kind).trim_end_matches('\0').to_owned();
        format!("truncated: the {name} chunk declares {length} bytes, {} remain", rest.len() - 8)
    })?;
    *rest = rest.get(8 + length.next_multiple_of(4)..).unwrap_or_default();
    Ok(Some((kind, data)))
}

/// Every triangle primitive of the meshes the scene instances, in world space. `bin` is a
/// GLB's binary chunk; `file_bytes` the size of the file `json` comes from.
pub(super) fn read_gltf(path: &Path, json: &[u8], bin: Option<&[u8]>, file_bytes: usize) -> Result<Parts> {
    let bad = |message: String| Error::file(path, message);
    let mut root: gltf::json::Root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| bad(format!("not a valid glTF file: {}", json_error(&e))))?;
    skip_appearance_extensions(&mut root).map_err(bad)?;
    check_positions_exist(&root).map_err(bad)?;
    let document = validated(root).map_err(bad)?;
    let store = load_buffers(path, &document, bin, file_bytes)?;
    let mut parts = Parts::default();
    for instance in instances(&document).map_err(bad)? {
        let mesh = &instance.mesh;
        for primitive in mesh.primitives().filter(|p| draws_triangles(p.mode())) {
            add_primitive(&mut parts, &primitive, &instance, &store).map_err(|e| {
                let name = mesh.name().map(|n| format!(" ({:?})", shortened(n, QUOTE_CHARS))).unwrap_or_default();
                bad(format!("mesh {}{name} primitive {}: {e}", mesh.index(), primitive.index()))
            })?;
        }
    }
    Ok(parts)
}

/// A JSON parser's message with what it quotes of the file cut short, and its place kept.
fn json_error(error: &gltf::json::Error) -> String {
    let message = error.to_string();
    let place = format!(" at line {} column {}", error.line(), error.column());
    match message.strip_suffix(&place) {
        Some(what) => format!("{}{place}", shortened(what, PARSER_MESSAGE_CHARS)),
        None => shortened(&message, PARSER_MESSAGE_CHARS).into_owned(),
    }
}

/// Refuses a file that requires an extension changing its geometry (Draco, quantised or
/// meshopt-compressed data), which we cannot read; drops the required ones that only concern
/// appearance, which the gltf crate's validation would otherwise refuse.
fn skip_appearance_extensions(root: &mut gltf::json::Root) -> Content<()> {
    let geometric = root.extensions_required.iter().find(|e| !APPEARANCE_EXTENSIONS.iter().any(|p| e.starts_with(p)));
    if let Some(extension) = geometric {
        let extension = shortened(extension, QUOTE_CHARS);
        return Err(format!("it needs the glTF extension {extension}, which this reader does not support"));
    }
    root.extensions_required.clear();
    Ok(())
}

/// The document once validated as the gltf crate validates it (every index between objects,
/// which it then unwraps), but for POSITION's min and max, which the spec requires for
/// culling: the preview does not need them, and Blender's importer reads files without them.
fn validated(root: gltf::json::Root) -> Content<Document> {
    use gltf::json::validation::Validate;
    let mut problems = String::new();
    root.validate(&root, gltf::json::Path::new, &mut |path, error| {
        let path = path().to_string();
        if !path.ends_with(r#"["POSITION"].min"#) && !path.ends_with(r#"["POSITION"].max"#) {
            problems += &format!(" {path}: {error};");
        }
    });
    if !problems.is_empty() {
        return Err(shortened(&format!("invalid glTF:{problems}"), PARSER_MESSAGE_CHARS).into_owned());
    }
    Ok(Document::from_json_without_validation(root))
}

/// Refuses a POSITION that names no accessor, before validation: gltf-json's validation
/// looks that accessor up unchecked.
fn check_positions_exist(root: &gltf::json::Root) -> Content<()> {
    let position = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&position).filter(|i| i.value() >= root.accessors.len()) {
                return Err(format!(
                    "mesh {m} primitive {p}: POSITION is accessor {}, which does not exist",
                    index.value()
                ));
            }
        }
    }
    Ok(())
}

/// The buffers' data, and what is left to read of what it does not hold. An accessor without
/// a buffer view stands for zeros (the glTF 2.0 specification, #sparse-accessors: all zeros, or a sparse accessor's
/// base), so a file of a few hundred bytes could declare gigabytes of them. The zeros all
/// such accessors make us allocate, summed over every read, may be no more bytes than the
/// file and its external buffers hold: a real file's view-less accessors are small sparse
/// ones, and morph targets' (the usual kind) are applied without their zeros being made.
struct Store<'a> {
    buffers: Vec<Cow<'a, [u8]>>,
    /// The bytes of the file and its external buffers.
    held: u64,
    /// What is left of `held` for zeros.
    zeros_left: Cell<u64>,
    /// Morph displacements still to apply, elements of targets of instances in all: one
    /// accessor can be named as thousands of targets.
    displacements_left: Cell<usize>,
}

impl Store<'_> {
    /// Counts `count` zero elements of `size` bytes against what the file holds.
    fn take_zeros(&self, count: usize, size: usize) -> Content<()> {
        let bytes = (count as u64).saturating_mul(size as u64);
        let left = self.zeros_left.get();
        if bytes > left {
            return Err(format!(
                "{count} elements of {size} bytes without a buffer view would be {bytes} bytes of zeros; view-less \
                 accessors may imply at most {} bytes in all, what the file and its buffers hold",
                self.held
            ));
        }
        self.zeros_left.set(left - bytes);
        Ok(())
    }

    /// Counts `count` displacements to apply against `MAX_ELEMENTS`.
    fn take_displacements(&self, count: usize) -> Content<()> {
        let left = self.displacements_left.get();
        if count > left {
            return Err(format!("the file's morph targets move more than {MAX_ELEMENTS} vertices in all"));
        }
        self.displacements_left.set(left - count);
        Ok(())
    }
}

/// Each buffer's data: the GLB's BIN chunk, a data: URI's decoded bytes, or a file in the
/// .gltf's folder read up to the buffer's declared length, which every one must hold. Views
/// are then checked against those lengths.
fn load_buffers<'a>(path: &Path, document: &Document, bin: Option<&'a [u8]>, file_bytes: usize) -> Result<Store<'a>> {
    let declared: u64 = document.buffers().map(|b| b.length() as u64).sum();
    if declared > MAX_FILE_BYTES {
        return Err(Error::file(
            path,
            format!("its buffers declare {declared} bytes, over the {MAX_FILE_BYTES} (2 GiB) read"),
        ));
    }
    let mut buffers = Vec::new();
    let mut held = file_bytes as u64;
    for buffer in document.buffers() {
        let (index, length) = (buffer.index(), buffer.length());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => Cow::Borrowed(bin.ok_or_else(|| {
                Error::file(path, format!("buffer {index} is the GLB's binary chunk, which the file lacks"))
            })?),
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => Cow::Owned(
                gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| {
                        let e = shortened(&e.to_string(), PARSER_MESSAGE_CHARS).into_owned();
                        Error::file(path, format!("buffer {index}'s data: URI: {e}"))
                    })?
                    .0,
            ),
            gltf::buffer::Source::Uri(uri) => {
                let data = read_external_buffer(path, index, uri, length)?;
                held += data.len() as u64;
                Cow::Owned(data)
            }
        };
        if data.len() < length {
            return Err(Error::file(
                path,
                format!("buffer {index} holds {} bytes, fewer than the {length} its byteLength declares", data.len()),
            ));
        }
        buffers.push(data);
    }
    Ok(Store { buffers, held, zeros_left: Cell::new(held), displacements_left: Cell::new(MAX_ELEMENTS) })
}

/// The first `length` bytes of buffer `index`'s file, which `uri` names in the folder of the
/// .gltf at `path`. The file is opened as `open_input` does, so that a pipe cannot block.
fn read_external_buffer(path: &Path, index: usize, uri: &str, length: usize) -> Result<Vec<u8>> {
    let label = format!("buffer {index} ({:?})", shortened(uri, QUOTE_CHARS));
    let folder = path.parent().unwrap_or(Path::new(""));
    let file_path = file_in_folder(folder, uri).map_err(|e| Error::file(path, format!("{label}: {e}")))?;
    // The user named the .gltf: its buffer's errors are told against it.
    let file = open_input(&file_path, "glTF buffer").map_err(|e| match e {
        Error::File { message, errno, .. } => {
            Error::File { path: path.to_path_buf(), message: format!("{label}: {message}"), errno }
        }
        other => other,
    })?;
    let io = |e: std::io::Error| Error::io(path, &format!("{label}: cannot read the glTF buffer"), &e);
    let size = file.metadata().map_err(io)?.len();
    let mut data = Vec::with_capacity(size.min(length as u64) as usize);
    // Bytes past the declared length are never addressed; load_buffers checks it is all there.
    file.take(length as u64).read_to_end(&mut data).map_err(io)?;
    Ok(data)
}

/// The file a buffer's `uri` names in `folder`: a relative reference, percent-decoded, that
/// does not leave the folder, so that a file cannot make us read one elsewhere. Links in the
/// folder are followed, as Blender's importer follows them.
fn file_in_folder(folder: &Path, uri: &str) -> Content<PathBuf> {
    let name = percent_decode(uri).ok_or("the URI does not decode to a file name")?;
    // A ':' starts a scheme (file:, https:), or on Windows a drive or a stream; a leading
    // separator, an absolute path. Windows reads either separator.
    if name.contains(':') || name.starts_with(['/', '\\']) {
        return Err(BUFFER_SOURCES.into());
    }
    let mut depth = 0usize;
    for part in name.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => depth = depth.checked_sub(1).ok_or(BUFFER_SOURCES)?,
            _ => depth += 1,
        }
    }
    Ok(folder.join(name))
}

/// A URI path with its %XX escapes decoded (RFC 3986), as glTF exporters write spaces and
/// non-ASCII names; None where the result is not UTF-8. A '%' not followed by two hex digits
/// stays as it is.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let hex = |at: usize| bytes.get(at).and_then(|&b| (b as char).to_digit(16));
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match (bytes[i], hex(i + 1), hex(i + 2)) {
            (b'%', Some(high), Some(low)) => {
                decoded.push((high * 16 + low) as u8);
                i += 3;
            }
            (b, _, _) => {
                decoded.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(decoded).ok()
}

/// A mesh as one node places it: with the node's world matrix and its default morph weights
/// (the node's, else the mesh's).
struct Instance<'a> {
    mesh: gltf::Mesh<'a>,
    world: Mat4,
    weights: &'a [f32],
}

/// Each mesh instance, walking the default scene (else scene 0, else every node that is no
/// other's child) depth first. Iterative, so that a deep hierarchy cannot overflow the stack;
/// a node reached twice (a cycle, or two parents) is refused, so that the walk ends.
fn instances(document: &Document) -> Content<Vec<Instance<'_>>> {
    let roots: Vec<gltf::Node> = match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().len()];
            document.nodes().flat_map(|n| n.children()).for_each(|c| is_child[c.index()] = true);
            document.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut reached = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY)).collect();
    let mut instances = Vec::new();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut reached[node.index()], true) {
            return Err(format!("node {} is reached twice: the node hierarchy is not a tree", node.index()));
        }
        let world = parent * local_matrix(&node)?;
        // Scales that multiply past f32's range.
        if !world.is_finite() {
            return Err(format!("node {}: its transform and its parents' are too large to place it", node.index()));
        }
        if let Some(mesh) = node.mesh() {
            let weights = node.weights().or(mesh.weights()).unwrap_or_default();
            instances.push(Instance { mesh, world, weights });
        }
        // Reversed on the stack, so that children are visited in the file's order.
        let first = stack.len();
        stack.extend(node.children().map(|child| (child, world)));
        stack[first..].reverse();
    }
    Ok(instances)
}

/// A node's transform relative to its parent: its matrix, or translation · rotation · scale.
fn local_matrix(node: &gltf::Node) -> Content<Mat4> {
    match node.transform() {
        Transform::Matrix { matrix } => Ok(Mat4::from_cols_array_2d(&matrix)),
        Transform::Decomposed { translation, rotation, scale } => {
            // Exporters write rounded unit quaternions: normalised, so that they do not scale.
            let rotation = Vec4::from_array(rotation)
                .try_normalize()
                .map(Quat::from_vec4)
                .ok_or_else(|| format!("node {}: rotation {rotation:?} is not a rotation", node.index()))?;
            Ok(Mat4::from_scale_rotation_translation(scale.into(), rotation, translation.into()))
        }
    }
}

/// What carries normals through `m`: its inverse transpose up to a positive factor (normals
/// are normalised later), as the matrix of cofactors, which stays finite where `m` flattens
/// space (a zero scale).
fn normal_matrix(m: Mat4) -> Mat3 {
    let m = Mat3::from_mat4(m);
    // M⁻ᵀ = cof(M) / det(M), column by column.
    let cofactors = Mat3::from_cols(m.y_axis.cross(m.z_axis), m.z_axis.cross(m.x_axis), m.x_axis.cross(m.y_axis));
    if m.determinant() < 0.0 {
        -cofactors
    } else {
        cofactors
    }
}

/// Whether a primitive of this mode is drawn: triangle lists, strips and fans are, points
/// and lines are not (Blender makes loose vertices and edges of them).
fn draws_triangles(mode: Mode) -> bool {
    matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)
}

/// The triangles of `corners` in `mode` (the glTF 2.0 specification, #meshes-overview): a list's threes; a strip's every
/// three in a row, every second one turned so that all face the way the first does; a fan's
/// first corner with each two in a row after it. Triangles that repeat a corner are kept, as
/// in lists: they draw nothing.
fn assemble(mode: Mode, corners: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => corners
            .windows(3)
            .enumerate()
            .map(|(i, c)| if i % 2 == 0 { [c[0], c[1], c[2]] } else { [c[0], c[2], c[1]] })
            .collect(),
        Mode::TriangleFan => match corners.split_first() {
            Some((&hub, rim)) => rim.windows(2).map(|c| [hub, c[0], c[1]]).collect(),
            None => Vec::new(),
        },
        _ => corners.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}

/// How many triangles `corners` corners make in `mode`, known before they are read.
fn triangle_count(mode: Mode, corners: usize) -> usize {
    match mode {
        Mode::TriangleStrip | Mode::TriangleFan => corners.saturating_sub(2),
        _ => corners / 3,
    }
}

/// What an accessor's errors start with: what it is and its index.
fn about(what: impl std::fmt::Display, accessor: &Accessor) -> impl Fn(String) -> String {
    let index = accessor.index();
    move |e: String| format!("{what} (accessor {index}): {e}")
}

/// Appends one triangle primitive as `instance` places it, in Blender's axes. Its sizes are
/// checked before any accessor is read; normals the file lacks are area-weighted in the
/// mesh's own space (after morphing), as Blender computes them, then carried like the file's.
fn add_primitive(parts: &mut Parts, primitive: &gltf::Primitive, instance: &Instance, store: &Store) -> Content<()> {
    let position_accessor = primitive.get(&Semantic::Positions).ok_or("it has no POSITION")?;
    let count = position_accessor.count();
    let mode = primitive.mode();
    let corners = primitive.indices().map_or(count, |a| a.count());
    if mode == Mode::Triangles && !corners.is_multiple_of(3) {
        return Err(format!("its {corners} corners are not whole triangles"));
    }
    parts.make_room(count, triangle_count(mode, corners))?;
    let normal_accessor = primitive.get(&Semantic::Normals);
    if let Some(a) = normal_accessor.as_ref().filter(|a| a.count() != count) {
        return Err(format!("NORMAL has {} elements for {count} positions", a.count()));
    }
    let mut positions = read_vec3(&position_accessor, store).map_err(about("POSITION", &position_accessor))?;
    let mut normals = match &normal_accessor {
        Some(a) => Some(read_vec3(a, store).map_err(about("NORMAL", a))?),
        None => None,
    };
    apply_morph_targets(&mut positions, normals.as_deref_mut(), primitive, instance.weights, store)?;
    let corners = match primitive.indices() {
        Some(a) => read_indices(&a, store).map_err(about("indices", &a))?,
        // Within MAX_ELEMENTS (make_room), so the vertex numbers fit u32.
        None => (0..count as u32).collect(),
    };
    let mut triangles = assemble(mode, &corners);
    check_triangles(&triangles, count)?;
    let normals = normals.unwrap_or_else(|| area_weighted_normals(&positions, &triangles));
    let world = instance.world;
    // A mirroring transform turns the winding: glTF then has the faces' fronts clockwise
    // (the glTF 2.0 specification, #instantiation), the renderer wants them counter-clockwise.
    if Mat3::from_mat4(world).determinant() < 0.0 {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    let placed: Vec<Vec3> = positions.into_iter().map(|p| world.transform_point3(p.into())).collect();
    if let Some(i) = placed.iter().position(|&p| !in_bounds(p)) {
        let index = position_accessor.index();
        return Err(format!(
            "POSITION (accessor {index}): element {i} lies beyond ±{MAX_COORDINATE:e} once placed in the scene"
        ));
    }
    let carry = normal_matrix(world);
    // Normalised here, so that a large scale cannot take them past f32's range.
    let normals = normals.into_iter().map(|n| to_blender((carry * Vec3::from(n)).normalize_or_zero())).collect();
    parts.push(placed.into_iter().map(to_blender).collect(), normals, triangles)
}

/// Adds each morph target's displacements, times its default weight, to the positions and
/// (where the file gives them) the normals (the glTF 2.0 specification, #morph-targets), as Blender shows the mesh.
/// A target whose weight is 0 changes nothing and is not read.
fn apply_morph_targets(
    positions: &mut [[f32; 3]],
    mut normals: Option<&mut [[f32; 3]]>,
    primitive: &gltf::Primitive,
    weights: &[f32],
    store: &Store,
) -> Content<()> {
    for (t, target) in primitive.morph_targets().enumerate() {
        let weight = weights.get(t).copied().unwrap_or(0.0);
        if weight == 0.0 {
            continue;
        }
        if let Some(a) = target.positions() {
            displace(positions, &a, weight, store).map_err(about(format!("morph target {t} POSITION"), &a))?;
        }
        if let (Some(a), Some(normals)) = (target.normals(), normals.as_deref_mut()) {
            displace(normals, &a, weight, store).map_err(about(format!("morph target {t} NORMAL"), &a))?;
        }
    }
    Ok(())
}

/// Adds `weight` times the displacements `accessor` holds to `values`, one per element. One
/// without a buffer view moves only the elements its sparse substitutions list, so its zeros
/// are never made.
fn displace(values: &mut [[f32; 3]], accessor: &Accessor, weight: f32, store: &Store) -> Content<()> {
    let count = accessor.count();
    if count != values.len() {
        return Err(format!("has {count} elements for {} vertices", values.len()));
    }
    store.take_displacements(count)?;
    let add = |value: &mut [f32; 3], d: [f32; 3]| *value = (Vec3::from(*value) + weight * Vec3::from(d)).to_array();
    if accessor.view().is_some() {
        values.iter_mut().zip(read_vec3(accessor, store)?).for_each(|(value, d)| add(value, d));
        return Ok(());
    }
    check_vec3(accessor)?;
    let Some(sparse) = accessor.sparse() else { return Ok(()) };
    for (i, bytes) in sparse_entries::<12>(&sparse, &store.buffers, count)? {
        let d = decode_vec3(bytes);
        if !d.iter().all(|c| c.is_finite()) {
            return Err(not_finite(i));
        }
        if let Some(value) = values.get_mut(i) {
            add(value, d);
        }
    }
    Ok(())
}

/// Refuses an accessor that is not VEC3 of 32-bit floats, all that POSITION, NORMAL and their
/// displacements may be without KHR_mesh_quantization.
fn check_vec3(accessor: &Accessor) -> Content<()> {
    if (accessor.dimensions(), accessor.data_type()) != (Dimensions::Vec3, DataType::F32) {
        return Err(format!(
            "must be VEC3 of 32-bit floats (got {:?} of {:?}; quantised meshes are not supported)",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    Ok(())
}

fn decode_vec3(b: [u8; 12]) -> [f32; 3] {
    std::array::from_fn(|k| f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]))
}

/// Says which element is not finite, never what it holds: the data may be any file's.
fn not_finite(element: usize) -> String {
    format!("element {element} is not a finite number")
}

/// A VEC3 accessor of 32-bit floats (POSITION, NORMAL, a displacement), every value finite.
/// The caller has bounded its count.
fn read_vec3(accessor: &Accessor, store: &Store) -> Content<Vec<[f32; 3]>> {
    check_vec3(accessor)?;
    let values = read_accessor::<12, _>(accessor, store, decode_vec3)?;
    match values.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
        Some(i) => Err(not_finite(i)),
        None => Ok(values),
    }
}

/// A primitive's indices: SCALAR unsigned 8-, 16- or 32-bit integers. The caller has bounded
/// their count.
fn read_indices(accessor: &Accessor, store: &Store) -> Content<Vec<u32>> {
    match (accessor.dimensions(), accessor.data_type()) {
        (Dimensions::Scalar, DataType::U8) => read_accessor::<1, _>(accessor, store, |[b]| b.into()),
        (Dimensions::Scalar, DataType::U16) => read_accessor::<2, _>(accessor, store, |b| u16::from_le_bytes(b).into()),
        (Dimensions::Scalar, DataType::U32) => read_accessor::<4, _>(accessor, store, u32::from_le_bytes),
        (dimensions, data_type) => {
            Err(format!("must be SCALAR unsigned 8-, 16- or 32-bit integers (got {dimensions:?} of {data_type:?})"))
        }
    }
}

/// An accessor's elements, `decode`d from N bytes each: its view's, or zeros without one,
/// counted against what the file holds, then its sparse substitutions. Every range is checked
/// against the buffer data present before anything is allocated from it.
fn read_accessor<const N: usize, T: Copy + Default>(
    accessor: &Accessor,
    store: &Store,
    decode: fn([u8; N]) -> T,
) -> Content<Vec<T>> {
    let count = accessor.count();
    let mut values = match accessor.view() {
        Some(view) => elements::<N>(&store.buffers, &view, accessor.offset(), count)?.map(decode).collect(),
        None => {
            store.take_zeros(count, N)?;
            vec![T::default(); count]
        }
    };
    if let Some(sparse) = accessor.sparse() {
        for (i, bytes) in sparse_entries::<N>(&sparse, &store.buffers, count)? {
            if let Some(value) = values.get_mut(i) {
                *value = decode(bytes);
            }
        }
    }
    Ok(values)
}

/// A sparse accessor's substitutions (the glTF 2.0 specification, #sparse-accessors): each element's index, checked to
/// lie within the accessor's `length` and to increase as the spec requires, and its new
/// value's N bytes.
fn sparse_entries<const N: usize>(
    sparse: &Sparse,
    buffers: &[Cow<[u8]>],
    length: usize,
) -> Content<Vec<(usize, [u8; N])>> {
    let (count, indices, values) = (sparse.count(), sparse.indices(), sparse.values());
    let (view, offset) = (indices.view(), indices.offset());
    let targets: Vec<usize> = match indices.index_type() {
        IndexType::U8 => elements::<1>(buffers, &view, offset, count)?.map(|[b]| b.into()).collect(),
        IndexType::U16 => elements::<2>(buffers, &view, offset, count)?.map(|b| u16::from_le_bytes(b).into()).collect(),
        IndexType::U32 => {
            elements::<4>(buffers, &view, offset, count)?.map(|b| u32::from_le_bytes(b) as usize).collect()
        }
    };
    if let Some(k) = (1..targets.len()).find(|&k| targets[k] <= targets[k - 1]) {
        return Err(format!("sparse entry {k}'s index is not past the one before it: sparse indices must increase"));
    }
    // Increasing, so the last is the largest.
    if let Some(&last) = targets.last().filter(|&&last| last >= length) {
        return Err(format!("sparse index {last} is past the last of {length} elements"));
    }
    Ok(targets.into_iter().zip(elements::<N>(buffers, &values.view(), values.offset(), count)?).collect())
}

/// The `count` elements of N bytes from `offset` in `view`, a stride apart, once all of them
/// are known to lie within the view, and the view within its buffer's declared length (which
/// load_buffers made sure the data holds).
fn elements<'a, const N: usize>(
    buffers: &'a [Cow<[u8]>],
    view: &gltf::buffer::View,
    offset: usize,
    count: usize,
) -> Content<impl Iterator<Item = [u8; N]> + 'a> {
    let stride = view.stride().unwrap_or(N);
    if stride < N {
        return Err(format!(
            "buffer view {} has a stride of {stride} bytes, less than its elements' {N}",
            view.index()
        ));
    }
    let past_view = || {
        format!(
            "{count} elements of {N} bytes from byte {offset} run past the end of buffer view {} ({} bytes)",
            view.index(),
            view.length()
        )
    };
    let span = match count.checked_sub(1) {
        None => 0,
        Some(last) => last.checked_mul(stride).and_then(|s| s.checked_add(N)).ok_or_else(past_view)?,
    };
    if offset.checked_add(span).is_none_or(|end| end > view.length()) {
        return Err(past_view());
    }
    let buffer = view.buffer();
    if view.offset().checked_add(view.length()).is_none_or(|end| end > buffer.length()) {
        return Err(format!(
            "buffer view {} ({} bytes from byte {}) runs past the end of buffer {} ({} bytes)",
            view.index(),
            view.length(),
            view.offset(),
            buffer.index(),
            buffer.length()
        ));
    }
    // Both sums were checked above, and buffers holds one entry per buffer of the document.
    let start = view.offset() + offset;
    let data = &buffers[buffer.index()][start..start + span];
    Ok((0..count).map(move |i| std::array::from_fn(|k| data[i * stride + k])))
}

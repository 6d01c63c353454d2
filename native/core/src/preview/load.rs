//! Meshes from files (conventions §7): glTF 2.0 (.gltf with its buffers, .glb) and Wavefront
//! OBJ, merged into one `Mesh` in world space with Blender's axes (+Z up), as Blender's
//! importers place them. Whatever a file holds, reading it ends in a mesh or an error naming
//! the file, and what it makes us allocate stays bounded by its size and `MAX_ELEMENTS`.

use std::borrow::Cow;
use std::fs::File;
use std::io::{BufRead, Read};
use std::path::Path;

use glam::{Mat3, Mat4, Quat, Vec3, Vec4};
use gltf::accessor::sparse::{IndexType, Sparse};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::scene::Transform;
use gltf::{Accessor, Document, Semantic};

use super::mesh::{area_weighted_normals, Mesh, MAX_ELEMENTS};
use crate::error::{Error, Result};

/// Largest mesh file read, and most bytes a glTF's buffers may declare in all: what a mesh of
/// `MAX_ELEMENTS` needs, and a bound on what a file can make us allocate.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Required glTF extensions that only change materials, textures or lights: the preview draws
/// none of those, so a file that requires them is still read for its triangles.
const APPEARANCE_EXTENSIONS: &[&str] =
    &["KHR_materials_", "KHR_texture_", "EXT_texture_", "MSFT_texture_", "KHR_lights_"];

/// What reading a file's content gives: the error is a message about the content, which the
/// caller tells against the file (`Error::file`).
type Content<T> = std::result::Result<T, String>;

/// A GLB chunk: its type and its data.
type Chunk<'a> = ([u8; 4], &'a [u8]);

/// What the OBJ pre-check calls the elements `v`, `vt` and `vn` lines define.
const OBJ_ELEMENTS: [&str; 3] = ["vertices", "texture coordinates", "normals"];

/// Read a mesh file: glTF 2.0 (.gltf with its buffers, .glb) or Wavefront .obj, chosen by
/// the file's content (GLB magic "glTF", JSON starting with '{' for .gltf) or extension.
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    let bytes = read_file(path)?;
    let bad = |message: String| Error::file(path, message);
    let parts = match format_of(path, &bytes)? {
        Format::Glb => {
            let (json, bin) = split_glb(&bytes).map_err(bad)?;
            read_gltf(path, json, bin)?
        }
        Format::Gltf => read_gltf(path, strip_bom(&bytes), None)?,
        Format::Obj => read_obj(&bytes).map_err(bad)?,
    };
    parts.into_mesh(path)
}

/// The kinds of file `load_mesh` reads.
enum Format {
    Glb,
    Gltf,
    Obj,
}

/// The file's kind from its first bytes, else from its extension: a .gltf exported with an
/// odd name still loads, and a file of the wrong kind is told apart from a damaged one.
fn format_of(path: &Path, bytes: &[u8]) -> Result<Format> {
    if bytes.is_empty() {
        return Err(Error::file(path, "the file is empty"));
    }
    if bytes.starts_with(b"glTF") {
        return Ok(Format::Glb);
    }
    if strip_bom(bytes).trim_ascii_start().starts_with(b"{") {
        return Ok(Format::Gltf);
    }
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("obj") => Ok(Format::Obj),
        // Their parsers say what is wrong with them.
        Some("glb") => Ok(Format::Glb),
        Some("gltf") => Ok(Format::Gltf),
        _ => Err(Error::file(path, "not a glTF or OBJ file")),
    }
}

/// `bytes` without a leading UTF-8 byte order mark, which some editors write and JSON forbids.
fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// The bytes of a mesh file, refused before reading when it is over `MAX_FILE_BYTES`.
fn read_file(path: &Path) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| Error::io(path, "cannot read the mesh", &e);
    let too_large = |size: u64| {
        Error::file(path, format!("the file is {size} bytes, over the {MAX_FILE_BYTES} (2 GiB) a mesh file may have"))
    };
    let file = File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    if size > MAX_FILE_BYTES {
        return Err(too_large(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    // One byte past the limit at most, should the file grow while it is read.
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The merged mesh as it grows, part by part (a glTF primitive, an OBJ model), in Blender's
/// space, within `MAX_ELEMENTS`.
#[derive(Default)]
struct Parts {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Parts {
    /// Refuses a part that would take the totals past `MAX_ELEMENTS`: checked from its
    /// declared sizes before it is read, so that a small file cannot make us allocate much.
    fn make_room(&self, vertices: usize, triangles: usize) -> Content<()> {
        if self.positions.len().saturating_add(vertices) > MAX_ELEMENTS
            || self.triangles.len().saturating_add(triangles) > MAX_ELEMENTS
        {
            return Err(format!("the file holds more than {MAX_ELEMENTS} vertices or triangles"));
        }
        Ok(())
    }

    /// Appends a part whose triangles index its own vertices (already checked against them).
    fn push(&mut self, positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> Content<()> {
        self.make_room(positions.len(), triangles.len())?;
        // Within MAX_ELEMENTS, so the offset indices fit u32.
        let first = self.positions.len() as u32;
        self.positions.extend(positions);
        self.normals.extend(normals);
        self.triangles.extend(triangles.into_iter().map(|t| t.map(|i| i + first)));
        Ok(())
    }

    /// The mesh, checked by `Mesh::new` (finite coordinates within bounds) with its errors
    /// told against the file.
    fn into_mesh(self, path: &Path) -> Result<Mesh> {
        if self.triangles.is_empty() {
            return Err(Error::file(path, "the file holds no triangles"));
        }
        Mesh::new("mesh", self.positions, Some(self.normals), self.triangles).map_err(|e| match e {
            Error::Invalid { field, message } => Error::file(path, format!("{field}: {message}")),
            other => other,
        })
    }
}

/// A part's triangles checked against its `count` vertices: area_weighted_normals and the
/// renderer index with them.
fn check_triangles(triangles: &[[u32; 3]], count: usize) -> Content<()> {
    match triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&i| i as usize >= count)) {
        Some((k, t)) => Err(format!("triangle {k} {t:?} refers past the last of {count} vertices")),
        None => Ok(()),
    }
}

/// glTF's and OBJ's +Y up to Blender's +Z up, as Blender's importers turn them (OBJ with its
/// default forward −Z, up Y): (x, y, z) → (x, −z, y), a rotation, for points and normals alike.
fn to_blender(v: Vec3) -> [f32; 3] {
    [v.x, -v.z, v.y]
}

// ---- glTF ----

/// The JSON and BIN chunks of a binary glTF file (glTF 2.0 §4.4), every length checked
/// against the bytes present. The gltf crate's own reader subtracts the header's length
/// unchecked, so the container is taken apart here.
fn split_glb(bytes: &[u8]) -> Content<(&[u8], Option<&[u8]>)> {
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

/// Every TRIANGLES primitive of the meshes the scene instances, in world space. `bin` is a
/// GLB's binary chunk.
fn read_gltf(path: &Path, json: &[u8], bin: Option<&[u8]>) -> Result<Parts> {
    let bad = |message: String| Error::file(path, message);
    let mut root: gltf::json::Root =
        gltf::json::deserialize::from_slice(json).map_err(|e| bad(format!("not a valid glTF file: {e}")))?;
    skip_appearance_extensions(&mut root).map_err(bad)?;
    check_positions_exist(&root).map_err(bad)?;
    // Validation checks every index between objects, which the gltf crate then unwraps.
    let document = Document::from_json(root).map_err(|e| bad(e.to_string()))?;
    let buffers = load_buffers(path, &document, bin)?;
    let mut parts = Parts::default();
    for (mesh, world) in instances(&document).map_err(bad)? {
        for primitive in mesh.primitives().filter(|p| p.mode() == Mode::Triangles) {
            add_primitive(&mut parts, &primitive, world, &buffers).map_err(|e| {
                let name = mesh.name().map(|n| format!(" ({n:?})")).unwrap_or_default();
                bad(format!("mesh {}{name} primitive {}: {e}", mesh.index(), primitive.index()))
            })?;
        }
    }
    Ok(parts)
}

/// Refuses a file that requires an extension changing its geometry (Draco, quantised or
/// meshopt-compressed data), which we cannot read; drops the required ones that only concern
/// appearance, which the gltf crate's validation would otherwise refuse.
fn skip_appearance_extensions(root: &mut gltf::json::Root) -> Content<()> {
    let geometric = root.extensions_required.iter().find(|e| !APPEARANCE_EXTENSIONS.iter().any(|p| e.starts_with(p)));
    if let Some(extension) = geometric {
        return Err(format!("it needs the glTF extension {extension}, which this reader does not support"));
    }
    root.extensions_required.clear();
    Ok(())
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

/// Each buffer's data: the GLB's BIN chunk, a data: URI's decoded bytes, or an external file
/// read up to the buffer's declared length, which every one must hold. Views are then checked
/// against those lengths.
fn load_buffers<'a>(path: &Path, document: &Document, bin: Option<&'a [u8]>) -> Result<Vec<Cow<'a, [u8]>>> {
    let declared: u64 = document.buffers().map(|b| b.length() as u64).sum();
    if declared > MAX_FILE_BYTES {
        return Err(Error::file(
            path,
            format!("its buffers declare {declared} bytes, over the {MAX_FILE_BYTES} (2 GiB) read"),
        ));
    }
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let (index, length) = (buffer.index(), buffer.length());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => Cow::Borrowed(bin.ok_or_else(|| {
                Error::file(path, format!("buffer {index} is the GLB's binary chunk, which the file lacks"))
            })?),
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => Cow::Owned(
                gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| Error::file(path, format!("buffer {index}'s data: URI: {e}")))?
                    .0,
            ),
            gltf::buffer::Source::Uri(uri) => Cow::Owned(read_external_buffer(path, index, uri, length)?),
        };
        if data.len() < length {
            return Err(Error::file(
                path,
                format!("buffer {index} holds {} bytes, fewer than the {length} its byteLength declares", data.len()),
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// The first `length` bytes of buffer `index`'s file, which `uri` names beside the .gltf at
/// `path` (or as a file: URI). Other schemes (http:, ...) are not fetched.
fn read_external_buffer(path: &Path, index: usize, uri: &str, length: usize) -> Result<Vec<u8>> {
    let label = format!("buffer {index} ({uri:?})");
    let target = match uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        Some(target) => target,
        None if uri.contains(':') => {
            return Err(Error::file(path, format!("{label}: only files and data: URIs are read")))
        }
        None => uri,
    };
    let decoded = percent_decode(target)
        .ok_or_else(|| Error::file(path, format!("{label}: the URI does not decode to a file name")))?;
    let file_path = path.parent().unwrap_or(Path::new("")).join(decoded);
    let io = |e: std::io::Error| {
        let missing = if e.kind() == std::io::ErrorKind::NotFound { " is missing" } else { "" };
        Error::io(path, &format!("{label}{missing}: cannot read the mesh"), &e)
    };
    let file = File::open(&file_path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    let mut data = Vec::with_capacity(size.min(length as u64) as usize);
    // Bytes past the declared length are never addressed; load_buffers checks it is all there.
    file.take(length as u64).read_to_end(&mut data).map_err(io)?;
    Ok(data)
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

/// Each mesh instance with its node's world matrix, walking the default scene (else scene 0,
/// else every node that is no other's child) depth first. Iterative, so that a deep hierarchy
/// cannot overflow the stack; a node reached twice (a cycle, or two parents) is refused, so
/// that the walk ends.
fn instances(document: &Document) -> Content<Vec<(gltf::Mesh<'_>, Mat4)>> {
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
        if let Some(mesh) = node.mesh() {
            instances.push((mesh, world));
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

/// Appends one TRIANGLES primitive placed by `world`, in Blender's axes. Its sizes are checked
/// before any accessor is read; normals the file lacks are area-weighted in the mesh's own
/// space, as Blender computes them, then carried like the file's.
fn add_primitive(parts: &mut Parts, primitive: &gltf::Primitive, world: Mat4, buffers: &[Cow<[u8]>]) -> Content<()> {
    let position_accessor = primitive.get(&Semantic::Positions).ok_or("it has no POSITION")?;
    let count = position_accessor.count();
    let corners = primitive.indices().map_or(count, |a| a.count());
    let (triangles, loose) = (corners / 3, corners % 3);
    if loose != 0 {
        return Err(format!("its {corners} corners are not whole triangles"));
    }
    parts.make_room(count, triangles)?;
    let normal_accessor = primitive.get(&Semantic::Normals);
    if let Some(a) = normal_accessor.as_ref().filter(|a| a.count() != count) {
        return Err(format!("NORMAL has {} elements for {count} positions", a.count()));
    }
    let named = |attribute: &'static str, a: &Accessor| {
        let index = a.index();
        move |e: String| format!("{attribute} (accessor {index}): {e}")
    };
    let positions = read_vec3(&position_accessor, buffers).map_err(named("POSITION", &position_accessor))?;
    let normals = match &normal_accessor {
        Some(a) => Some(read_vec3(a, buffers).map_err(named("NORMAL", a))?),
        None => None,
    };
    let corners = match primitive.indices() {
        Some(a) => read_indices(&a, buffers).map_err(named("indices", &a))?,
        // Within MAX_ELEMENTS (make_room), so the vertex numbers fit u32.
        None => (0..count as u32).collect(),
    };
    let mut triangles: Vec<[u32; 3]> = corners.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    check_triangles(&triangles, count)?;
    let normals = normals.unwrap_or_else(|| area_weighted_normals(&positions, &triangles));
    // A mirroring transform turns the winding: glTF then has the faces' fronts clockwise
    // (§3.7.4), the renderer wants them counter-clockwise.
    if Mat3::from_mat4(world).determinant() < 0.0 {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    let carry = normal_matrix(world);
    let positions = positions.into_iter().map(|p| to_blender(world.transform_point3(p.into()))).collect();
    let normals = normals.into_iter().map(|n| to_blender(carry * Vec3::from(n))).collect();
    parts.push(positions, normals, triangles)
}

/// A VEC3 accessor of 32-bit floats (POSITION, NORMAL). The caller has bounded its count.
fn read_vec3(accessor: &Accessor, buffers: &[Cow<[u8]>]) -> Content<Vec<[f32; 3]>> {
    if (accessor.dimensions(), accessor.data_type()) != (Dimensions::Vec3, DataType::F32) {
        return Err(format!(
            "must be VEC3 of 32-bit floats (got {:?} of {:?}; quantised meshes are not supported)",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    read_accessor::<12, _>(accessor, buffers, |b| {
        std::array::from_fn(|k| f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]))
    })
}

/// A primitive's indices: SCALAR unsigned 8-, 16- or 32-bit integers. The caller has bounded
/// their count.
fn read_indices(accessor: &Accessor, buffers: &[Cow<[u8]>]) -> Content<Vec<u32>> {
    match (accessor.dimensions(), accessor.data_type()) {
        (Dimensions::Scalar, DataType::U8) => read_accessor::<1, _>(accessor, buffers, |[b]| b.into()),
        (Dimensions::Scalar, DataType::U16) => {
            read_accessor::<2, _>(accessor, buffers, |b| u16::from_le_bytes(b).into())
        }
        (Dimensions::Scalar, DataType::U32) => read_accessor::<4, _>(accessor, buffers, u32::from_le_bytes),
        (dimensions, data_type) => {
            Err(format!("must be SCALAR unsigned 8-, 16- or 32-bit integers (got {dimensions:?} of {data_type:?})"))
        }
    }
}

/// An accessor's elements, `decode`d from N bytes each: its view's, or zeros without one (a
/// sparse accessor's base, glTF 2.0 §3.6.2.3), then its sparse substitutions. Every range is
/// checked against the buffer data present before anything is allocated from it; the zeros
/// are `count` long, which the caller has bounded.
fn read_accessor<const N: usize, T: Copy + Default>(
    accessor: &Accessor,
    buffers: &[Cow<[u8]>],
    decode: fn([u8; N]) -> T,
) -> Content<Vec<T>> {
    let count = accessor.count();
    let mut values = match accessor.view() {
        Some(view) => elements::<N>(buffers, &view, accessor.offset(), count)?.map(decode).collect(),
        None => vec![T::default(); count],
    };
    if let Some(sparse) = accessor.sparse() {
        substitute(&mut values, &sparse, buffers, decode)?;
    }
    Ok(values)
}

/// Overwrites the elements a sparse accessor lists with its values (glTF 2.0 §3.6.2.3).
fn substitute<const N: usize, T>(
    values: &mut [T],
    sparse: &Sparse,
    buffers: &[Cow<[u8]>],
    decode: fn([u8; N]) -> T,
) -> Content<()> {
    let (count, indices, new) = (sparse.count(), sparse.indices(), sparse.values());
    let (view, offset) = (indices.view(), indices.offset());
    let targets: Box<dyn Iterator<Item = u32>> = match indices.index_type() {
        IndexType::U8 => Box::new(elements::<1>(buffers, &view, offset, count)?.map(|[b]| u32::from(b))),
        IndexType::U16 => {
            Box::new(elements::<2>(buffers, &view, offset, count)?.map(|b| u32::from(u16::from_le_bytes(b))))
        }
        IndexType::U32 => Box::new(elements::<4>(buffers, &view, offset, count)?.map(u32::from_le_bytes)),
    };
    let length = values.len();
    for (target, value) in targets.zip(elements::<N>(buffers, &new.view(), new.offset(), count)?) {
        let slot = values
            .get_mut(target as usize)
            .ok_or_else(|| format!("sparse index {target} is past the last of {length} elements"))?;
        *slot = decode(value);
    }
    Ok(())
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

// ---- OBJ ----

/// Every model of an OBJ file, triangulated, with corners that share a position and normal
/// sharing a vertex; normals the file lacks are area-weighted per model. Materials are not
/// drawn, so no .mtl is read (a missing one is no error).
fn read_obj(bytes: &[u8]) -> Content<Parts> {
    // Names and comments in other encodings must not stop the numbers being read.
    let text = String::from_utf8_lossy(bytes);
    check_obj_indices(&text)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        // Blender's importer makes loose vertices and edges of faces with one or two corners,
        // which draw nothing.
        ignore_points: true,
        ignore_lines: true,
    };
    let mut statements = WithoutPolylines { rest: text.as_bytes(), line: &[] };
    let (models, _materials) = tobj::load_obj_buf(&mut statements, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| format!("not a readable OBJ file: {e}"))?;
    let mut parts = Parts::default();
    for model in models {
        let mesh = model.mesh;
        let triples = |values: &[f32]| -> Vec<[f32; 3]> {
            values.chunks_exact(3).map(|v| to_blender(Vec3::new(v[0], v[1], v[2]))).collect()
        };
        let positions = triples(&mesh.positions);
        let triangles: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        check_triangles(&triangles, positions.len())?;
        // A model whose corners give normals only in part has them misaligned: computed instead.
        let normals = if mesh.normals.len() == mesh.positions.len() {
            triples(&mesh.normals)
        } else {
            area_weighted_normals(&positions, &triangles)
        };
        parts.push(positions, normals, triangles)?;
    }
    Ok(parts)
}

/// Checks every face corner's indices as OBJ defines them (from 1, or negative counting back
/// from the last element defined so far), by line: tobj multiplies them unchecked, which
/// overflows on absurd ones, and reports a bad one without saying where.
fn check_obj_indices(text: &str) -> Content<()> {
    let mut defined = [0u64; 3];
    // The largest forward index of each kind and its line, checked once all are defined.
    let mut furthest = [(0u64, 0usize); 3];
    for (line, content) in text.lines().enumerate().map(|(n, l)| (n + 1, l)) {
        let mut words = content.split_whitespace();
        match words.next() {
            Some("v") => defined[0] += 1,
            Some("vt") => defined[1] += 1,
            Some("vn") => defined[2] += 1,
            Some("f") => {
                for corner in words {
                    let not_a_corner =
                        || format!("line {line}: {corner:?} is not a face corner (v, v/vt, v//vn or v/vt/vn)");
                    for (kind, field) in corner.split('/').enumerate() {
                        if kind > 2 || (kind == 0 && field.is_empty()) {
                            return Err(not_a_corner());
                        }
                        if field.is_empty() {
                            continue;
                        }
                        let index: i64 = field.parse().map_err(|_| not_a_corner())?;
                        if index == 0 {
                            return Err(format!("line {line}: face index 0 (OBJ counts from 1)"));
                        }
                        if index < 0 && index.unsigned_abs() > defined[kind] {
                            return Err(format!(
                                "line {line}: face index {index} refers before the first of the {} {} defined so far",
                                defined[kind], OBJ_ELEMENTS[kind]
                            ));
                        }
                        if index > 0 && index as u64 > furthest[kind].0 {
                            furthest[kind] = (index as u64, line);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    for (kind, &(index, line)) in furthest.iter().enumerate() {
        // tobj ignores texture coordinate and normal indices where the file defines none.
        let ignored = kind > 0 && defined[kind] == 0;
        if index > defined[kind] && !ignored {
            return Err(format!(
                "line {line}: face index {index} refers past the last of {} {}",
                defined[kind], OBJ_ELEMENTS[kind]
            ));
        }
    }
    Ok(())
}

/// An OBJ text without its `l` (polyline) statements, for tobj: it would make triangles of
/// those with three points or more, where Blender makes edges, which draw nothing.
struct WithoutPolylines<'a> {
    /// The text after the current line.
    rest: &'a [u8],
    /// What is left of the current line, with its '\n'.
    line: &'a [u8],
}

impl Read for WithoutPolylines<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let line = self.fill_buf()?;
        let n = line.len().min(out.len());
        out[..n].copy_from_slice(&line[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for WithoutPolylines<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        while self.line.is_empty() && !self.rest.is_empty() {
            let end = self.rest.iter().position(|&b| b == b'\n').map_or(self.rest.len(), |i| i + 1);
            let (line, rest) = self.rest.split_at(end);
            self.rest = rest;
            let keyword = line.split(u8::is_ascii_whitespace).find(|word| !word.is_empty());
            if keyword != Some(&b"l"[..]) {
                self.line = line;
            }
        }
        Ok(self.line)
    }

    fn consume(&mut self, n: usize) {
        self.line = self.line.get(n..).unwrap_or_default();
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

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
            other => panic!("{}: expected an error about the file, got {other:?}", path.display()),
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
        let nodes =
            r#"[{"children":[1],"matrix":[2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,5,1]},{"mesh":0,"translation":[1,0,0]}]"#;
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
        let mut doc = Doc::default();
        let targets = doc.view(&[1, 2]);
        let values: Vec<u8> = [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let values = doc.view(&values);
        doc.accessors.push(format!(
            r#"{{"componentType":5126,"type":"VEC3","count":3,"min":[0,0,0],"max":[1,1,0],
                "sparse":{{"count":2,"indices":{{"bufferView":{targets},"componentType":5121}},"values":{{"bufferView":{values}}}}}}}"#
        ));
        let meshes = r#"[{"primitives":[{"attributes":{"POSITION":0}}]}]"#;
        let mesh =
            load_mesh(&write(&dir, "sparse.gltf", doc.json(Some(&doc.data_uri()), meshes, r#"[{"mesh":0}]"#))).unwrap();
        assert_near(&mesh.positions, &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    }

    #[test]
    fn a_missing_external_buffer_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let (json, _) = turned_triangle(|_| Some("model.bin".into()));
        let path = write(&dir, "model.gltf", json);
        let Err(Error::File { path: p, message, errno }) = load_mesh(&path) else { panic!("expected a file error") };
        assert_eq!(p, path);
        assert_eq!(message, "buffer 0 (\"model.bin\") is missing: cannot read the mesh: No such file or directory");
        assert_eq!(errno, Some(libc::ENOENT));
        let (json, _) = turned_triangle(|_| Some("https://example.com/model.bin".into()));
        assert!(error_of(&write(&dir, "remote.gltf", json)).contains("only files and data: URIs"));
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
            let json = json
                .replace(r#""byteLength":36}],"bufferViews""#, &format!(r#""byteLength":{length}}}],"bufferViews""#));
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
        let with_normals =
            format!("mtllib missing.mtl\no Quad\n{QUAD}vn 0 1 0\nusemtl Nothing\nf 1//1 2//1 3//1 4//1\n");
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
            ("v 1 2\nf 1 2 3\n", "not a readable OBJ file: position parse error"),
            ("v nan 0 0\nf 5 1 2\n", "mesh.positions[0]: must be finite"),
            ("v 1e30 0 0\nf 5 1 2\n", "mesh.positions[0]: must be finite and within"),
            ("l 1 2 3 4\n", "the file holds no triangles"),
        ];
        for (tail, expected) in cases {
            let message = error_of(&write(&dir, "bad.obj", format!("{QUAD}{tail}")));
            assert!(message.starts_with(expected), "{tail:?}: {message}");
        }
    }
}

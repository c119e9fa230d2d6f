//! glTF 2.0 (`.gltf` and binary `.glb`) read and write, after the Khronos
//! glTF 2.0 specification; the `gltf` crate parses and validates the JSON,
//! the GLB container, buffers and accessors are read here with every range
//! checked, so a bad file is an error naming what is wrong, never a panic.
//!
//! Reading: every primitive of every mesh of every node of the default
//! scene (the first scene when none is marked; the root nodes when there
//! are no scenes) becomes one [`Mesh`], named after its mesh (or node),
//! with the node's world transform (the hierarchy's matrices or TRS)
//! applied. `POSITION` is required; `NORMAL` and `TEXCOORD_0` (float or
//! normalised integers) are read when present; indices may be u8, u16,
//! u32 or absent (non-indexed). Only triangle primitives are accepted;
//! other modes, sparse accessors and a node reached twice (a cycle) are
//! refused with a message. Skins and morph targets are ignored.
//!
//! Texture coordinates: glTF puts the uv origin at the top left of the
//! image, OBJ, PLY, USD and pbrt at the bottom left, so `v` becomes
//! `1 − v` on read and on write: a uv names the same image point in every
//! format.
//!
//! Writing: one node and one mesh of one triangle primitive per input mesh
//! (polygons fan-triangulated by [`Mesh::triangulate`]; meshes without
//! faces are left out), `POSITION` (with min/max), `NORMAL` and
//! `TEXCOORD_0` as floats and `u32` indices, all in one buffer: embedded in
//! the `.gltf` as a base64 `data:` URI (one self-contained file), or the
//! `BIN` chunk of a `.glb`. Every primitive uses one default material
//! (readers such as trimesh keep `TEXCOORD_0` only with a material).
//! glTF is +Y up in metres: a set that declares
//! Z up is turned to Y up (`(x, y, z) → (x, z, −y)`) and one with
//! `meters_per_unit` is scaled to metres.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use glam::{Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};

use super::{Mesh, MeshSet, UpAxis};
use crate::util::float_fmt::push_float;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Reads a `.gltf` or `.glb` file (told apart by its first bytes).
pub fn read_gltf(path: &Path) -> Result<MeshSet> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read"))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    read_gltf_bytes(&bytes, dir).map_err(|e| anyhow!("{name}: {e:#}"))
}

/// Reads glTF or GLB bytes; external buffers are looked up in `dir`.
pub fn read_gltf_bytes(bytes: &[u8], dir: &Path) -> Result<MeshSet> {
    let (json, blob) = if bytes.starts_with(GLB_MAGIC) { split_glb(bytes)? } else { (bytes, None) };
    let doc = gltf::Gltf::from_slice(json).map_err(|e| anyhow!("invalid glTF: {e}"))?.document;
    let buffers = load_buffers(&doc, blob, dir)?;
    let mut set = MeshSet { meshes: Vec::new(), up_axis: Some(UpAxis::Y), meters_per_unit: Some(1.0) };
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut child = vec![false; doc.nodes().len()];
            for n in doc.nodes() {
                for c in n.children() {
                    child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let mut visited = vec![false; doc.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            bail!("node {} is reached twice: the node hierarchy is not a tree", node.index());
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            let name = mesh.name().or(node.name()).unwrap_or("").to_string();
            for prim in mesh.primitives() {
                let what = format!("mesh {} ('{name}') primitive {}", mesh.index(), prim.index());
                let mut m = primitive_mesh(&prim, &buffers).with_context(|| what.clone())?;
                m.name = name.clone();
                if world != Mat4::IDENTITY {
                    m.transform(&world);
                }
                set.meshes.push(m);
            }
        }
        let children: Vec<_> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(set)
}

/// The JSON and optional BIN chunks of a GLB file, every length checked.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>)> {
    let u32_at = |i: usize| bytes.get(i..i + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let (Some(version), Some(length)) = (u32_at(4), u32_at(8)) else {
        bail!("truncated GLB: {} bytes, the header needs 12", bytes.len());
    };
    if version != 2 {
        bail!("GLB version {version} is not supported (only 2)");
    }
    let length = length as usize;
    if length > bytes.len() {
        bail!("truncated GLB: the header says {length} bytes, the file has {}", bytes.len());
    }
    let bytes = &bytes[..length];
    let mut chunks = Vec::new();
    let mut pos = 12usize;
    while pos < length && chunks.len() < 2 {
        let (Some(len), Some(ty)) = (u32_at(pos), u32_at(pos + 4)) else {
            bail!("truncated GLB: chunk header at byte {pos} is cut off");
        };
        let start = pos + 8;
        let end = start.checked_add(len as usize).filter(|&e| e <= length);
        let Some(end) = end else {
            bail!("truncated GLB: chunk at byte {pos} says {len} bytes, only {} remain", length - start);
        };
        chunks.push((ty, &bytes[start..end]));
        pos = end;
    }
    match chunks.as_slice() {
        [(CHUNK_JSON, json)] => Ok((json, None)),
        [(CHUNK_JSON, json), (CHUNK_BIN, bin), ..] => Ok((json, Some(bin))),
        [(CHUNK_JSON, json), ..] => Ok((json, None)),
        _ => bail!("GLB does not start with a JSON chunk"),
    }
}

/// Every buffer's bytes: the GLB `BIN` chunk, a `data:` URI or a file
/// beside the glTF; each at least its declared `byteLength`.
fn load_buffers(doc: &gltf::Document, blob: Option<&[u8]>, dir: &Path) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => {
                blob.ok_or_else(|| anyhow!("buffer {i} refers to the GLB BIN chunk, which is missing"))?.to_vec()
            }
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) =
                    uri.split_once(";base64,").ok_or_else(|| anyhow!("buffer {i}: data URI is not base64"))?;
                base64_decode(payload).ok_or_else(|| anyhow!("buffer {i}: bad base64 in its data URI"))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let file = dir.join(percent_decode(uri));
                std::fs::read(&file).map_err(|e| anyhow!("buffer {i} ('{uri}'): cannot read {}: {e}", file.display()))?
            }
        };
        if data.len() < buffer.length() {
            bail!("buffer {i} has {} bytes, its byteLength says {}", data.len(), buffer.length());
        }
        out.push(data);
    }
    Ok(out)
}

/// One triangle primitive in its node's space.
fn primitive_mesh(prim: &gltf::Primitive, buffers: &[Vec<u8>]) -> Result<Mesh> {
    if prim.mode() != Mode::Triangles {
        bail!("mode {:?} is not supported (only triangles)", prim.mode());
    }
    let pos = prim.get(&Semantic::Positions).ok_or_else(|| anyhow!("no POSITION attribute"))?;
    let positions: Vec<Vec3> = read_floats(&pos, 3, buffers)?.chunks_exact(3).map(Vec3::from_slice).collect();
    let nv = positions.len();
    let attr = |sem: Semantic, dims: usize| -> Result<Vec<f32>> {
        let Some(acc) = prim.get(&sem) else { return Ok(Vec::new()) };
        let v = read_floats(&acc, dims, buffers).with_context(|| format!("{sem:?}"))?;
        if v.len() != dims * nv {
            bail!("{sem:?} has {} elements for {nv} positions", v.len() / dims);
        }
        Ok(v)
    };
    let normals = attr(Semantic::Normals, 3)?.chunks_exact(3).map(Vec3::from_slice).collect();
    let uvs = attr(Semantic::TexCoords(0), 2)?.chunks_exact(2).map(|t| [t[0], 1.0 - t[1]]).collect();
    let indices = match prim.indices() {
        Some(acc) => read_indices(&acc, buffers)?,
        None => (0..nv as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        bail!("{} indices is not a whole number of triangles", indices.len());
    }
    if let Some((k, &i)) = indices.iter().enumerate().find(|(_, &i)| i as usize >= nv) {
        bail!("index {i} (entry {k}) out of range: {nv} vertices");
    }
    Ok(Mesh { positions, normals, uvs, face_sizes: vec![3; indices.len() / 3], indices, ..Mesh::default() })
}

/// Where an accessor's elements lie: the bytes of its view from the
/// accessor's offset, the stride, and the count.
struct Elements<'b> {
    data: &'b [u8],
    stride: usize,
    count: usize,
    component: DataType,
    dims: usize,
}

impl Elements<'_> {
    /// The bytes of component `c` of element `i` (in range by construction).
    fn component(&self, i: usize, c: usize) -> &[u8] {
        let size = self.component.size();
        let at = i * self.stride + c * size;
        &self.data[at..at + size]
    }
}

fn dims_of(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Checks an accessor's ranges against its view and buffer.
fn elements<'b>(acc: &gltf::Accessor, buffers: &'b [Vec<u8>]) -> Result<Elements<'b>> {
    let i = acc.index();
    if acc.sparse().is_some() {
        bail!("accessor {i} is sparse, which is not supported");
    }
    let view = acc.view().ok_or_else(|| anyhow!("accessor {i} has no buffer view"))?;
    let (component, dims, count) = (acc.data_type(), dims_of(acc.dimensions()), acc.count());
    let elem = component.size() * dims;
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        bail!("buffer view {} has stride {stride}, less than the {elem}-byte elements of accessor {i}", view.index());
    }
    let buffer = &buffers[view.buffer().index()];
    let view_end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
    let Some(view_end) = view_end else {
        bail!("buffer view {} runs past the end of buffer {} ({} bytes)", view.index(), view.buffer().index(), buffer.len());
    };
    let view_bytes = &buffer[view.offset()..view_end];
    let need = match count {
        0 => Some(acc.offset()),
        n => (n - 1).checked_mul(stride).and_then(|b| b.checked_add(elem)).and_then(|b| b.checked_add(acc.offset())),
    };
    match need {
        Some(need) if need <= view_bytes.len() => {}
        _ => bail!("accessor {i} ({count} elements) runs past the end of buffer view {}", view.index()),
    }
    Ok(Elements { data: &view_bytes[acc.offset()..], stride, count, component, dims })
}

/// An accessor of `dims`-component float (or normalised integer) elements,
/// flattened.
fn read_floats(acc: &gltf::Accessor, dims: usize, buffers: &[Vec<u8>]) -> Result<Vec<f32>> {
    let e = elements(acc, buffers)?;
    if e.dims != dims {
        bail!("accessor {} has {} components per element, {dims} expected", acc.index(), e.dims);
    }
    if e.component != DataType::F32 && !acc.normalized() {
        bail!("accessor {} holds {:?} values that are not normalised", acc.index(), e.component);
    }
    let mut out = Vec::with_capacity(e.count * dims);
    for i in 0..e.count {
        for c in 0..dims {
            let b = e.component(i, c);
            out.push(match e.component {
                DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                DataType::U8 => b[0] as f32 / 255.0,
                DataType::I8 => (b[0] as i8 as f32 / 127.0).max(-1.0),
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                DataType::I16 => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
                DataType::U32 => bail!("accessor {} holds normalised u32 values, which glTF forbids", acc.index()),
            });
        }
    }
    Ok(out)
}

/// An index accessor (scalar u8, u16 or u32).
fn read_indices(acc: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<Vec<u32>> {
    let e = elements(acc, buffers)?;
    if e.dims != 1 {
        bail!("index accessor {} is not scalar", acc.index());
    }
    (0..e.count)
        .map(|i| {
            let b = e.component(i, 0);
            Ok(match e.component {
                DataType::U8 => b[0] as u32,
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                other => bail!("index accessor {} holds {other:?} values (u8, u16 or u32 expected)", acc.index()),
            })
        })
        .collect()
}

/// Writes `set` as `.gltf` (embedded buffer) or, with `binary`, `.glb`.
pub fn write_gltf(path: &Path, set: &MeshSet, binary: bool) -> Result<()> {
    let bytes = gltf_bytes(set, binary)?;
    std::fs::write(path, bytes).with_context(|| format!("{}: cannot write", path.display()))
}

/// The transform from the set's space into glTF's (+Y up, metres).
fn to_gltf_space(set: &MeshSet) -> Mat4 {
    let mut m = Mat4::IDENTITY;
    if set.up_axis == Some(UpAxis::Z) {
        m = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    }
    match set.meters_per_unit {
        Some(s) if s != 1.0 => Mat4::from_scale(Vec3::splat(s as f32)) * m,
        _ => m,
    }
}

/// The file bytes of `set` as glTF JSON or GLB.
pub fn gltf_bytes(set: &MeshSet, binary: bool) -> Result<Vec<u8>> {
    let space = to_gltf_space(set);
    let mut w = Writer::default();
    for mesh in &set.meshes {
        if mesh.triangle_count() == 0 || mesh.positions.is_empty() {
            continue;
        }
        mesh.validate().map_err(|e| anyhow!("mesh '{}': {e}", mesh.name))?;
        if space == Mat4::IDENTITY {
            w.add_mesh(mesh)?;
        } else {
            let mut m = mesh.clone();
            m.transform(&space);
            w.add_mesh(&m)?;
        }
    }
    let buffer = if binary {
        format!("{{\"byteLength\":{}}}", w.bin.len())
    } else {
        format!("{{\"byteLength\":{},\"uri\":\"data:application/octet-stream;base64,{}\"}}", w.bin.len(), base64_encode(&w.bin))
    };
    let nodes: Vec<String> = (0..w.meshes.len()).map(|i| i.to_string()).collect();
    let json = format!(
        "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"pbrt-rs\"}},\"scene\":0,\"scenes\":[{{\"nodes\":[{}]}}],\
\"nodes\":[{}],\"meshes\":[{}],\"materials\":[{{\"name\":\"default\"}}],\"accessors\":[{}],\"bufferViews\":[{}],\"buffers\":[{buffer}]}}",
        nodes.join(","),
        w.nodes.join(","),
        w.meshes.join(","),
        w.accessors.join(","),
        w.views.join(","),
    );
    // An empty set has no buffer data; glTF forbids a zero-length buffer.
    let json = if w.bin.is_empty() { json.replace(&format!(",\"buffers\":[{buffer}]"), "") } else { json };
    Ok(if binary { glb(json.into_bytes(), w.bin) } else { json.into_bytes() })
}

/// The parts of the file being built.
#[derive(Default)]
struct Writer {
    bin: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
    meshes: Vec<String>,
    nodes: Vec<String>,
}

impl Writer {
    /// Appends a buffer view with `bytes` and an accessor over it; returns
    /// the accessor's index.
    fn push(&mut self, bytes: &[u8], target: u32, accessor_fields: String) -> usize {
        let view = self.views.len();
        self.views.push(format!(
            "{{\"buffer\":0,\"byteOffset\":{},\"byteLength\":{},\"target\":{target}}}",
            self.bin.len(),
            bytes.len()
        ));
        self.bin.extend_from_slice(bytes);
        self.accessors.push(format!("{{\"bufferView\":{view},{accessor_fields}}}"));
        self.accessors.len() - 1
    }

    fn push_floats(&mut self, values: &[f32], dims: usize, min_max: bool) -> Result<usize> {
        if values.iter().any(|v| !v.is_finite()) {
            bail!("non-finite value (glTF needs finite numbers)");
        }
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let ty = ["", "SCALAR", "VEC2", "VEC3", "VEC4"][dims];
        let mut fields = format!("\"componentType\":5126,\"count\":{},\"type\":\"{ty}\"", values.len() / dims);
        if min_max {
            let mut lo = vec![f32::INFINITY; dims];
            let mut hi = vec![f32::NEG_INFINITY; dims];
            for row in values.chunks_exact(dims) {
                for c in 0..dims {
                    lo[c] = lo[c].min(row[c]);
                    hi[c] = hi[c].max(row[c]);
                }
            }
            let _ = write!(fields, ",\"min\":{},\"max\":{}", json_floats(&lo), json_floats(&hi));
        }
        Ok(self.push(&bytes, 34962, fields))
    }

    fn add_mesh(&mut self, mesh: &Mesh) -> Result<()> {
        let p: Vec<f32> = mesh.positions.iter().flat_map(|v| v.to_array()).collect();
        let mut attrs = format!("\"POSITION\":{}", self.push_floats(&p, 3, true)?);
        if !mesh.normals.is_empty() {
            let n: Vec<f32> = mesh.normals.iter().flat_map(|v| v.to_array()).collect();
            let _ = write!(attrs, ",\"NORMAL\":{}", self.push_floats(&n, 3, false)?);
        }
        if !mesh.uvs.is_empty() {
            let t: Vec<f32> = mesh.uvs.iter().flat_map(|t| [t[0], 1.0 - t[1]]).collect();
            let _ = write!(attrs, ",\"TEXCOORD_0\":{}", self.push_floats(&t, 2, false)?);
        }
        let tris = mesh.triangulate();
        let bytes: Vec<u8> = tris.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
        let fields = format!("\"componentType\":5125,\"count\":{},\"type\":\"SCALAR\"", tris.len() * 3);
        let indices = self.push(&bytes, 34963, fields);
        let k = self.meshes.len();
        let name = json_string(&mesh.name);
        self.meshes.push(format!(
            "{{\"name\":{name},\"primitives\":[{{\"attributes\":{{{attrs}}},\"indices\":{indices},\"material\":0,\"mode\":4}}]}}"
        ));
        self.nodes.push(format!("{{\"name\":{name},\"mesh\":{k}}}"));
        Ok(())
    }
}

fn json_floats(v: &[f32]) -> String {
    let mut s = String::from("[");
    for (i, &x) in v.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        push_float(&mut s, x);
    }
    s.push(']');
    s
}

/// `s` as a JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A GLB container: header, JSON chunk padded with spaces, BIN chunk
/// padded with zeros (each to 4 bytes).
fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    out
}

const BASE64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with `=` padding (RFC 4648 §4).
fn base64_encode(data: &[u8]) -> String {
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(BASE64[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Decodes base64 (padding optional); `None` on a character outside the
/// alphabet.
fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes().filter(|c| !c.is_ascii_whitespace()) {
        if c == b'=' {
            break;
        }
        let v = BASE64.iter().position(|&b| b == c)? as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// `%XX` escapes of a URI decoded (glTF URIs are percent-encoded).
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        // RFC 4648 §10 test vectors.
        for (plain, coded) in
            [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")]
        {
            assert_eq!(base64_encode(plain.as_bytes()), coded);
            assert_eq!(base64_decode(coded).unwrap(), plain.as_bytes());
        }
        assert!(base64_decode("Zm9*").is_none());
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("x%2"), "x%2");
    }
}

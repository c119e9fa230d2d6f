//! PLY reading into the general [`Mesh`]: ASCII and both binary byte
//! orders, gzip-compressed or not (detected by the gzip magic bytes, as
//! zlib's `gzopen` under pbrt-v4's patched rply does), any scalar types,
//! list properties with any integer count and index types.
//!
//! What is read follows pbrt-v4's `TriQuadMesh::ReadPly`
//! (`util/mesh.cpp`): `vertex` `x y z`, `nx ny nz` (all three or none), a
//! texture coordinate pair from the first of `u v`, `s t`,
//! `texture_u texture_v`, `texture_s texture_t` present; `face`
//! `vertex_indices` (we also take `vertex_index`, which some exporters
//! write) and optional scalar `face_indices`. Elements in any order; other
//! elements and properties are skipped and named in [`PlyData::notes`].
//! Faces with fewer than 3 vertices are dropped with a note (the `Mesh`
//! invariant); every other polygon is kept.
//!
//! # Speed
//! The body streams through one refilled buffer (1 MiB), so memory is the
//! mesh plus the buffer. Binary elements whose properties are all scalars
//! are converted record by record from a precomputed list of (offset, type,
//! destination) without a per-value branch on the property's role; lists
//! (faces) are walked in place from the buffer and their indices converted
//! in bulk. See `examples/ply_bench.rs` for the measured rate.
//!
//! # Hostile input
//! Nothing a file says is trusted for allocation: reservations are capped
//! by what the rest of the file could hold; a list longer than 256 MiB is an
//! error; every index is checked against the vertex count before the mesh
//! is returned. A truncated body names the element and the instance where
//! it ends.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

use glam::Vec3;

use super::header::{parse_header, ElementDef, PlyHeader, PropertyKind, ScalarType, MAX_HEADER_BYTES};
use super::{PlyError, PlyFormat};
use crate::mesh::Mesh;

/// Buffer size for the body.
const BUFFER_BYTES: usize = 1 << 20;
/// One element instance (a face with its list) may be at most this long.
const MAX_INSTANCE_BYTES: usize = 256 << 20;
/// The longest ASCII word accepted.
const MAX_TOKEN_BYTES: usize = 1 << 16;

/// A PLY file read into a general mesh.
#[derive(Clone, Debug)]
pub struct PlyData {
    /// Every face of 3 or more vertices, in file order.
    pub mesh: Mesh,
    pub header: PlyHeader,
    /// What was read but not used (extra elements and properties, faces of
    /// fewer than 3 vertices), one sentence each, for the caller to print
    /// or not.
    pub notes: Vec<String>,
}

/// Reads the PLY file `path` (gzip-compressed or not).
pub fn read_ply(path: &Path) -> Result<PlyData, PlyError> {
    let name = path.display().to_string();
    let file = File::open(path).map_err(|e| PlyError::io(&name, e))?;
    let size = file.metadata().ok().map(|m| m.len());
    read_ply_from(&name, file, size)
}

/// Reads a PLY file held in memory; `name` is used in messages.
pub fn read_ply_bytes(name: &str, bytes: &[u8]) -> Result<PlyData, PlyError> {
    read_ply_from(name, bytes, Some(bytes.len() as u64))
}

/// Reads a PLY file from `reader`; `size` is its length in bytes when
/// known (it bounds what the header may make us reserve). `name` is used
/// in messages.
pub fn read_ply_from<R: Read>(name: &str, reader: R, size: Option<u64>) -> Result<PlyData, PlyError> {
    let mut input = Input::open(Box::new(reader), size).map_err(|e| PlyError::io(name, e))?;
    let header = read_header(&mut input).map_err(|e| e.named(name))?;
    let mut notes = Vec::new();
    let plan = Plan::new(&header, &mut notes).map_err(|m| PlyError::format(name, m))?;
    let mut out = Output::default();
    read_body(&mut input, &header, &plan, &mut out).map_err(|e| e.named(name))?;
    let mesh = out.finish(&plan, &mut notes).map_err(|m| PlyError::format(name, m))?;
    Ok(PlyData { mesh, header, notes })
}

// ---------------------------------------------------------------- input

/// The byte source with its refilled buffer.
struct Input<'a> {
    src: Box<dyn Read + 'a>,
    buf: Vec<u8>,
    pos: usize,
    end: usize,
    eof: bool,
    /// Bytes of the source not yet in `buf`, when known (uncompressed).
    unread: Option<u64>,
}

impl<'a> Input<'a> {
    /// Wraps `src`, switching to a gzip decoder when it starts with the
    /// gzip magic bytes.
    fn open(src: Box<dyn Read + 'a>, size: Option<u64>) -> io::Result<Input<'a>> {
        let mut input =
            Input { src, buf: vec![0; BUFFER_BYTES], pos: 0, end: 0, eof: false, unread: size };
        input.fill(2)?;
        if input.available().starts_with(&[0x1f, 0x8b]) {
            let head = input.buf[input.pos..input.end].to_vec();
            let rest = std::mem::replace(&mut input.src, Box::new(io::empty()));
            let gz = flate2::read::MultiGzDecoder::new(io::Cursor::new(head).chain(rest));
            return Ok(Input { src: Box::new(gz), buf: vec![0; BUFFER_BYTES], pos: 0, end: 0, eof: false, unread: None });
        }
        Ok(input)
    }

    #[inline]
    fn available(&self) -> &[u8] {
        &self.buf[self.pos..self.end]
    }

    #[inline]
    fn consume(&mut self, n: usize) {
        self.pos += n;
    }

    /// Bytes left in the whole input, when known.
    fn remaining(&self) -> Option<u64> {
        self.unread.map(|u| u + (self.end - self.pos) as u64)
    }

    /// Makes at least `n` bytes available unless the input ends first;
    /// `Ok(false)` when it does. Reads as much as the buffer holds.
    fn fill(&mut self, n: usize) -> io::Result<bool> {
        if self.end - self.pos >= n {
            return Ok(true);
        }
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.end -= self.pos;
            self.pos = 0;
        }
        if self.buf.len() < n {
            let len = n.max(2 * self.buf.len());
            self.buf.resize(len, 0);
        }
        while self.end < n && !self.eof {
            match self.src.read(&mut self.buf[self.end..]) {
                Ok(0) => self.eof = true,
                Ok(k) => {
                    self.end += k;
                    if let Some(u) = self.unread.as_mut() {
                        *u = u.saturating_sub(k as u64);
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        Ok(self.end >= n)
    }

    /// The next line, without its `\n`; `None` at the end of the input.
    /// A line longer than `max` bytes is an error.
    fn line(&mut self, max: usize) -> Result<Option<&[u8]>, ReadError> {
        let mut scanned = 0;
        loop {
            let avail = self.available();
            if let Some(k) = avail[scanned..].iter().position(|&b| b == b'\n') {
                let start = self.pos;
                self.pos += scanned + k + 1;
                return Ok(Some(&self.buf[start..start + scanned + k]));
            }
            scanned = avail.len();
            if scanned > max {
                return Err(ReadError::Format(format!("bad header: no end_header line in the first {max} bytes")));
            }
            if !self.fill(scanned + 1)? {
                if scanned == 0 {
                    return Ok(None);
                }
                let start = self.pos;
                self.pos = self.end;
                return Ok(Some(&self.buf[start..start + scanned]));
            }
        }
    }

    /// The next blank-separated word; `None` at the end of the input.
    fn token(&mut self) -> Result<Option<&[u8]>, ReadError> {
        loop {
            let avail = self.available();
            match avail.iter().position(|b| !b.is_ascii_whitespace()) {
                Some(s) => {
                    self.pos += s;
                    break;
                }
                None => {
                    self.pos = self.end;
                    if !self.fill(1)? {
                        return Ok(None);
                    }
                }
            }
        }
        let mut scanned = 0;
        loop {
            let avail = self.available();
            if let Some(k) = avail[scanned..].iter().position(|b| b.is_ascii_whitespace()) {
                let start = self.pos;
                self.pos += scanned + k;
                return Ok(Some(&self.buf[start..start + scanned + k]));
            }
            scanned = avail.len();
            if scanned > MAX_TOKEN_BYTES {
                return Err(ReadError::Format(format!("a word longer than {MAX_TOKEN_BYTES} bytes")));
            }
            if !self.fill(scanned + 1)? {
                let start = self.pos;
                self.pos = self.end;
                return Ok(Some(&self.buf[start..start + scanned]));
            }
        }
    }
}

/// A failure reading the header or body, before the file's name is added.
enum ReadError {
    Io(io::Error),
    Format(String),
}

impl ReadError {
    /// The error as a [`PlyError`] naming the file.
    fn named(self, name: &str) -> PlyError {
        match self {
            ReadError::Io(e) => PlyError::io(name, e),
            ReadError::Format(m) => PlyError::format(name, m),
        }
    }
}

impl From<io::Error> for ReadError {
    fn from(e: io::Error) -> ReadError {
        ReadError::Io(e)
    }
}

impl From<String> for ReadError {
    fn from(m: String) -> ReadError {
        ReadError::Format(m)
    }
}

/// Reads the header lines through `end_header` and parses them.
fn read_header(input: &mut Input) -> Result<PlyHeader, ReadError> {
    input.fill(4)?;
    let magic = input.available();
    if !(magic.starts_with(b"ply\n") || magic.starts_with(b"ply\r")) {
        return Err(ReadError::Format("not a PLY file (it does not start with \"ply\")".to_string()));
    }
    let mut text = String::new();
    loop {
        let Some(line) = input.line(MAX_HEADER_BYTES)? else {
            return Err(ReadError::Format("bad header: the file ends before end_header".to_string()));
        };
        let line = String::from_utf8_lossy(line);
        let done = line.trim() == "end_header";
        text.push_str(&line);
        text.push('\n');
        if done {
            break;
        }
        if text.len() > MAX_HEADER_BYTES {
            return Err(ReadError::Format(format!("bad header: no end_header line in the first {MAX_HEADER_BYTES} bytes")));
        }
    }
    parse_header(&text).map_err(ReadError::Format)
}

// ----------------------------------------------------------------- plan

/// Where a property's values go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dest {
    Ignore,
    /// Vertex value slot: 0–2 position, 3–5 normal, 6–7 uv.
    Slot(usize),
    VertexIndices,
    FaceIndex,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Vertex,
    Face,
    Skip,
}

/// What to do with each element and property.
struct Plan {
    roles: Vec<Role>,
    /// Per element, per property.
    dests: Vec<Vec<Dest>>,
    has_normals: bool,
    has_uvs: bool,
    has_face_indices: bool,
    /// The index type of `vertex_indices` is signed (for messages).
    signed_indices: bool,
}

/// The uv name pairs pbrt-v4 tries, in its order.
const UV_NAMES: [(&str, &str); 4] = [("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")];

impl Plan {
    fn new(header: &PlyHeader, notes: &mut Vec<String>) -> Result<Plan, String> {
        let vertex = header.elements.iter().position(|e| e.name == "vertex");
        let face = header.elements.iter().position(|e| e.name == "face");
        let (Some(vi), Some(fi)) = (vertex, face) else {
            return Err("PLY file is invalid! No face/vertex elements found!".to_string());
        };
        let (ve, fe) = (&header.elements[vi], &header.elements[fi]);
        if ve.count == 0 || fe.count == 0 {
            return Err("PLY file is invalid! No face/vertex elements found!".to_string());
        }
        let mut plan = Plan {
            roles: vec![Role::Skip; header.elements.len()],
            dests: header.elements.iter().map(|e| vec![Dest::Ignore; e.properties.len()]).collect(),
            has_normals: false,
            has_uvs: false,
            has_face_indices: false,
            signed_indices: false,
        };
        plan.roles[vi] = Role::Vertex;
        plan.roles[fi] = Role::Face;
        plan.plan_vertex(ve, vi)?;
        plan.plan_face(fe, fi)?;
        for (i, e) in header.elements.iter().enumerate() {
            if plan.roles[i] == Role::Skip {
                notes.push(format!("element \"{}\" ({} instances) ignored", e.name, e.count));
                continue;
            }
            for (p, d) in e.properties.iter().zip(&plan.dests[i]) {
                if *d == Dest::Ignore {
                    notes.push(format!("{} property \"{}\" ignored", e.name, p.name));
                }
            }
        }
        Ok(plan)
    }

    fn plan_vertex(&mut self, e: &ElementDef, ei: usize) -> Result<(), String> {
        let assign = |plan: &mut Plan, name: &str, slot: usize| -> Result<bool, String> {
            let Some((pi, p)) = e.property(name) else { return Ok(false) };
            if let PropertyKind::List { .. } = p.kind {
                return Err(format!("vertex property \"{name}\" is a list"));
            }
            plan.dests[ei][pi] = Dest::Slot(slot);
            Ok(true)
        };
        let mut xyz = true;
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            xyz &= assign(self, name, k)?;
        }
        if !xyz {
            return Err("Vertex coordinate property not found!".to_string());
        }
        if ["nx", "ny", "nz"].iter().all(|n| e.property(n).is_some()) {
            for (k, name) in ["nx", "ny", "nz"].iter().enumerate() {
                assign(self, name, 3 + k)?;
            }
            self.has_normals = true;
        }
        if let Some((u, v)) = UV_NAMES.iter().find(|(u, v)| e.property(u).is_some() && e.property(v).is_some()) {
            assign(self, u, 6)?;
            assign(self, v, 7)?;
            self.has_uvs = true;
        }
        Ok(())
    }

    fn plan_face(&mut self, e: &ElementDef, ei: usize) -> Result<(), String> {
        let Some((pi, p)) = e.property("vertex_indices").or_else(|| e.property("vertex_index")) else {
            return Err("vertex indices not found in PLY file".to_string());
        };
        match p.kind {
            PropertyKind::List { item, .. } if item.is_integer() => self.signed_indices = item.is_signed(),
            PropertyKind::List { .. } => return Err(format!("face property \"{}\" has a non-integer index type", p.name)),
            PropertyKind::Scalar(_) => return Err(format!("face property \"{}\" is not a list", p.name)),
        }
        self.dests[ei][pi] = Dest::VertexIndices;
        if let Some((pi, p)) = e.property("face_indices") {
            if let PropertyKind::Scalar(_) = p.kind {
                self.dests[ei][pi] = Dest::FaceIndex;
                self.has_face_indices = true;
            }
        }
        Ok(())
    }
}

// --------------------------------------------------------------- output

/// The mesh being filled.
#[derive(Default)]
struct Output {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<[f32; 2]>,
    face_sizes: Vec<u32>,
    indices: Vec<u32>,
    face_indices: Vec<i32>,
    /// Faces of 0, 1 or 2 vertices dropped.
    short_faces: u64,
}

impl Output {
    /// Reserves for `count` vertices, no more than the rest of the input
    /// could hold at `min_bytes` each.
    fn reserve_vertices(&mut self, plan: &Plan, count: u64, min_bytes: usize, remaining: Option<u64>) {
        let n = plausible(count, min_bytes, remaining);
        self.positions.reserve_exact(n);
        if plan.has_normals {
            self.normals.reserve_exact(n);
        }
        if plan.has_uvs {
            self.uvs.reserve_exact(n);
        }
    }

    fn reserve_faces(&mut self, plan: &Plan, count: u64, min_bytes: usize, remaining: Option<u64>) {
        let n = plausible(count, min_bytes, remaining);
        self.face_sizes.reserve_exact(n);
        self.indices.reserve(3 * n);
        if plan.has_face_indices {
            self.face_indices.reserve_exact(n);
        }
    }

    #[inline]
    fn push_vertex(&mut self, v: &[f32; 8], plan: &Plan) {
        self.positions.push(Vec3::new(v[0], v[1], v[2]));
        if plan.has_normals {
            self.normals.push(Vec3::new(v[3], v[4], v[5]));
        }
        if plan.has_uvs {
            self.uvs.push([v[6], v[7]]);
        }
    }

    /// Checks the indices and returns the mesh.
    fn finish(self, plan: &Plan, notes: &mut Vec<String>) -> Result<Mesh, String> {
        let nv = self.positions.len();
        if self.indices.iter().copied().max().is_some_and(|m| m as usize >= nv) {
            let (k, &bad) = self.indices.iter().enumerate().find(|(_, &i)| i as usize >= nv).unwrap_or((0, &0));
            let face = face_of_index(&self.face_sizes, k);
            let shown = if plan.signed_indices { (bad as i32).to_string() } else { bad.to_string() };
            return Err(format!("vertex index {shown} in face {face} is out of bounds! Valid range is [0..{nv})"));
        }
        if self.short_faces > 0 {
            notes.push(format!("{} faces with fewer than 3 vertices ignored", self.short_faces));
        }
        Ok(Mesh {
            name: String::new(),
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            face_sizes: self.face_sizes,
            indices: self.indices,
            face_indices: self.face_indices,
        })
    }
}

/// The face (counting kept faces) that index entry `k` belongs to.
fn face_of_index(face_sizes: &[u32], k: usize) -> usize {
    let mut start = 0usize;
    for (f, &n) in face_sizes.iter().enumerate() {
        start += n as usize;
        if k < start {
            return f;
        }
    }
    face_sizes.len()
}

/// How many of `count` instances of at least `min_bytes` each the rest
/// of the input could hold (unknown size: a modest start, Vec grows).
fn plausible(count: u64, min_bytes: usize, remaining: Option<u64>) -> usize {
    let cap = match remaining {
        Some(r) => r / min_bytes.max(1) as u64 + 1,
        None => 1 << 16,
    };
    count.min(cap).min(usize::MAX as u64 / 64) as usize
}

// ----------------------------------------------------------- body: common

fn read_body(input: &mut Input, header: &PlyHeader, plan: &Plan, out: &mut Output) -> Result<(), ReadError> {
    let be = header.format == PlyFormat::BinaryBigEndian;
    for (ei, e) in header.elements.iter().enumerate() {
        if e.properties.is_empty() {
            // Instances of nothing take no bytes (and no time).
            continue;
        }
        let dests = &plan.dests[ei];
        let result = match (header.format, plan.roles[ei]) {
            (PlyFormat::Ascii, role) => read_ascii_element(input, e, dests, role, plan, out),
            (_, Role::Vertex) => match e.fixed_stride() {
                Some(stride) => read_fixed_vertices(input, e, stride, dests, be, plan, out),
                None => read_binary_element(input, e, dests, be, Role::Vertex, plan, out),
            },
            (_, Role::Skip) if e.fixed_stride().is_some() => skip_fixed(input, e),
            (_, Role::Face) if is_common_face_layout(e, dests) => match be {
                false => read_common_faces::<false>(input, e, plan, out),
                true => read_common_faces::<true>(input, e, plan, out),
            },
            (_, role) => read_binary_element(input, e, dests, be, role, plan, out),
        };
        result.map_err(|err| match err {
            InstanceError::Truncated(i) => ReadError::Format(format!(
                "the file is truncated: it ends in element \"{}\" instance {} of {}",
                e.name, i, e.count
            )),
            InstanceError::Bad(i, m) => {
                ReadError::Format(format!("element \"{}\" instance {}: {}", e.name, i, m))
            }
            InstanceError::Io(err) => ReadError::Io(err),
        })?;
    }
    Ok(())
}

/// Why an element could not be read; instance numbers are 0-based.
enum InstanceError {
    Truncated(u64),
    Bad(u64, String),
    Io(io::Error),
}

impl From<io::Error> for InstanceError {
    fn from(e: io::Error) -> InstanceError {
        InstanceError::Io(e)
    }
}

// ----------------------------------------------------------- body: binary

/// A scalar of type `t` at the start of `b` as `f64`.
#[inline(always)]
fn get_f64(t: ScalarType, b: &[u8], be: bool) -> f64 {
    macro_rules! num {
        ($ty:ty, $n:expr) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            if be {
                <$ty>::from_be_bytes(a)
            } else {
                <$ty>::from_le_bytes(a)
            }
        }};
    }
    match t {
        ScalarType::I8 => b[0] as i8 as f64,
        ScalarType::U8 => b[0] as f64,
        ScalarType::I16 => num!(i16, 2) as f64,
        ScalarType::U16 => num!(u16, 2) as f64,
        ScalarType::I32 => num!(i32, 4) as f64,
        ScalarType::U32 => num!(u32, 4) as f64,
        ScalarType::F32 => num!(f32, 4) as f64,
        ScalarType::F64 => num!(f64, 8),
    }
}

/// A scalar as `f32` (a `float` directly, others through `f64` as rply's
/// `double` does).
#[inline(always)]
fn get_f32(t: ScalarType, b: &[u8], be: bool) -> f32 {
    if t == ScalarType::F32 {
        let a = [b[0], b[1], b[2], b[3]];
        if be {
            f32::from_be_bytes(a)
        } else {
            f32::from_le_bytes(a)
        }
    } else {
        get_f64(t, b, be) as f32
    }
}

/// An integer scalar as `i64` (floats truncate toward zero, saturating).
#[inline(always)]
fn get_i64(t: ScalarType, b: &[u8], be: bool) -> i64 {
    match t {
        ScalarType::F32 | ScalarType::F64 => get_f64(t, b, be) as i64,
        ScalarType::U8 => b[0] as i64,
        ScalarType::I8 => b[0] as i8 as i64,
        _ => get_f64(t, b, be) as i64,
    }
}

/// Converts a binary list of `count` vertex indices of type `t`.
fn push_indices(t: ScalarType, items: &[u8], be: bool, out: &mut Vec<u32>) {
    match (t, be) {
        (ScalarType::I32 | ScalarType::U32, false) => {
            out.extend(items.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])))
        }
        (ScalarType::I32 | ScalarType::U32, true) => {
            out.extend(items.chunks_exact(4).map(|c| u32::from_be_bytes([c[0], c[1], c[2], c[3]])))
        }
        _ => out.extend(items.chunks_exact(t.size()).map(|c| get_i64(t, c, be) as u32)),
    }
}

/// Elements whose properties are all scalars: whole records at a time.
fn read_fixed_vertices(
    input: &mut Input,
    e: &ElementDef,
    stride: usize,
    dests: &[Dest],
    be: bool,
    plan: &Plan,
    out: &mut Output,
) -> Result<(), InstanceError> {
    out.reserve_vertices(plan, e.count, stride, input.remaining());
    // (offset in the record, type) of each slot we fill.
    let mut slots = [(0usize, ScalarType::F32); 8];
    let mut offset = 0;
    for (p, d) in e.properties.iter().zip(dests) {
        if let PropertyKind::Scalar(t) = p.kind {
            if let Dest::Slot(s) = *d {
                slots[s] = (offset, t);
            }
            offset += t.size();
        }
    }
    let all_f32 = e.properties.iter().zip(dests).all(|(p, d)| {
        !matches!(d, Dest::Slot(_)) || p.kind == PropertyKind::Scalar(ScalarType::F32)
    });
    let mut done = 0u64;
    while done < e.count {
        if !input.fill(stride)? {
            return Err(InstanceError::Truncated(done));
        }
        let avail = input.available();
        let k = ((avail.len() / stride) as u64).min(e.count - done) as usize;
        let records = &avail[..k * stride];
        // One monomorphic conversion per layout, so that the inner loops
        // carry no branch on the type or the byte order.
        match (all_f32, be) {
            (true, false) => convert_records(records, stride, &slots, plan, out, |r, (o, _)| {
                f32::from_le_bytes([r[o], r[o + 1], r[o + 2], r[o + 3]])
            }),
            (true, true) => convert_records(records, stride, &slots, plan, out, |r, (o, _)| {
                f32::from_be_bytes([r[o], r[o + 1], r[o + 2], r[o + 3]])
            }),
            (false, _) => convert_records(records, stride, &slots, plan, out, |r, (o, t)| get_f32(t, &r[o..], be)),
        }
        input.consume(k * stride);
        done += k as u64;
    }
    Ok(())
}

/// Converts whole vertex records, one output array at a time (each pass
/// reads the buffered records again from cache, and `extend` over an
/// exact-size iterator writes without a capacity check per vertex).
#[inline(always)]
fn convert_records(
    records: &[u8],
    stride: usize,
    slots: &[(usize, ScalarType); 8],
    plan: &Plan,
    out: &mut Output,
    get: impl Fn(&[u8], (usize, ScalarType)) -> f32,
) {
    let recs = || records.chunks_exact(stride);
    out.positions.extend(recs().map(|r| Vec3::new(get(r, slots[0]), get(r, slots[1]), get(r, slots[2]))));
    if plan.has_normals {
        out.normals.extend(recs().map(|r| Vec3::new(get(r, slots[3]), get(r, slots[4]), get(r, slots[5]))));
    }
    if plan.has_uvs {
        out.uvs.extend(recs().map(|r| [get(r, slots[6]), get(r, slots[7])]));
    }
}

/// Skips an element of scalar properties.
fn skip_fixed(input: &mut Input, e: &ElementDef) -> Result<(), InstanceError> {
    let stride = e.fixed_stride().unwrap_or(0).max(1);
    let mut done = 0u64;
    while done < e.count {
        if !input.fill(stride)? {
            return Err(InstanceError::Truncated(done));
        }
        let k = ((input.available().len() / stride) as u64).min(e.count - done) as usize;
        input.consume(k * stride);
        done += k as u64;
    }
    Ok(())
}

/// The layout nearly every PLY writer uses: `vertex_indices` as a list of
/// 4-byte integers, then optionally a 4-byte integer `face_indices`, and
/// nothing else.
fn is_common_face_layout(e: &ElementDef, dests: &[Dest]) -> bool {
    let four = |t: ScalarType| matches!(t, ScalarType::I32 | ScalarType::U32);
    let list_ok = matches!(e.properties.first().map(|p| p.kind), Some(PropertyKind::List { item, .. }) if four(item))
        && dests[0] == Dest::VertexIndices;
    list_ok
        && match e.properties.len() {
            1 => true,
            2 => matches!(e.properties[1].kind, PropertyKind::Scalar(t) if four(t)) && dests[1] == Dest::FaceIndex,
            _ => false,
        }
}

/// A 4-byte word at `at` (the caller has checked that it lies in `b`).
#[inline(always)]
fn word32<const BE: bool>(b: &[u8], at: usize) -> u32 {
    let a: [u8; 4] = b[at..at + 4].try_into().unwrap_or_default();
    if BE {
        u32::from_be_bytes(a)
    } else {
        u32::from_le_bytes(a)
    }
}

/// Faces in the common layout, walked straight from the buffer; one
/// instantiation per byte order.
fn read_common_faces<const BE: bool>(input: &mut Input, e: &ElementDef, plan: &Plan, out: &mut Output) -> Result<(), InstanceError> {
    let be = BE;
    let PropertyKind::List { count: ct, .. } = e.properties[0].kind else {
        return read_binary_element(input, e, &[Dest::VertexIndices], be, Role::Face, plan, out);
    };
    let (cs, fs) = (ct.size(), if plan.has_face_indices { 4 } else { 0 });
    let min = cs + fs;
    out.reserve_faces(plan, e.count, min + 12, input.remaining());
    let word = word32::<BE>;
    let mut done = 0u64;
    let mut want = min;
    while done < e.count {
        if !input.fill(want)? {
            return Err(InstanceError::Truncated(done));
        }
        let avail = input.available();
        let mut at = 0usize;
        while done < e.count && at + cs <= avail.len() {
            let n = if ct == ScalarType::U8 { avail[at] as i64 } else { get_i64(ct, &avail[at..], be) };
            if !(0..=(MAX_INSTANCE_BYTES / 4) as i64).contains(&n) {
                return Err(InstanceError::Bad(done, format!("bad list length {n}")));
            }
            let n = n as usize;
            let need = cs + 4 * n + fs;
            if at + need > avail.len() {
                break;
            }
            let items = at + cs;
            if n == 3 {
                out.face_sizes.push(3);
                out.indices.extend_from_slice(&[word(avail, items), word(avail, items + 4), word(avail, items + 8)]);
            } else if n > 3 {
                out.face_sizes.push(n as u32);
                push_indices(ScalarType::U32, &avail[items..items + 4 * n], be, &mut out.indices);
            } else {
                out.short_faces += 1;
            }
            if fs > 0 && n >= 3 {
                out.face_indices.push(word(avail, items + 4 * n) as i32);
            }
            at += need;
            done += 1;
        }
        input.consume(at);
        want = if at == 0 { input.available().len() + 1 } else { min };
    }
    Ok(())
}

/// One binary instance at the start of `bytes`, walked property by
/// property: `on_scalar(property, type, bytes)`,
/// `on_list(property, item type, count, offset of the items)`. Returns its length,
/// `Ok(None)` when `bytes` ends first.
#[inline(always)]
fn walk_binary(
    bytes: &[u8],
    props: &[PropertyKind],
    be: bool,
    mut on_scalar: impl FnMut(usize, ScalarType, &[u8]),
    mut on_list: impl FnMut(usize, ScalarType, usize, usize),
) -> Result<Option<usize>, String> {
    let mut at = 0usize;
    for (pi, kind) in props.iter().enumerate() {
        match *kind {
            PropertyKind::Scalar(t) => {
                let n = t.size();
                if bytes.len() < at + n {
                    return Ok(None);
                }
                on_scalar(pi, t, &bytes[at..at + n]);
                at += n;
            }
            PropertyKind::List { count, item } => {
                let n = count.size();
                if bytes.len() < at + n {
                    return Ok(None);
                }
                let c = get_i64(count, &bytes[at..], be);
                if c < 0 {
                    return Err(format!("negative list length {c}"));
                }
                at += n;
                let len = (c as u64).saturating_mul(item.size() as u64);
                if len > MAX_INSTANCE_BYTES as u64 {
                    return Err(format!("a list of {c} entries is too long"));
                }
                let len = len as usize;
                if bytes.len() < at + len {
                    return Ok(None);
                }
                on_list(pi, item, c as usize, at);
                at += len;
            }
        }
    }
    Ok(Some(at))
}

/// Elements with lists (faces, and any element of another role that has
/// one), instance by instance from the buffer.
fn read_binary_element(
    input: &mut Input,
    e: &ElementDef,
    dests: &[Dest],
    be: bool,
    role: Role,
    plan: &Plan,
    out: &mut Output,
) -> Result<(), InstanceError> {
    let kinds: Vec<PropertyKind> = e.properties.iter().map(|p| p.kind).collect();
    let min = e.min_binary_size().max(1);
    match role {
        Role::Vertex => out.reserve_vertices(plan, e.count, min, input.remaining()),
        Role::Face => out.reserve_faces(plan, e.count, min, input.remaining()),
        Role::Skip => {}
    }
    let mut done = 0u64;
    let mut want = min;
    while done < e.count {
        if !input.fill(want)? {
            return Err(InstanceError::Truncated(done));
        }
        let avail = input.available();
        let mut used = 0usize;
        // Instances that lie whole in the buffer.
        while done < e.count {
            let bytes = &avail[used..];
            let mut v = [0f32; 8];
            let mut list: Option<(ScalarType, usize, usize)> = None;
            let mut face_index = 0i32;
            let walked = walk_binary(
                bytes,
                &kinds,
                be,
                |pi, t, b| match dests[pi] {
                    Dest::Slot(s) => v[s] = get_f32(t, b, be),
                    Dest::FaceIndex => face_index = get_f64(t, b, be) as i32,
                    _ => {}
                },
                |pi, t, count, at| {
                    if dests[pi] == Dest::VertexIndices {
                        list = Some((t, count, at));
                    }
                },
            )
            .map_err(|m| InstanceError::Bad(done, m))?;
            let Some(n) = walked else { break };
            match role {
                Role::Vertex => out.push_vertex(&v, plan),
                Role::Face => {
                    let (t, count, at) = list.unwrap_or((ScalarType::I32, 0, 0));
                    if count < 3 {
                        out.short_faces += 1;
                    } else {
                        out.face_sizes.push(count as u32);
                        push_indices(t, &bytes[at..at + count * t.size()], be, &mut out.indices);
                        if plan.has_face_indices {
                            out.face_indices.push(face_index);
                        }
                    }
                }
                Role::Skip => {}
            }
            used += n;
            done += 1;
        }
        input.consume(used);
        // The next instance does not fit in what is buffered: ask for more.
        want = if used == 0 { input.available().len() + 1 } else { min };
        if want > MAX_INSTANCE_BYTES {
            return Err(InstanceError::Bad(done, "an instance longer than 256 MiB".to_string()));
        }
    }
    Ok(())
}

// ------------------------------------------------------------ body: ascii

fn parse_ascii_float(tok: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(tok).ok()
}

fn parse_ascii_int(tok: &[u8]) -> Option<i64> {
    std::str::from_utf8(tok).ok()?.parse::<i64>().ok()
}

/// An ASCII element: blank-separated words, one per scalar and per list
/// entry (line breaks carry no meaning, as in rply).
fn read_ascii_element(
    input: &mut Input,
    e: &ElementDef,
    dests: &[Dest],
    role: Role,
    plan: &Plan,
    out: &mut Output,
) -> Result<(), InstanceError> {
    // Each value takes at least one character and one blank.
    let min = 2 * e.properties.len().max(1);
    match role {
        Role::Vertex => out.reserve_vertices(plan, e.count, min, input.remaining()),
        Role::Face => out.reserve_faces(plan, e.count, min, input.remaining()),
        Role::Skip => {}
    }
    let mut list: Vec<u32> = Vec::new();
    for i in 0..e.count {
        let mut v = [0f32; 8];
        let mut face_index = 0i32;
        list.clear();
        for (p, d) in e.properties.iter().zip(dests) {
            let bad = |what: &str, tok: &[u8]| {
                InstanceError::Bad(i, format!("bad {what} \"{}\" for property \"{}\"", String::from_utf8_lossy(tok), p.name))
            };
            let tok = next_word(input, i)?;
            match p.kind {
                PropertyKind::Scalar(t) => match *d {
                    Dest::Slot(s) => v[s] = parse_ascii_float(tok).ok_or_else(|| bad("number", tok))? as f32,
                    Dest::FaceIndex => {
                        face_index = if t.is_integer() {
                            parse_ascii_int(tok).ok_or_else(|| bad("integer", tok))? as i32
                        } else {
                            parse_ascii_float(tok).ok_or_else(|| bad("number", tok))? as i32
                        }
                    }
                    _ => {}
                },
                PropertyKind::List { .. } => {
                    let count = parse_ascii_int(tok).ok_or_else(|| bad("list length", tok))?;
                    if count < 0 {
                        return Err(InstanceError::Bad(i, format!("negative list length {count}")));
                    }
                    let keep = *d == Dest::VertexIndices;
                    for _ in 0..count {
                        let tok = next_word(input, i)?;
                        if keep {
                            let k = parse_ascii_int(tok).ok_or_else(|| bad("vertex index", tok))?;
                            list.push(ascii_index(k));
                        }
                    }
                }
            }
        }
        match role {
            Role::Vertex => out.push_vertex(&v, plan),
            Role::Face => {
                if list.len() < 3 {
                    out.short_faces += 1;
                } else {
                    out.face_sizes.push(list.len() as u32);
                    out.indices.extend_from_slice(&list);
                    if plan.has_face_indices {
                        out.face_indices.push(face_index);
                    }
                }
            }
            Role::Skip => {}
        }
    }
    Ok(())
}

/// An ASCII index as the binary path stores it: negative values as their
/// 32-bit two's complement (shown signed in messages), values no 32-bit
/// index can hold as `u32::MAX`; both fail the range check.
fn ascii_index(k: i64) -> u32 {
    if (0..=u32::MAX as i64).contains(&k) {
        k as u32
    } else if (i32::MIN as i64..0).contains(&k) {
        k as i32 as u32
    } else {
        u32::MAX
    }
}

/// The next ASCII word of instance `i`; the end of the file is truncation.
fn next_word<'b>(input: &'b mut Input, i: u64) -> Result<&'b [u8], InstanceError> {
    match input.token() {
        Ok(Some(t)) => Ok(t),
        Ok(None) => Err(InstanceError::Truncated(i)),
        Err(ReadError::Io(e)) => Err(InstanceError::Io(e)),
        Err(ReadError::Format(m)) => Err(InstanceError::Bad(i, m)),
    }
}

//! PLY reading and writing (issue 6) against independent truth.
//!
//! * Files are encoded here by hand, value by value (`to_le_bytes`,
//!   `to_be_bytes`, decimal text), from a table of known values, in all
//!   three encodings and gzipped; the reader must return exactly those
//!   values, with pbrt-v4's choices (uv names, quads in bilinear order,
//!   other polygons skipped with a warning, `face_indices`).
//! * Every scalar type and every list count/index type combination.
//! * Errors name the file and the problem; hostile headers cannot make the
//!   reader allocate what the file cannot hold.
//! * Fuzzing: truncation at every byte and seeded bit flips of every
//!   encoding never panic; a truncated binary file is always an error.
//! * The writer's output is decoded by a minimal decoder written here for
//!   the fixed layout it promises (header text compared exactly).
//!
//! Python (`tests/python/test_ply.py`) checks the same against plyfile and
//! trimesh.

use std::io::Read;
use std::panic::{self, AssertUnwindSafe};

use glam::Vec3;
use pbrt::mesh::ply::{
    read_ply_bytes, read_ply_from, write_mesh_ply_to, write_tri_quad_ply_to, PlyError, PlyFormat, TriQuadMesh,
};
use pbrt::mesh::Mesh;

// ------------------------------------------------------------ encoder

/// One value of a PLY body.
#[derive(Clone, Copy, Debug)]
enum V {
    I8(i8),
    U8(u8),
    I16(i16),
    U16(u16),
    I32(i32),
    U32(u32),
    F32(f32),
    F64(f64),
}

/// The bytes of `rows` (one element instance each) in `format`.
fn body(format: PlyFormat, rows: &[Vec<V>]) -> Vec<u8> {
    let mut out = Vec::new();
    for row in rows {
        for (i, v) in row.iter().enumerate() {
            match format {
                PlyFormat::Ascii => {
                    if i > 0 {
                        out.push(b' ');
                    }
                    let text = match *v {
                        V::I8(x) => x.to_string(),
                        V::U8(x) => x.to_string(),
                        V::I16(x) => x.to_string(),
                        V::U16(x) => x.to_string(),
                        V::I32(x) => x.to_string(),
                        V::U32(x) => x.to_string(),
                        V::F32(x) => format!("{x:e}"),
                        V::F64(x) => format!("{x:e}"),
                    };
                    out.extend_from_slice(text.as_bytes());
                }
                _ => {
                    let be = format == PlyFormat::BinaryBigEndian;
                    macro_rules! put {
                        ($x:expr) => {
                            out.extend_from_slice(&if be { $x.to_be_bytes() } else { $x.to_le_bytes() })
                        };
                    }
                    match *v {
                        V::I8(x) => put!(x),
                        V::U8(x) => put!(x),
                        V::I16(x) => put!(x),
                        V::U16(x) => put!(x),
                        V::I32(x) => put!(x),
                        V::U32(x) => put!(x),
                        V::F32(x) => put!(x),
                        V::F64(x) => put!(x),
                    }
                }
            }
        }
        if format == PlyFormat::Ascii {
            out.push(b'\n');
        }
    }
    out
}

fn format_word(format: PlyFormat) -> &'static str {
    match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
        PlyFormat::BinaryBigEndian => "binary_big_endian",
    }
}

/// A whole file: the magic and format lines, `decls` (element and
/// property lines), `end_header`, and the elements' rows in order.
fn ply(format: PlyFormat, decls: &str, elements: &[&[Vec<V>]]) -> Vec<u8> {
    let mut out = format!("ply\nformat {} 1.0\ncomment by tests/ply.rs\n{decls}end_header\n", format_word(format))
        .into_bytes();
    for rows in elements {
        out.extend(body(format, rows));
    }
    out
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    std::io::Write::write_all(&mut e, bytes).unwrap();
    e.finish().unwrap()
}

const FORMATS: [PlyFormat; 3] = [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian];

// ----------------------------------------------------- the reference file

const POSITIONS: [[f32; 3]; 5] =
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.25], [1.0, 1.0, -3.5e-3], [0.1, 1.0, 1e10], [-2.0, 0.5, 7.0]];
const NORMALS: [[f32; 3]; 5] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.6, 0.8, 0.0], [0.0, -1.0, 0.0]];
const UVS: [[f32; 2]; 5] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.3, 0.7], [0.5, 0.125]];

/// Five vertices with normals, `s t` texture coordinates and an extra
/// colour; an `edge` element between vertices and faces; faces: a
/// triangle, a quad, a pentagon and a two-vertex "face", each with a
/// `face_indices` value; a trailing `material` element with a list.
fn reference(format: PlyFormat) -> Vec<u8> {
    let decls = "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n\
        property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n\
        property uchar red\n\
        element edge 2\nproperty int vertex1\nproperty int vertex2\n\
        element face 4\nproperty list uchar int vertex_indices\nproperty int face_indices\n\
        element material 1\nproperty list uchar float params\nproperty double shininess\n";
    let verts: Vec<Vec<V>> = (0..5)
        .map(|i| {
            let mut r: Vec<V> = POSITIONS[i].iter().chain(&NORMALS[i]).chain(&UVS[i]).map(|&x| V::F32(x)).collect();
            r.push(V::U8(200 + i as u8));
            r
        })
        .collect();
    let edges = vec![vec![V::I32(0), V::I32(1)], vec![V::I32(3), V::I32(4)]];
    let face = |idx: &[i32], fi: i32| {
        let mut r = vec![V::U8(idx.len() as u8)];
        r.extend(idx.iter().map(|&i| V::I32(i)));
        r.push(V::I32(fi));
        r
    };
    let faces = vec![face(&[0, 1, 2], 10), face(&[1, 2, 3, 4], 11), face(&[0, 1, 2, 3, 4], 12), face(&[0, 1], 13)];
    let material = vec![vec![V::U8(2), V::F32(0.5), V::F32(1.5), V::F64(30.0)]];
    ply(format, decls, &[&verts, &edges, &faces, &material])
}

fn check_reference_mesh(m: &Mesh, what: &str) {
    let v3 = |a: &[[f32; 3]]| a.iter().map(|p| Vec3::from_array(*p)).collect::<Vec<_>>();
    assert_eq!(m.positions, v3(&POSITIONS), "{what}");
    assert_eq!(m.normals, v3(&NORMALS), "{what}");
    assert_eq!(m.uvs, UVS.to_vec(), "{what}");
    assert_eq!(m.face_sizes, vec![3, 4, 5], "{what}");
    assert_eq!(m.indices, vec![0, 1, 2, 1, 2, 3, 4, 0, 1, 2, 3, 4], "{what}");
    assert_eq!(m.face_indices, vec![10, 11, 12], "{what}");
    m.validate().unwrap();
}

#[test]
fn reference_file_in_every_encoding_and_gzipped() {
    for format in FORMATS {
        let bytes = reference(format);
        for (what, b) in [("plain", bytes.clone()), ("gzip", gzip(&bytes))] {
            let what = format!("{format:?} {what}");
            let d = read_ply_bytes("ref.ply", &b).unwrap_or_else(|e| panic!("{what}: {e}"));
            check_reference_mesh(&d.mesh, &what);
            assert_eq!(d.header.format, format);
            assert_eq!(d.header.comments, vec!["by tests/ply.rs".to_string()]);
            let notes = d.notes.join("\n");
            for word in ["\"red\"", "\"edge\"", "\"material\"", "fewer than 3"] {
                assert!(notes.contains(word), "{what}: notes lack {word}: {notes}");
            }

            let (tq, warnings) = TriQuadMesh::from_mesh(d.mesh).unwrap();
            assert_eq!(tq.tri_indices, vec![0, 1, 2]);
            // File quad 1 2 3 4 in bilinear-patch order.
            assert_eq!(tq.quad_indices, vec![1, 2, 4, 3]);
            assert_eq!(tq.face_indices, vec![10, 11]);
            assert_eq!(
                warnings,
                vec!["plymesh: Ignoring face with 5 vertices (only triangles and quads are supported!)".to_string()]
            );
        }
    }
}

#[test]
fn every_scalar_type_for_vertex_values() {
    let types = [
        ("char", V::I8(-7), -7.0),
        ("int8", V::I8(100), 100.0),
        ("uchar", V::U8(250), 250.0),
        ("short", V::I16(-30000), -30000.0),
        ("ushort", V::U16(60000), 60000.0),
        ("int", V::I32(-2_000_000), -2e6),
        ("uint", V::U32(4_000_000_000), 4e9),
        ("float", V::F32(0.1), 0.1f32),
        ("float32", V::F32(-1e-30), -1e-30),
        ("double", V::F64(0.1), 0.1f64 as f32),
        ("float64", V::F64(1e300), f32::INFINITY),
    ];
    for format in FORMATS {
        for (name, v, want) in types {
            let decls = format!(
                "element vertex 1\nproperty {name} x\nproperty {name} y\nproperty float z\n\
                 element face 1\nproperty list uchar int vertex_indices\n"
            );
            let rows = vec![vec![v, v, V::F32(2.0)]];
            let faces = vec![vec![V::U8(3), V::I32(0), V::I32(0), V::I32(0)]];
            let d = read_ply_bytes("t.ply", &ply(format, &decls, &[&rows, &faces]))
                .unwrap_or_else(|e| panic!("{format:?} {name}: {e}"));
            assert_eq!(d.mesh.positions, vec![Vec3::new(want, want, 2.0)], "{format:?} {name}");
        }
    }
}

#[test]
fn every_list_count_and_index_type() {
    let ints = ["char", "uchar", "short", "ushort", "int", "uint", "int8", "uint16", "int32", "uint32"];
    let value = |t: &str, x: i64| match t {
        "char" | "int8" => V::I8(x as i8),
        "uchar" | "uint8" => V::U8(x as u8),
        "short" | "int16" => V::I16(x as i16),
        "ushort" | "uint16" => V::U16(x as u16),
        "int" | "int32" => V::I32(x as i32),
        _ => V::U32(x as u32),
    };
    for format in FORMATS {
        for ct in ints {
            for it in ints {
                let decls = format!(
                    "element vertex 6\nproperty float x\nproperty float y\nproperty float z\n\
                     element face 2\nproperty list {ct} {it} vertex_indices\n"
                );
                let verts: Vec<Vec<V>> = (0..6).map(|i| vec![V::F32(i as f32), V::F32(0.0), V::F32(0.0)]).collect();
                let faces: Vec<Vec<V>> = [vec![5i64, 4, 3], vec![0, 1, 2, 3]]
                    .iter()
                    .map(|f| std::iter::once(value(ct, f.len() as i64)).chain(f.iter().map(|&i| value(it, i))).collect())
                    .collect();
                let d = read_ply_bytes("t.ply", &ply(format, &decls, &[&verts, &faces]))
                    .unwrap_or_else(|e| panic!("{format:?} list {ct} {it}: {e}"));
                assert_eq!(d.mesh.face_sizes, vec![3, 4], "{format:?} list {ct} {it}");
                assert_eq!(d.mesh.indices, vec![5, 4, 3, 0, 1, 2, 3], "{format:?} list {ct} {it}");
            }
        }
    }
}

/// A minimal file with the given vertex property names (values 1, 2, ...)
/// and one triangle.
fn named_vertex_props(format: PlyFormat, names: &[&str], face_prop: &str) -> Vec<u8> {
    let mut decls = String::from("element vertex 3\n");
    for n in names {
        decls.push_str(&format!("property float {n}\n"));
    }
    decls.push_str(&format!("element face 1\nproperty list uchar int {face_prop}\n"));
    let verts: Vec<Vec<V>> =
        (0..3).map(|i| (0..names.len()).map(|k| V::F32((10 * i + k + 1) as f32)).collect()).collect();
    let faces = vec![vec![V::U8(3), V::I32(0), V::I32(1), V::I32(2)]];
    ply(format, &decls, &[&verts, &faces])
}

#[test]
fn uv_names_as_pbrt_accepts_them_in_its_order() {
    // (property names, the uv of vertex 0 from values 1, 2, 3, ...)
    let cases: [(&[&str], Option<[f32; 2]>); 7] = [
        (&["x", "y", "z", "u", "v"], Some([4.0, 5.0])),
        (&["x", "y", "z", "s", "t"], Some([4.0, 5.0])),
        (&["x", "y", "z", "texture_u", "texture_v"], Some([4.0, 5.0])),
        (&["x", "y", "z", "texture_s", "texture_t"], Some([4.0, 5.0])),
        // u/v wins over s/t wherever they are.
        (&["x", "y", "z", "s", "t", "u", "v"], Some([6.0, 7.0])),
        // Half a pair is no uv.
        (&["x", "y", "z", "u", "t"], None),
        (&["x", "y", "z", "nx", "ny"], None),
    ];
    for format in FORMATS {
        for (names, uv) in cases {
            let d = read_ply_bytes("t.ply", &named_vertex_props(format, names, "vertex_indices")).unwrap();
            assert_eq!(d.mesh.uvs.first().copied(), uv, "{names:?}");
            assert_eq!(d.mesh.positions[1], Vec3::new(11.0, 12.0, 13.0));
            // Normals only with all three components.
            assert!(d.mesh.normals.is_empty());
        }
    }
    let d = read_ply_bytes("t.ply", &named_vertex_props(PlyFormat::Ascii, &["z", "nz", "y", "ny", "x", "nx"], "vertex_index"))
        .unwrap();
    assert_eq!(d.mesh.positions[0], Vec3::new(5.0, 3.0, 1.0));
    assert_eq!(d.mesh.normals[0], Vec3::new(6.0, 4.0, 2.0));
    assert_eq!(d.mesh.indices, vec![0, 1, 2]);
}

#[test]
fn faces_before_vertices_and_any_line_layout() {
    // ASCII values may break lines anywhere (rply reads words).
    let text = "ply\r\nformat ascii 1.0\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\n\
        element vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nend_header\r\n\
        3 2\r\n1 0\r\n0 0 0   1 0 0\n\n0 1\t0";
    let d = read_ply_bytes("t.ply", text.as_bytes()).unwrap();
    assert_eq!(d.mesh.indices, vec![2, 1, 0]);
    assert_eq!(d.mesh.positions[2], Vec3::new(0.0, 1.0, 0.0));
    for format in [PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
        let decls = "element face 1\nproperty list uchar uint vertex_indices\nelement vertex 3\n\
            property double x\nproperty double y\nproperty double z\n";
        let faces = vec![vec![V::U8(3), V::U32(2), V::U32(1), V::U32(0)]];
        let verts: Vec<Vec<V>> = (0..3).map(|i| vec![V::F64(i as f64), V::F64(0.5), V::F64(-0.5)]).collect();
        let d = read_ply_bytes("t.ply", &ply(format, decls, &[&faces, &verts])).unwrap();
        assert_eq!(d.mesh.indices, vec![2, 1, 0]);
        assert_eq!(d.mesh.positions[2], Vec3::new(2.0, 0.5, -0.5));
    }
}

/// A `Read` that hands out at most `n` bytes per call, so that every
/// buffer refill lands at an odd place.
struct Trickle<'a>(&'a [u8], usize);

impl Read for Trickle<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let k = self.1.min(buf.len()).min(self.0.len());
        buf[..k].copy_from_slice(&self.0[..k]);
        self.0 = &self.0[k..];
        Ok(k)
    }
}

/// A `side` × `side` vertex grid with two triangles per cell; `extra`
/// adds an ignored scalar after the index list (so faces take the
/// general path).
fn grid(format: PlyFormat, side: usize, extra: bool) -> (Vec<u8>, Vec<u32>) {
    let decls = format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty float u\nproperty float v\n\
         element face {}\nproperty list uchar int vertex_indices\n{}",
        side * side,
        2 * (side - 1) * (side - 1),
        if extra { "property ushort flags\n" } else { "" }
    );
    let verts: Vec<Vec<V>> = (0..side * side)
        .map(|i| {
            let (x, y) = ((i % side) as f32, (i / side) as f32);
            [x, y, 0.5 * x - y, x / side as f32, y / side as f32].map(V::F32).to_vec()
        })
        .collect();
    let mut faces = Vec::new();
    let mut want = Vec::new();
    for j in 0..side - 1 {
        for i in 0..side - 1 {
            let a = (j * side + i) as u32;
            for t in [[a, a + 1, a + side as u32 + 1], [a, a + side as u32 + 1, a + side as u32]] {
                let mut r = vec![V::U8(3)];
                r.extend(t.iter().map(|&k| V::I32(k as i32)));
                if extra {
                    r.push(V::U16(7));
                }
                faces.push(r);
                want.extend(t);
            }
        }
    }
    (ply(format, &decls, &[&verts, &faces]), want)
}

#[test]
fn files_larger_than_the_buffer_read_whole_through_any_refill_pattern() {
    let side = 260; // 67,600 vertices (1.35 MB), 133,458 triangles (1.7 MB)
    for format in FORMATS {
        for extra in [false, true] {
            let (bytes, want) = grid(format, side, extra);
            for chunk in [usize::MAX, 4093, 7] {
                let d = read_ply_from("grid.ply", Trickle(&bytes, chunk), None)
                    .unwrap_or_else(|e| panic!("{format:?} extra {extra} chunk {chunk}: {e}"));
                assert_eq!(d.mesh.indices, want, "{format:?} extra {extra} chunk {chunk}");
                assert_eq!(d.mesh.positions.len(), side * side);
                let k = side * side - 2;
                let (x, y) = ((k % side) as f32, (k / side) as f32);
                assert_eq!(d.mesh.positions[k], Vec3::new(x, y, 0.5 * x - y));
                assert_eq!(d.mesh.uvs[k], [x / side as f32, y / side as f32]);
                if chunk == 7 {
                    break; // one slow pattern per layout is enough
                }
            }
        }
    }
}

// ------------------------------------------------------------- fixtures

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ply").join(name)
}

const FIXTURES: [&str; 3] = ["cube_ascii_crlf.ply", "cube_be_double.ply.gz", "cube_le_short.ply"];

#[test]
fn fixture_cube_in_three_encodings_reads_the_same_values() {
    // The values typed in cube_ascii_crlf.ply; the other two files are
    // plyfile's re-encodings (tests/data/ply/PROVENANCE.md).
    let h = 0.5f32;
    let corners = [[-h, -h, -h], [h, -h, -h], [h, h, -h], [-h, h, -h], [-h, -h, h], [h, -h, h], [h, h, h], [-h, h, h]];
    let faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
    for name in FIXTURES {
        let d = pbrt::mesh::ply::read_ply(&fixture(name)).unwrap_or_else(|e| panic!("{e}"));
        let m = &d.mesh;
        assert_eq!(m.positions, corners.map(Vec3::from_array).to_vec(), "{name}");
        assert_eq!(m.face_sizes, vec![4; 6], "{name}");
        assert_eq!(m.indices, faces.iter().flatten().copied().collect::<Vec<u32>>(), "{name}");
        assert!(m.normals.is_empty() && m.uvs.is_empty() && m.face_indices.is_empty());
        assert!((m.area() - 6.0).abs() < 1e-12, "{name}: area {}", m.area());
        let tq = pbrt::mesh::ply::read_tri_quad_ply(&fixture(name)).unwrap().mesh;
        assert_eq!(&tq.quad_indices[..4], &[0, 3, 1, 2], "{name}");
    }
}

// ------------------------------------------------------------- errors

fn err_of(bytes: &[u8]) -> String {
    match read_ply_bytes("bad.ply", bytes) {
        Ok(_) => panic!("read without error: {}", String::from_utf8_lossy(&bytes[..bytes.len().min(300)])),
        Err(e) => {
            let s = e.to_string();
            assert!(s.starts_with("bad.ply: "), "error does not name the file: {s}");
            s
        }
    }
}

const TRI_DECLS: &str = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
    element face 1\nproperty list uchar int vertex_indices\n";

fn tri_rows() -> (Vec<Vec<V>>, Vec<Vec<V>>) {
    let verts = (0..3).map(|i| vec![V::F32(i as f32), V::F32(0.0), V::F32(0.0)]).collect();
    (verts, vec![vec![V::U8(3), V::I32(0), V::I32(1), V::I32(2)]])
}

#[test]
fn errors_name_the_file_and_the_problem() {
    let (verts, faces) = tri_rows();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (b"solid cube\nfacet normal".to_vec(), "not a PLY file"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty int64 x\nend_header\n".to_vec(), "unknown type \"int64\""),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n".to_vec(), "end_header"),
        (b"ply\nformat binary_middle_endian 1.0\nend_header\n".to_vec(), "unknown format"),
        (ply(PlyFormat::Ascii, "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n", &[&verts]), "No face/vertex elements"),
        (ply(PlyFormat::Ascii, "element vertex 3\nproperty float x\nproperty float y\nelement face 0\nproperty list uchar int vertex_indices\n", &[&verts]), "No face/vertex elements"),
        (ply(PlyFormat::Ascii, "element vertex 3\nproperty float x\nproperty float y\nproperty float w\nelement face 1\nproperty list uchar int vertex_indices\n", &[&verts, &faces]), "Vertex coordinate property not found"),
        (ply(PlyFormat::Ascii, "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int indices\n", &[&verts, &faces]), "vertex indices not found"),
        (ply(PlyFormat::Ascii, TRI_DECLS, &[&verts, &[vec![V::U8(3), V::I32(0), V::I32(1), V::I32(3)]]]), "vertex index 3 in face 0 is out of bounds! Valid range is [0..3)"),
        (ply(PlyFormat::BinaryLittleEndian, TRI_DECLS, &[&verts, &[vec![V::U8(3), V::I32(0), V::I32(-1), V::I32(2)]]]), "vertex index -1"),
        (ply(PlyFormat::BinaryBigEndian, TRI_DECLS, &[&verts, &[vec![V::U8(3), V::I32(0), V::I32(1), V::I32(7)]]]), "vertex index 7"),
        (ply(PlyFormat::Ascii, TRI_DECLS, &[&verts, &[vec![V::U8(3), V::I32(0), V::F32(1.5), V::I32(2)]]]), "bad vertex index \"1.5e0\""),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 1 0 0 0 1 zero\n3 0 1 2\n".to_vec(), "bad number \"zero\" for property \"z\""),
        (ply(PlyFormat::BinaryLittleEndian, "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list char int vertex_indices\n", &[&verts, &[vec![V::I8(-2)]]]), "list length -2"),
        (ply(PlyFormat::BinaryLittleEndian, TRI_DECLS, &[&verts]), "truncated: it ends in element \"face\" instance 0 of 1"),
        (ply(PlyFormat::BinaryLittleEndian, TRI_DECLS, &[&verts[..2]]), "truncated: it ends in element \"vertex\" instance 2 of 3"),
        (ply(PlyFormat::Ascii, TRI_DECLS, &[&verts[..1]]), "element \"vertex\" instance 1 of 3"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec(), "vertex property \"x\" is a list"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty int vertex_indices\nend_header\n".to_vec(), "is not a list"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n".to_vec(), "non-integer index type"),
    ];
    for (bytes, want) in cases {
        let e = err_of(&bytes);
        assert!(e.contains(want), "expected \"{want}\" in: {e}");
    }
    // A damaged gzip stream is an I/O error naming the file.
    let mut gz = gzip(&reference(PlyFormat::BinaryLittleEndian));
    let n = gz.len();
    gz[n / 2] ^= 0xff;
    gz.truncate(n - 3);
    err_of(&gz);
    // A missing file names it.
    let e = pbrt::mesh::ply::read_ply(std::path::Path::new("/nonexistent/x.ply")).unwrap_err();
    assert!(matches!(e, PlyError::Io { .. }) && e.to_string().starts_with("/nonexistent/x.ply: "), "{e}");
}

#[test]
fn hostile_counts_cannot_make_the_reader_allocate_or_spin() {
    let t = std::time::Instant::now();
    for format in FORMATS {
        let (verts, faces) = tri_rows();
        // The header promises ~10^18 vertices; the file holds three.
        let decls = TRI_DECLS.replace("vertex 3", "vertex 999999999999999999");
        let e = err_of(&ply(format, &decls, &[&verts, &faces]));
        assert!(e.contains("truncated") || e.contains("instance"), "{e}");
        // ... and faces; and an element of no properties with such a count.
        let decls = TRI_DECLS.replace("face 1", "face 999999999999999999");
        err_of(&ply(format, &decls, &[&verts, &faces]));
        let decls = format!("element nothing 999999999999999999\n{TRI_DECLS}");
        read_ply_bytes("ok.ply", &ply(format, &decls, &[&verts, &faces])).unwrap();
    }
    // A list claiming 4 billion entries.
    let (verts, _) = tri_rows();
    let decls = TRI_DECLS.replace("list uchar int", "list uint int");
    let e = err_of(&ply(PlyFormat::BinaryLittleEndian, &decls, &[&verts, &[vec![V::U32(u32::MAX), V::I32(0)]]]));
    assert!(e.contains("list length") || e.contains("too long") || e.contains("truncated"), "{e}");
    assert!(t.elapsed().as_secs() < 10, "hostile inputs took {:?}", t.elapsed());
}

// ------------------------------------------------------------- fuzzing

/// xorshift64*, seeded: enough for choosing bytes to damage.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

/// Reads `bytes` (and its TriQuad form); a panic fails the test, an error
/// must name the file. Returns whether it read.
fn must_not_panic(bytes: &[u8], what: &str) -> bool {
    let r = panic::catch_unwind(AssertUnwindSafe(|| {
        read_ply_bytes("fuzz.ply", bytes).map(|d| TriQuadMesh::from_mesh(d.mesh).map(|(m, _)| m.validate()))
    }));
    match r {
        Err(_) => {
            let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ply-failures");
            let _ = std::fs::create_dir_all(&dir);
            let _ = std::fs::write(dir.join(format!("{what}.ply")), bytes);
            panic!("reading ({what}) panicked; input saved in {}", dir.display());
        }
        Ok(Err(e)) => {
            assert!(e.to_string().starts_with("fuzz.ply: "), "error does not name the file: {e}");
            false
        }
        Ok(Ok(r)) => {
            // Whatever reads must be a valid mesh.
            assert_eq!(r, Ok(Ok(())), "{what}: read an invalid mesh");
            true
        }
    }
}

fn corpus() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for format in FORMATS {
        out.push((format!("ref-{format:?}"), reference(format)));
        out.push((format!("grid-{format:?}"), grid(format, 5, true).0));
    }
    out.push(("ref-gz".to_string(), gzip(&reference(PlyFormat::BinaryLittleEndian))));
    for name in FIXTURES {
        out.push((format!("fixture-{name}"), std::fs::read(fixture(name)).unwrap()));
    }
    out
}

#[test]
fn truncation_at_every_byte_never_panics_and_binary_truncation_is_an_error() {
    for (name, bytes) in corpus() {
        for cut in 0..bytes.len() {
            let read = must_not_panic(&bytes[..cut], &format!("{name}-cut{cut}"));
            if !name.contains("Ascii") && !name.contains("gz") && !name.contains("ascii") {
                assert!(!read, "{name} cut at {cut} of {} read without error", bytes.len());
            }
        }
    }
}

#[test]
fn bit_flips_never_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (name, bytes) in corpus() {
        for round in 0..1500 {
            let mut b = bytes.clone();
            let flips = 1 + (rng.next() % 4) as usize;
            for _ in 0..flips {
                let i = (rng.next() % b.len() as u64) as usize;
                b[i] ^= 1 << (rng.next() % 8);
            }
            must_not_panic(&b, &format!("{name}-flip{round}"));
        }
    }
}

// ------------------------------------------------------------- writing

/// A mesh with a triangle, a quad and a hexagon, normals, uvs and face
/// indices, values that need every digit.
fn general_mesh() -> Mesh {
    let positions: Vec<Vec3> = (0..8).map(|i| Vec3::new(i as f32 * 0.1, -(i as f32) / 3.0, 1e-7 * i as f32)).collect();
    Mesh {
        name: String::new(),
        normals: positions.iter().map(|p| (*p + Vec3::ONE).normalize()).collect(),
        uvs: (0..8).map(|i| [i as f32 / 7.0, 1.0 - i as f32 / 9.0]).collect(),
        positions,
        face_sizes: vec![3, 4, 6],
        indices: vec![0, 1, 2, 2, 3, 4, 5, 7, 6, 5, 4, 3, 2],
        face_indices: vec![-4, 0, 123456],
    }
}

/// Decodes the layout the writer promises for `general_mesh` (header
/// compared as text; vertices of 8 floats; faces `uint8` count, `int`
/// indices, `int` face index), independently of the reader.
fn decode_written(bytes: &[u8], format: PlyFormat) -> Mesh {
    let header = format!(
        "ply\nformat {} 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n\
         element face 3\nproperty list uint8 int vertex_indices\nproperty int face_indices\nend_header\n",
        format_word(format)
    );
    assert!(bytes.starts_with(header.as_bytes()), "{}", String::from_utf8_lossy(&bytes[..header.len().min(bytes.len())]));
    let body = &bytes[header.len()..];
    let mut m = Mesh::default();
    let mut floats: Vec<f32> = Vec::new();
    let mut ints: Vec<i64> = Vec::new();
    if format == PlyFormat::Ascii {
        let text = std::str::from_utf8(body).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 11);
        for l in &lines[..8] {
            floats.extend(l.split(' ').map(|w| w.parse::<f32>().unwrap()));
        }
        for l in &lines[8..] {
            ints.extend(l.split(' ').map(|w| w.parse::<i64>().unwrap()));
        }
    } else {
        let be = format == PlyFormat::BinaryBigEndian;
        let word = |b: &[u8]| -> [u8; 4] { b.try_into().unwrap() };
        for c in body[..8 * 32].chunks_exact(4) {
            floats.push(if be { f32::from_be_bytes(word(c)) } else { f32::from_le_bytes(word(c)) });
        }
        let mut at = 8 * 32;
        while at < body.len() {
            let n = body[at] as usize;
            ints.push(n as i64);
            at += 1;
            for _ in 0..n + 1 {
                let c = word(&body[at..at + 4]);
                ints.push(if be { i32::from_be_bytes(c) } else { i32::from_le_bytes(c) } as i64);
                at += 4;
            }
        }
    }
    for v in floats.chunks_exact(8) {
        m.positions.push(Vec3::new(v[0], v[1], v[2]));
        m.normals.push(Vec3::new(v[3], v[4], v[5]));
        m.uvs.push([v[6], v[7]]);
    }
    let mut at = 0;
    while at < ints.len() {
        let n = ints[at] as usize;
        m.face_sizes.push(n as u32);
        m.indices.extend(ints[at + 1..at + 1 + n].iter().map(|&i| i as u32));
        m.face_indices.push(ints[at + 1 + n] as i32);
        at += n + 2;
    }
    m
}

#[test]
fn written_general_meshes_decode_to_the_same_values_in_every_encoding() {
    let mesh = general_mesh();
    for format in FORMATS {
        let mut bytes = Vec::new();
        write_mesh_ply_to(&mut bytes, &mesh, format).unwrap();
        assert_eq!(decode_written(&bytes, format), mesh, "{format:?}");
        assert_eq!(read_ply_bytes("w.ply", &bytes).unwrap().mesh, mesh, "{format:?} through the reader");
    }
    // Invalid meshes are refused before anything is written.
    let mut bad = mesh.clone();
    bad.indices[0] = 99;
    assert!(write_mesh_ply_to(&mut Vec::new(), &bad, PlyFormat::Ascii).is_err());
}

#[test]
fn tri_quad_mesh_splits_quads_and_computes_normals_as_pbrt() {
    // A unit square in z = 0, counter-clockwise seen from +z, as one quad,
    // plus a triangle above it.
    let mesh = Mesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ],
        face_sizes: vec![4, 3],
        indices: vec![0, 1, 2, 3, 0, 1, 4],
        face_indices: vec![8, 9],
        ..Default::default()
    };
    let (mut tq, w) = TriQuadMesh::from_mesh(mesh).unwrap();
    assert!(w.is_empty());
    assert_eq!((tq.tri_indices.clone(), tq.quad_indices.clone()), (vec![0, 1, 4], vec![0, 1, 3, 2]));
    assert_eq!(tq.face_indices, vec![9, 8]);

    // Written back, the quad is in file order again.
    let mut bytes = Vec::new();
    write_tri_quad_ply_to(&mut bytes, &tq, PlyFormat::Ascii).unwrap();
    let back = read_ply_bytes("q.ply", &bytes).unwrap().mesh;
    assert_eq!(back.indices, vec![0, 1, 4, 0, 1, 2, 3]);
    assert_eq!(back.face_indices, vec![9, 8]);

    tq.convert_to_only_triangles();
    // The quad's two triangles (file 0 1 2 and 0 2 3) after the triangle.
    assert_eq!(tq.tri_indices, vec![0, 1, 4, 0, 1, 2, 0, 2, 3]);
    assert_eq!(tq.face_indices, vec![9, 8, 8]);
    tq.compute_normals();
    // Vertices 2 and 3 lie only on the square: +z. Vertex 4 only on the
    // triangle in the y = 0 plane, wound 0 1 4: (1,0,0) x (−1,0,1) = (0,−1,0).
    assert_eq!(tq.n[2], Vec3::Z);
    assert_eq!(tq.n[3], Vec3::Z);
    assert!((tq.n[4] - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-6, "{}", tq.n[4]);
    // Vertex 0: the normalised sum of +z (twice) and −y.
    let want = (2.0 * Vec3::Z - Vec3::Y).normalize();
    assert!((tq.n[0] - want).length() < 1e-6, "{}", tq.n[0]);
}

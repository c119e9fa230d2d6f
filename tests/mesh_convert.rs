//! Mesh conversion (issue 6): OBJ, glTF/GLB and USD readers and writers,
//! `mesh::io` by extension and `plytool convert`, checked against small
//! files whose content is known by construction (hand-written here or in
//! tests/data/meshes, whose PROVENANCE.md says how each was made).

mod common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use pbrt::mesh::io::{read_mesh_file, write_mesh_file, WriteOptions};
use pbrt::mesh::{Mesh, MeshSet, UpAxis};
use pbrt::tools::plytool::{self, Ctx};

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir() -> common::TestDir {
    common::temp_dir("mesh-convert")
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes").join(name)
}

fn write(dir: &Path, name: &str, text: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn err_of(path: &Path) -> String {
    format!("{:#}", read_mesh_file(path).expect_err("expected an error"))
}

/// The corners of every face, as positions, in face order.
fn face_corners(m: &Mesh) -> Vec<Vec<Vec3>> {
    let mut out = Vec::new();
    let mut start = 0;
    for &n in &m.face_sizes {
        out.push(m.indices[start..start + n as usize].iter().map(|&i| m.positions[i as usize]).collect());
        start += n as usize;
    }
    out
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= 1e-5 * (1.0 + b.abs().max_element())
}

/// A quad and a triangle sharing an edge, with normals and uvs, the quad's
/// uvs not matching the triangle's on the shared edge (as after splitting
/// a seam), so vertices 1 and 2 appear twice.
fn sample_mesh() -> Mesh {
    Mesh {
        name: "sample".into(),
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.5),
            Vec3::new(1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z, Vec3::Z, Vec3::Z, Vec3::Z, Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.6, 0.0, 0.8)],
        uvs: vec![[0.0, 0.0], [0.5, 0.0], [0.5, 1.0], [0.0, 1.0], [0.1, 0.2], [0.9, 0.3], [0.4, 0.7]],
        face_sizes: vec![4, 3],
        indices: vec![0, 1, 2, 3, 4, 5, 6],
        face_indices: Vec::new(),
    }
}

// ---- OBJ ----

#[test]
fn obj_negative_indices_and_quads() {
    let set = read_mesh_file(&data("negative_indices.obj")).unwrap();
    assert_eq!(set.meshes.len(), 1);
    let m = &set.meshes[0];
    assert_eq!(m.name, "cube");
    assert_eq!(m.face_sizes, vec![4; 6]);
    // The unit cube: area 6, every corner a cube corner, each face's
    // normal the file's `vn` for it and facing outwards.
    assert!((m.area() - 6.0).abs() < 1e-6, "{}", m.area());
    let first = face_corners(m)[0].clone();
    assert_eq!(first, vec![Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 0.0, 0.0)]);
    let mut start = 0;
    for &n in &m.face_sizes {
        let f = &m.indices[start..start + n as usize];
        let p = |k: usize| m.positions[f[k] as usize];
        let geometric = (p(1) - p(0)).cross(p(2) - p(0)).normalize();
        for &i in f {
            assert_eq!(m.normals[i as usize], geometric);
        }
        let uvs: Vec<[f32; 2]> = f.iter().map(|&i| m.uvs[i as usize]).collect();
        // The first face lists its `vt` as -4 -1 -2 -3, the others in order.
        let want = if start == 0 { [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]] } else { [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] };
        assert_eq!(uvs, want);
        start += n as usize;
    }
    // Every corner has its own (position, normal) pair: 24 vertices.
    assert_eq!(m.positions.len(), 24);
}

#[test]
fn obj_polygons_and_groups() {
    let set = read_mesh_file(&data("polygons.obj")).unwrap();
    let names: Vec<&str> = set.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["hexagon", "others"]);
    assert_eq!(set.meshes[0].face_sizes, vec![6]);
    assert_eq!(set.meshes[1].face_sizes, vec![5, 3]);
    // Areas from the file's comment: 3√3/2, then 1.5 + 0.5.
    assert!((set.meshes[0].area() - 1.5 * 3f64.sqrt()).abs() < 1e-6);
    assert!((set.meshes[1].area() - 2.0).abs() < 1e-6);
    assert_eq!(face_corners(&set.meshes[1])[1], vec![Vec3::new(3.0, 0.0, 0.0), Vec3::new(4.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.0)]);
    assert!(set.meshes.iter().all(|m| m.normals.is_empty() && m.uvs.is_empty()));
}

#[test]
fn obj_bad_indices_name_file_and_line() {
    let dir = temp_dir();
    for (body, want) in [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: face vertex index 4 out of range (3 defined so far)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "face vertex index 0"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "face vertex index -4"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-9 2/1 3/1\n", "face texture coordinate index -9"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "bad face index 'x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2 3\n", "some face corners have normals"),
    ] {
        let p = write(&dir, "bad.obj", body.as_bytes());
        let e = err_of(&p);
        assert!(e.contains("bad.obj") && e.contains(want), "{body:?}: {e}");
    }
}

// ---- glTF ----

/// Little-endian bytes of floats then u16 indices.
fn bin(floats: &[f32], indices: &[u16]) -> Vec<u8> {
    let mut b: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    b.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    b
}

/// A glTF with one triangle (positions, uvs, u16 indices) in `tri.bin`,
/// used by node 1 (child of node 0) and by node 2 (a matrix).
fn hand_gltf(dir: &Path, mode: u32, buffer_uri: &str) -> PathBuf {
    let floats = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.25, 0.75, 1.0, 1.0, 0.0, 0.0];
    let b = bin(&floats, &[0, 1, 2, 0]);
    write(dir, "tri.bin", &b);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,2]}}],
"nodes":[{{"translation":[1,2,3],"children":[1]}},{{"mesh":0,"scale":[2,2,2],"rotation":[0,0,0.7071067811865476,0.7071067811865476]}},
{{"mesh":0,"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 10,0,0,1]}}],
"meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"indices":2,"mode":{mode}}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC2"}},
{{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":60}},{{"buffer":0,"byteOffset":60,"byteLength":8}}],
"buffers":[{{"byteLength":68,"uri":"{buffer_uri}"}}]}}"#
    );
    write(dir, "tri.gltf", json.as_bytes())
}

#[test]
fn gltf_hierarchy_trs_matrix_and_uv_flip() {
    let dir = temp_dir();
    let set = read_mesh_file(&hand_gltf(&dir, 4, "tri.bin")).unwrap();
    assert_eq!(set.up_axis, Some(UpAxis::Y));
    assert_eq!(set.meshes.len(), 2);
    // Node 1: scale 2, then 90° about +z, then the parent's (1,2,3):
    // (1,0,0) → (2,0,0) → (0,2,0) → (1,4,3); (0,1,0) → (0,2,0) → (-2,0,0) → (-1,2,3).
    let c = face_corners(&set.meshes[0]);
    let want = [Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 4.0, 3.0), Vec3::new(-1.0, 2.0, 3.0)];
    for (a, b) in c[0].iter().zip(want) {
        assert!(close(*a, b), "{a} vs {b}");
    }
    // Node 2: the matrix translates by 10 in x.
    assert_eq!(face_corners(&set.meshes[1])[0], vec![Vec3::new(10.0, 0.0, 0.0), Vec3::new(11.0, 0.0, 0.0), Vec3::new(10.0, 1.0, 0.0)]);
    // glTF's v runs downwards: (0.25, 0.75) is (0.25, 0.25) in OBJ terms.
    assert_eq!(set.meshes[0].uvs, vec![[0.25, 0.25], [1.0, 0.0], [0.0, 1.0]]);
    assert_eq!(set.meshes[0].name, "tri");
}

#[test]
fn gltf_non_indexed_and_u8_u32_indices() {
    let dir = temp_dir();
    let p = hand_gltf(&dir, 4, "tri.bin");
    let json = std::fs::read_to_string(&p).unwrap();
    let want = vec![Vec3::new(10.0, 0.0, 0.0), Vec3::new(11.0, 0.0, 0.0), Vec3::new(10.0, 1.0, 0.0)];
    // No indices: the vertices in order make the triangles.
    write(&dir, "tri.gltf", json.replace(r#""indices":2,"#, "").as_bytes());
    let set = read_mesh_file(&p).unwrap();
    assert_eq!(face_corners(&set.meshes[1])[0], want);
    // The same three indices as u8 (bytes 60..63) and as u32 (60..72).
    let floats = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.25, 0.75, 1.0, 1.0, 0.0, 0.0];
    for (ty, idx) in [(5121, vec![0u8, 1, 2, 0, 0, 0, 0, 0]), (5125, [0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()).collect())] {
        let mut b = bin(&floats, &[]);
        b.extend(&idx);
        b.resize(72, 0);
        write(&dir, "tri.bin", &b);
        let j = json
            .replace(r#""componentType":5123"#, &format!(r#""componentType":{ty}"#))
            .replace(r#""byteOffset":60,"byteLength":8"#, r#""byteOffset":60,"byteLength":12"#)
            .replace(r#""byteLength":68"#, r#""byteLength":72"#);
        write(&dir, "tri.gltf", j.as_bytes());
        let set = read_mesh_file(&p).unwrap();
        assert_eq!(face_corners(&set.meshes[1])[0], want, "componentType {ty}");
    }
}

#[test]
fn gltf_bad_files_are_errors() {
    let dir = temp_dir();
    let e = err_of(&hand_gltf(&dir, 1, "tri.bin"));
    assert!(e.contains("tri.gltf") && e.contains("Lines") && e.contains("only triangles"), "{e}");
    let e = err_of(&hand_gltf(&dir, 4, "missing.bin"));
    assert!(e.contains("tri.gltf") && e.contains("buffer 0") && e.contains("missing.bin"), "{e}");
    // A buffer shorter than its byteLength.
    hand_gltf(&dir, 4, "tri.bin");
    write(&dir, "tri.bin", &[0u8; 20]);
    let e = err_of(&dir.join("tri.gltf"));
    assert!(e.contains("buffer 0 has 20 bytes"), "{e}");
    // An index past the vertices.
    let p = hand_gltf(&dir, 4, "tri.bin");
    let floats = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.25, 0.75, 1.0, 1.0, 0.0, 0.0];
    write(&dir, "tri.bin", &bin(&floats, &[0, 1, 7, 0]));
    let e = err_of(&p);
    assert!(e.contains("index 7") && e.contains("out of range"), "{e}");
}

#[test]
fn glb_round_trip_and_truncation() {
    let dir = temp_dir();
    let set = MeshSet { meshes: vec![sample_mesh()], ..MeshSet::default() };
    let p = dir.join("s.glb");
    write_mesh_file(&p, &set, &WriteOptions::default()).unwrap();
    let back = read_mesh_file(&p).unwrap();
    let (a, b) = (&set.meshes[0], &back.meshes[0]);
    // The quad is fan-triangulated from its first corner; attributes
    // survive (uvs flipped twice).
    assert_eq!(b.face_sizes, vec![3, 3, 3]);
    let want_tris = [[0u32, 1, 2], [0, 2, 3], [4, 5, 6]];
    for (t, w) in b.triangulate().iter().zip(want_tris) {
        for k in 0..3 {
            let (i, j) = (t[k] as usize, w[k] as usize);
            assert_eq!(b.positions[i], a.positions[j]);
            assert_eq!(b.normals[i], a.normals[j]);
            assert!((b.uvs[i][0] - a.uvs[j][0]).abs() < 1e-7 && (b.uvs[i][1] - a.uvs[j][1]).abs() < 1e-7);
        }
    }
    let bytes = std::fs::read(&p).unwrap();
    for cut in [0, 7, 11, 12, 19, 40, bytes.len() - 1] {
        let q = write(&dir, "cut.glb", &bytes[..cut]);
        let e = err_of(&q);
        assert!(e.contains("cut.glb"), "{cut}: {e}");
    }
    let q = write(&dir, "cut.glb", &bytes[..bytes.len() - 1]);
    assert!(err_of(&q).contains("truncated GLB"));
}

#[test]
fn gltf_z_up_set_is_turned_to_y_up() {
    let dir = temp_dir();
    let mut m = sample_mesh();
    m.normals.clear();
    let set = MeshSet { meshes: vec![m.clone()], up_axis: Some(UpAxis::Z), meters_per_unit: Some(0.01) };
    let p = dir.join("z.gltf");
    write_mesh_file(&p, &set, &WriteOptions::default()).unwrap();
    let back = read_mesh_file(&p).unwrap();
    // (x, y, z) in centimetres, Z up → (x, z, −y) metres, Y up.
    for (b, a) in back.meshes[0].positions.iter().zip(&m.positions) {
        let want = Vec3::new(a.x, a.z, -a.y) * 0.01;
        assert!(close(*b, want), "{b} vs {want}");
    }
}

// ---- USD ----

const STAGE: &str = r#"#usda 1.0
(
    upAxis = "Z"
    metersPerUnit = 0.01
)

def Xform "W" (
    kind = "component"
)
{
    double3 xformOp:translate = (1, 2, 3)
    float xformOp:rotateZ = 90
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateZ"]

    def Mesh "m"
    {
        int[] faceVertexCounts = [4, 3]
        int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 2]
        normal3f[] normals = [(0, 0, 1), (1, 0, 0)] (
            interpolation = "uniform"
        )
        point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)]
        texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)] (
            interpolation = "faceVarying"
        )
        int[] primvars:st:indices = [0, 1, 2, 3, 4, 4, 4]
        rel material:binding = </W/mat>
    }
}

over "Hidden"
{
    def Mesh "ignored" { point3f[] points = [(0, 0, 0)] }
}
"#;

#[test]
fn usda_transforms_and_face_varying() {
    let dir = temp_dir();
    let set = read_mesh_file(&write(&dir, "s.usda", STAGE.as_bytes())).unwrap();
    assert_eq!(set.up_axis, Some(UpAxis::Z));
    assert_eq!(set.meters_per_unit, Some(0.01));
    assert_eq!(set.meshes.len(), 1, "the prim under `over` is not defined");
    let m = &set.meshes[0];
    assert_eq!(m.name, "m");
    // Rotate 90° about z, then translate (1, 2, 3): (x, y, z) → (1 − y, 2 + x, 3 + z).
    let world = |p: Vec3| Vec3::new(1.0 - p.y, 2.0 + p.x, 3.0 + p.z);
    let pts = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
    let c = face_corners(m);
    for (got, want) in c.concat().iter().zip([0, 1, 2, 3, 1, 4, 2].map(|i| world(pts[i]))) {
        assert!(close(*got, want), "{got} vs {want}");
    }
    // Points 1 and 2 carry two normals and two uvs: 4 + 3 vertices.
    assert_eq!(m.positions.len(), 7);
    let f1 = &m.indices[4..7];
    for &i in f1 {
        assert_eq!(m.uvs[i as usize], [0.5, 0.5]);
        // The uniform normal (1,0,0) turned by 90° about z.
        assert!(close(m.normals[i as usize], Vec3::Y));
    }
    assert_eq!(m.uvs[m.indices[2] as usize], [1.0, 1.0]);
}

#[test]
fn usda_round_trip_is_exact() {
    let dir = temp_dir();
    let mut second = sample_mesh();
    second.name = "two words".into();
    second.uvs.clear();
    let set = MeshSet { meshes: vec![sample_mesh(), second], up_axis: Some(UpAxis::Z), meters_per_unit: Some(0.01) };
    for name in ["r.usda", "r.obj"] {
        let p = dir.join(name);
        write_mesh_file(&p, &set, &WriteOptions::default()).unwrap();
        let back = read_mesh_file(&p).unwrap();
        assert_eq!(back.meshes.len(), 2);
        for (a, b) in set.meshes.iter().zip(&back.meshes) {
            assert_eq!(a.positions, b.positions, "{name}");
            assert_eq!(a.normals, b.normals, "{name}");
            assert_eq!(a.uvs, b.uvs, "{name}");
            assert_eq!(a.face_sizes, b.face_sizes, "{name}");
            assert_eq!(a.indices, b.indices, "{name}");
        }
        if name == "r.usda" {
            assert_eq!(back.up_axis, Some(UpAxis::Z));
            assert_eq!(back.meters_per_unit, Some(0.01));
            assert_eq!(back.meshes[1].name, "two_words");
        }
    }
}

#[test]
fn usda_bad_input_is_an_error() {
    let dir = temp_dir();
    let mesh = |body: &str| format!("#usda 1.0\ndef Mesh \"m\"\n{{\n{body}\n}}\n");
    for (text, want) in [
        ("#usda 1.0\ndef Mesh \"m\"\n{\n    int[] faceVertexCounts = [3, \n}\n".to_string(), "line 5"),
        ("#usda 1.0\ndef Mesh \"m\" {\n".to_string(), "not closed"),
        ("PLY\n".to_string(), "#usda"),
        (mesh("point3f[] points = [(0,0,0),(1,0,0),(0,1,0)]\nint[] faceVertexCounts = [3]\nint[] faceVertexIndices = [0, 1, 3]"), "entry 2 is 3, out of range for 3 points"),
        (mesh("point3f[] points = [(0,0,0),(1,0,0),(0,1,0)]\nint[] faceVertexCounts = [3]\nint[] faceVertexIndices = [0, 1]"), "add up to 3"),
        (mesh("point3f[] points.timeSamples = { 0: [(0,0,0)] }"), "only time samples"),
        (mesh("point3f[] points = [(0,0),(1,0,0)]"), "tuple of 3"),
        (mesh("point3f[] points = [(0,0,0),(1,0,0),(0,1,0)]\nint[] faceVertexCounts = [3]\nint[] faceVertexIndices = [0, 1, 2]\ntexCoord2f[] primvars:st = [(0,0)] (interpolation = \"vertex\")"), "needs 3"),
        ("#usda 1.0\ndef Xform \"x\" (references = @other.usda@) {}\n".to_string(), "references"),
    ] {
        let p = write(&dir, "bad.usda", text.as_bytes());
        let e = err_of(&p);
        assert!(e.contains("bad.usda") && e.contains(want), "{text:?}: {e}");
    }
}

/// `xform_stage.usdc` (made by usd-core, see PROVENANCE.md) in world
/// space from its construction: World = T(10,0,0)·Rz(90°)·S(2); Group =
/// orient (90° about x)·T(0,0,1); so a Quad point (x, y, z) lands at
/// World(Rx90(x, y, z + 1)) = World(x, −(z + 1), y) = (10 + 2(z + 1), 2x, 2y).
#[test]
fn usdc_from_usd_core_reads_with_transforms() {
    // `.usd` is told text or binary by its first bytes.
    let dir = temp_dir();
    std::fs::copy(data("xform_stage.usdc"), dir.join("binary.usd")).unwrap();
    std::fs::copy(data("xform_stage.usda"), dir.join("text.usd")).unwrap();
    for path in [data("xform_stage.usdc"), data("xform_stage.usda"), dir.join("binary.usd"), dir.join("text.usd")] {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let set = read_mesh_file(&path).unwrap();
        assert_eq!(set.up_axis, Some(UpAxis::Z), "{name}");
        assert_eq!(set.meters_per_unit, Some(0.01), "{name}");
        let quad = set.meshes.iter().find(|m| m.name == "Quad").unwrap();
        let pts = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
        let world = |p: Vec3| Vec3::new(10.0 + 2.0 * (p.z + 1.0), 2.0 * p.x, 2.0 * p.y);
        for (got, want) in face_corners(quad).concat().iter().zip([0, 1, 2, 3, 1, 4, 2].map(|i| world(pts[i]))) {
            assert!((*got - want).length() < 1e-5, "{name}: {got} vs {want}");
        }
        // The seam: point 1 has another uv in the triangle (st index 4
        // rather than 1); point 2 shares st index 2: 5 + 1 vertices.
        assert_eq!(quad.positions.len(), 6, "{name}");
        assert_eq!(quad.uvs[quad.indices[4] as usize], [1.0, 0.0]);
        assert_eq!(quad.uvs[quad.indices[1] as usize], [0.5, 0.0]);
        assert_eq!(quad.indices[2], quad.indices[6]);
        // Tri: transform (translate 5,6,7) then the inverse of T(1,1,1),
        // then World: p + (4, 5, 6) → (10 − 2y', 2x', 2z') with p' = p + (4,5,6).
        let tri = set.meshes.iter().find(|m| m.name == "Tri").unwrap();
        let world_t = |p: Vec3| {
            let q = p + Vec3::new(4.0, 5.0, 6.0);
            Vec3::new(10.0 - 2.0 * q.y, 2.0 * q.x, 2.0 * q.z)
        };
        for (got, want) in face_corners(tri)[0].iter().zip([Vec3::ZERO, Vec3::X, Vec3::Y].map(world_t)) {
            assert!((*got - want).length() < 1e-5, "{name}: {got} vs {want}");
        }
    }
}

#[test]
fn usdc_write_is_refused_and_bad_usdc_is_an_error() {
    let dir = temp_dir();
    let set = MeshSet { meshes: vec![sample_mesh()], ..MeshSet::default() };
    let e = format!("{:#}", write_mesh_file(&dir.join("o.usdc"), &set, &WriteOptions::default()).unwrap_err());
    assert!(e.contains("o.usdc") && e.contains("not supported"), "{e}");
    let bytes = std::fs::read(data("xform_stage.usdc")).unwrap();
    let p = write(&dir, "cut.usdc", &bytes[..bytes.len() / 2]);
    assert!(err_of(&p).contains("cut.usdc"));
}

// ---- io and plytool convert ----

#[test]
fn every_format_round_trips_the_sample() {
    let dir = temp_dir();
    let set = MeshSet { meshes: vec![sample_mesh()], ..MeshSet::default() };
    for name in ["a.ply", "a.ply.gz", "a.obj", "a.gltf", "a.glb", "a.usda", "a.usd"] {
        let p = dir.join(name);
        write_mesh_file(&p, &set, &WriteOptions::default()).unwrap();
        let back = read_mesh_file(&p).unwrap();
        let b = &back.meshes[0];
        assert!((b.area() - set.meshes[0].area()).abs() < 1e-6, "{name}");
        assert_eq!(b.triangle_count(), 3, "{name}");
        let mut got: Vec<[f32; 8]> = b
            .triangulate()
            .iter()
            .flatten()
            .map(|&i| {
                let (p, n, t) = (b.positions[i as usize], b.normals[i as usize], b.uvs[i as usize]);
                [p.x, p.y, p.z, n.x, n.y, n.z, t[0], (t[1] * 1e6).round() / 1e6]
            })
            .collect();
        let a = &set.meshes[0];
        let mut want: Vec<[f32; 8]> = a
            .triangulate()
            .iter()
            .flatten()
            .map(|&i| {
                let (p, n, t) = (a.positions[i as usize], a.normals[i as usize], a.uvs[i as usize]);
                [p.x, p.y, p.z, n.x, n.y, n.z, t[0], (t[1] * 1e6).round() / 1e6]
            })
            .collect();
        got.sort_by(|x, y| x.partial_cmp(y).unwrap());
        want.sort_by(|x, y| x.partial_cmp(y).unwrap());
        assert_eq!(got, want, "{name}");
    }
}

fn run_plytool(args: &[&str]) -> (i32, String, String) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = plytool::main(&args, &mut Ctx { out: &mut out, err: &mut err });
    (code, String::from_utf8_lossy(&out).into_owned(), String::from_utf8_lossy(&err).into_owned())
}

#[test]
fn plytool_convert_cli() {
    let dir = temp_dir();
    let src = data("polygons.obj");
    let dst = dir.join("p.ply");
    let (code, out, err) = run_plytool(&["convert", "--ascii", src.to_str().unwrap(), dst.to_str().unwrap()]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    let text = std::fs::read_to_string(&dst).unwrap();
    assert!(text.starts_with("ply\nformat ascii 1.0\n"), "{text}");
    let back = read_mesh_file(&dst).unwrap();
    // Both groups merged into one PLY mesh, polygons kept.
    assert_eq!(back.meshes[0].face_sizes, vec![6, 5, 3]);

    let (code, _, err) = run_plytool(&["convert", "--ascii", src.to_str().unwrap(), dir.join("p.obj").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.starts_with("Error: --ascii and --binary apply only to PLY output"), "{err}");

    let missing = dir.join("none.obj");
    let (code, _, err) = run_plytool(&["convert", missing.to_str().unwrap(), dst.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.starts_with("Error: ") && err.contains("none.obj"), "{err}");

    let (code, _, err) = run_plytool(&["convert", src.to_str().unwrap(), dir.join("x.stl").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("x.stl: unknown mesh format"), "{err}");

    let (code, _, err) = run_plytool(&["convert", src.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("expected an input and an output file") && err.contains("usage: plytool convert"), "{err}");
}

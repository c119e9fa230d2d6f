//! `plytool` (issue 6, spec §1.3) driven through the library: help and
//! usage texts and exit codes as pbrt-v4's `cmd/plytool.cpp` prints them
//! (its strings are the expected text), `cat` and `info` line by line
//! against pbrt-v4's format strings for hand-written files whose values
//! are known, `split` pieces that together are the input, and `displace`
//! checked against closed forms (a constant image moves every vertex by
//! exactly scale × value along its normal; no undisplaced edge reaches
//! `--edge-length`).

mod common;

use std::path::Path;

use common::{s, temp_dir};
use glam::Vec3;
use pbrt::image::{Image, ImageMetadata};
use pbrt::mesh::ply::{read_ply, read_tri_quad_ply, write_mesh_ply, PlyFormat, TriQuadMesh};
use pbrt::mesh::displace::{split_edges, TriMesh};
use pbrt::mesh::Mesh;
use pbrt::tools::plytool::{self, Ctx};

struct Out {
    code: i32,
    out: String,
    err: String,
}

fn run(args: &[&str]) -> Out {
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = plytool::main(&args, &mut Ctx { out: &mut out, err: &mut err });
    Out { code, out: String::from_utf8_lossy(&out).into_owned(), err: String::from_utf8_lossy(&err).into_owned() }
}

/// pbrt-v4's `help()` text, with our `convert` line.
const HELP: &str = "plytool provides a number of operations on PLY meshes.\n\nusage: plytool <command> [options]\n\n\
where <command> is:\n\ncat: Print a text representation of the mesh.\n\n\
convert: Convert a mesh between PLY, OBJ, glTF and USD.\n\n\
displace: Apply displacement mapping to a mesh.\n\ninfo: Print general information about the mesh.\n\n\
split: Split the mesh into multiple PLY files.\n\n\
\"plytool help <command>\" provides detailed information about <command>.\n";

#[test]
fn help_usage_and_exit_codes_as_pbrt() {
    for args in [&[][..], &["help"][..]] {
        let r = run(args);
        assert_eq!((r.code, r.out.as_str(), r.err.as_str()), (0, HELP, ""), "{args:?}");
    }
    let r = run(&["help", "cat", "info"]);
    assert_eq!(r.out, "usage: plytool cat <filename>\nusage: plytool info <filename...>\n");
    let r = run(&["help", "split"]);
    assert_eq!(
        r.out,
        "usage: plytool split [options] <filename>\n\noptions:\n\
         \x20 --maxfaces <n>    Maximum number of faces in an output PLY file.\n\
         \x20                   (Default: 1000000)\n\
         \x20 --outbase <name>  Base name for emitted PLY files.  Consecutive numbers\n\
         \x20                   and a \".ply\" suffix will be appended to <name>.\n\
         \x20                   (Default: based on <source.ply>.)\n"
    );
    let r = run(&["help", "displace"]);
    assert!(r.out.starts_with("usage: plytool displace [options] <filename>\n\noptions:\n  --scale <s>       Scale"));
    assert!(r.out.ends_with("  --outfile <name>  Filename name for emitted PLY file.\n"));
    for args in [&["help", "bogus"][..], &["bogus"][..]] {
        let r = run(args);
        assert_eq!((r.code, r.err.as_str(), r.out.as_str()), (1, "plytool: bogus: command unknown\n\n", HELP));
    }
    // Command-line mistakes print the general help, as pbrt-v4's usage() does.
    let r = run(&["cat"]);
    assert_eq!((r.code, r.err.as_str(), r.out.as_str()), (1, "plytool: must specify PLY filename.\n\n", HELP));
    let r = run(&["cat", "a.ply", "b.ply"]);
    assert_eq!(r.err, "plytool: b.ply: unexpected argument\n\n");
    let r = run(&["displace", "in.ply", "--image", "x.exr"]);
    assert_eq!((r.code, r.err.as_str()), (1, "plytool: must specify output PLY filename.\n\n"));
    let r = run(&["displace", "in.ply", "--outfile", "o.ply"]);
    assert_eq!(r.err, "plytool: must specify image displacement map.\n\n");
    let r = run(&["displace", "--outfile", "o.ply"]);
    assert_eq!(r.err, "plytool: must specify source PLY filename.\n\n");
    let r = run(&["displace", "a.ply", "b.ply"]);
    assert_eq!(r.err, "plytool: unexpected argument \"b.ply\"\n\n");
    let r = run(&["displace", "a.ply", "--scale"]);
    assert_eq!(r.err, "plytool: missing value after --scale argument\n\n");
    let r = run(&["split", "--maxfaces=lots", "a.ply"]);
    assert_eq!(r.err, "plytool: invalid value \"lots\" for --maxfaces argument\n\n");
    let r = run(&["split"]);
    assert_eq!(r.err, "plytool: must specify source PLY filename.\n\n");
    // A file that cannot be read: pbrt-v4's ErrorExit, exit 1.
    let r = run(&["info", "/nonexistent/m.ply"]);
    assert_eq!(r.code, 1);
    assert!(r.err.starts_with("Error: /nonexistent/m.ply: "), "{}", r.err);
}

/// A hand-written ASCII file: 6 vertices (vertex 5 unused) with normals
/// and uvs, a triangle, a quad and a pentagon.
const CAT_PLY: &str = "ply\nformat ascii 1.0\nelement vertex 6\n\
    property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
    property float u\nproperty float v\n\
    element face 3\nproperty list uchar int vertex_indices\nend_header\n\
    0 0 0 0 0 1 0 0\n\
    0.5 -1.25 3 0 1 0 1 0\n\
    2 0.1 -1 1 0 0 0.25 0.75\n\
    -1 4 0 0 0 -1 1e-07 1\n\
    1 1 1 0.6 0.8 0 0.5 0.5\n\
    100 200 300 0 0 1 0 0\n\
    3 0 1 2\n4 1 2 3 4\n5 0 1 2 3 4\n";

#[test]
fn cat_prints_pbrts_lines() {
    let dir = temp_dir("plytool-cat");
    let f = dir.join("m.ply");
    std::fs::write(&f, CAT_PLY).unwrap();
    let r = run(&["cat", s(&f)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let want = "Triangle: 0 1 2\n\
        Quad: 1 2 4 3\n\
        Vertex position 0: [ 0, 0, 0 ]\n\
        Vertex position 1: [ 0.5, -1.25, 3 ]\n\
        Vertex position 2: [ 2, 0.1, -1 ]\n\
        Vertex position 3: [ -1, 4, 0 ]\n\
        Vertex position 4: [ 1, 1, 1 ]\n\
        Vertex position 5: [ 100, 200, 300 ]\n\
        Vertex normal 0: [ 0, 0, 1 ]\n\
        Vertex normal 1: [ 0, 1, 0 ]\n\
        Vertex normal 2: [ 1, 0, 0 ]\n\
        Vertex normal 3: [ 0, 0, -1 ]\n\
        Vertex normal 4: [ 0.6, 0.8, 0 ]\n\
        Vertex normal 5: [ 0, 0, 1 ]\n\
        Vertex uv 0: [ 0, 0 ]\n\
        Vertex uv 1: [ 1, 0 ]\n\
        Vertex uv 2: [ 0.25, 0.75 ]\n\
        Vertex uv 3: [ 1e-7, 1 ]\n\
        Vertex uv 4: [ 0.5, 0.5 ]\n\
        Vertex uv 5: [ 0, 0 ]\n";
    for (got, want) in r.out.lines().zip(want.lines()) {
        assert_eq!(got, want);
    }
    assert_eq!(r.out, want);
    // The pentagon is skipped with pbrt-v4's warning.
    assert_eq!(r.err, "Warning: plymesh: Ignoring face with 5 vertices (only triangles and quads are supported!)\n");
}

#[test]
fn info_prints_pbrts_lines_for_ply_and_other_formats() {
    let dir = temp_dir("plytool-info");
    let f = dir.join("m.ply");
    std::fs::write(&f, CAT_PLY).unwrap();
    // The same mesh as OBJ, without the unused vertex (our OBJ reader
    // keeps only the vertices faces use) and without normals and uvs.
    let obj = dir.join("m.obj");
    std::fs::write(&obj, "v 0 0 0\nv 0.5 -1.25 3\nv 2 0.1 -1\nv -1 4 0\nv 1 1 1\nf 1 2 3\nf 2 3 4 5\nf 1 2 3 4 5\n")
        .unwrap();
    let r = run(&["info", s(&f), s(&obj)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let block = |name: &str, nv: usize, attrs: usize, notice: &str, hi: &str| {
        format!(
            "{name}:\n\tTriangles: 1\n\tQuads: 1\n\tVertex positions: {nv}\n\tVertex normals: {attrs}\n\
             \tVertex uvs: {attrs}\n\tFace indices: 0\n{notice}\tBounding box: [ [ -1, -1.25, -1 ] - {hi} ]\n"
        )
    };
    let want = block(s(&f), 6, 6, "Notice: vertex 5 is not used.\n", "[ 100, 200, 300 ]")
        + &block(s(&obj), 5, 0, "", "[ 2, 4, 3 ]");
    for (got, want) in r.out.lines().zip(want.lines()) {
        assert_eq!(got, want);
    }
    assert_eq!(r.out, want);
    // No files: nothing printed, as pbrt-v4.
    let r = run(&["info"]);
    assert_eq!((r.code, r.out.as_str()), (0, ""));
}

/// A sphere of radius 1 with radial normals and lat-long uvs, `rings` ×
/// `segs` quads as triangle pairs.
fn sphere(rings: usize, segs: usize) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let th = std::f32::consts::PI * r as f32 / rings as f32;
        for k in 0..=segs {
            let ph = 2.0 * std::f32::consts::PI * k as f32 / segs as f32;
            let p = Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            m.positions.push(p);
            m.normals.push(p.normalize());
            m.uvs.push([k as f32 / segs as f32, r as f32 / rings as f32]);
        }
    }
    let row = segs as u32 + 1;
    for r in 0..rings as u32 {
        for k in 0..segs as u32 {
            let a = r * row + k;
            m.face_sizes.extend([3, 3]);
            m.indices.extend([a, a + row, a + 1, a + 1, a + row, a + row + 1]);
        }
    }
    m
}

#[test]
fn split_pieces_together_are_the_input() {
    let dir = temp_dir("plytool-split");
    let f = dir.join("ball.ply");
    let mesh = sphere(5, 4); // 40 triangles
    write_mesh_ply(&f, &mesh, PlyFormat::BinaryLittleEndian).unwrap();
    let r = run(&["split", "--maxfaces", "12", s(&f)]);
    assert_eq!(r.code, 0, "{}", r.err);
    // 40 faces, ceil(40 / 12) = 4 meshes of 40 / 4 = 10.
    assert_eq!(r.err, format!("{}: mesh has 40 faces and will be split into 4 meshes.\n", s(&f)));
    let mut tris: Vec<[Vec3; 3]> = Vec::new();
    let mut tri_uvs: Vec<[[f32; 2]; 3]> = Vec::new();
    for i in 0..4 {
        let piece = dir.join(format!("ball-{i:03}.ply"));
        let p = read_tri_quad_ply(&piece).unwrap().mesh;
        assert_eq!(p.triangle_count(), 10);
        // Every vertex of a piece is used, and numbered in order of first use.
        let mut seen = 0;
        for &v in &p.tri_indices {
            assert!(v <= seen);
            seen = seen.max(v + 1);
        }
        assert_eq!(seen as usize, p.p.len());
        for t in p.tri_indices.chunks_exact(3) {
            tris.push([0, 1, 2].map(|k| p.p[t[k] as usize]));
            tri_uvs.push([0, 1, 2].map(|k| p.uv[t[k] as usize]));
            for &v in t {
                let v = v as usize;
                assert_eq!(p.n[v], p.p[v].normalize(), "normals travel with their vertices");
            }
        }
    }
    let want: Vec<[Vec3; 3]> = mesh.triangulate().iter().map(|t| t.map(|i| mesh.positions[i as usize])).collect();
    let want_uv: Vec<[[f32; 2]; 3]> = mesh.triangulate().iter().map(|t| t.map(|i| mesh.uvs[i as usize])).collect();
    assert_eq!(tris, want);
    assert_eq!(tri_uvs, want_uv);

    // --outbase, and a mesh small enough not to split.
    let r = run(&["split", "--outbase", s(&dir.join("part")), "--maxfaces=39", s(&f)]);
    assert_eq!(r.code, 0);
    assert!(dir.join("part-001.ply").exists() && !dir.join("part-002.ply").exists());
    let r = run(&["split", s(&f)]);
    assert_eq!((r.code, r.err), (0, format!("{}: mesh has 40 faces and so has not been split up.\n", s(&f))));

    // Quads and face indices are refused, as pbrt-v4 does.
    let quad = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::ONE, Vec3::Y],
        face_sizes: vec![4],
        indices: vec![0, 1, 2, 3],
        ..Default::default()
    };
    let qf = dir.join("quad.ply");
    write_mesh_ply(&qf, &quad, PlyFormat::Ascii).unwrap();
    let r = run(&["split", s(&qf)]);
    assert_eq!(
        (r.code, r.err),
        (1, format!("{}: sorry, mesh has quad faces. plytool currently only supports triangle meshes.\n", s(&qf)))
    );
    let mut with_fi = mesh.clone();
    with_fi.face_indices = vec![1; 40];
    write_mesh_ply(&qf, &with_fi, PlyFormat::Ascii).unwrap();
    let r = run(&["split", "--maxfaces", "10", s(&qf)]);
    assert_eq!(
        (r.code, r.err),
        (1, format!("{}: sorry, mesh has faceIndices, which are not currently supported by plytool.\n", s(&qf)))
    );
}

/// A constant RGB float image written as PFM, its channels averaging to
/// `value` (R = value − 0.25, G = value, B = value + 0.25).
fn constant_image(dir: &Path, value: f32) -> std::path::PathBuf {
    let path = dir.join("disp.pfm");
    let px = [value - 0.25, value, value + 0.25];
    let im = Image::from_f32(px.iter().copied().cycle().take(3 * 8 * 4).collect(), [8, 4], &["R", "G", "B"]).unwrap();
    pbrt::image::write(&im, &ImageMetadata::default(), &path).unwrap();
    path
}

/// Checks every undisplaced edge of `undisplaced` positions under `tris`.
fn edges_shorter_than(positions: &[Vec3], tris: &[i32], max: f32) {
    for t in tris.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (positions[t[k] as usize], positions[t[(k + 1) % 3] as usize]);
            assert!(a.distance(b) < max, "edge of length {} (max {max})", a.distance(b));
        }
    }
}

#[test]
fn displace_with_a_constant_image_moves_every_vertex_by_scale_times_value() {
    let dir = temp_dir("plytool-displace");
    let value = 0.375f32;
    let img = constant_image(&dir, value);

    // A flat 3 × 3 grid in z = 0 with normals +z, as quads: every vertex
    // must rise to z = scale · value, and stay inside the square.
    let mut grid = Mesh::default();
    for j in 0..4 {
        for i in 0..4 {
            grid.positions.push(Vec3::new(i as f32, j as f32, 0.0));
            grid.normals.push(Vec3::Z);
            grid.uvs.push([i as f32 / 3.0, j as f32 / 3.0]);
        }
    }
    for j in 0..3u32 {
        for i in 0..3u32 {
            let a = 4 * j + i;
            grid.face_sizes.push(4);
            grid.indices.extend([a, a + 1, a + 5, a + 4]);
        }
    }
    let f = dir.join("grid.ply");
    write_mesh_ply(&f, &grid, PlyFormat::Ascii).unwrap();
    let out = dir.join("grid-d.ply");
    let scale = 2.5f32;
    let r = run(&["displace", "--scale", "2.5", "--edge-length=0.3", "--image", s(&img), "--outfile", s(&out), s(&f)]);
    assert_eq!((r.code, r.err.as_str()), (0, ""));
    let d = read_ply(&out).unwrap();
    assert_eq!(d.header.format, PlyFormat::native());
    let m = d.mesh;
    assert!(m.is_triangles() && m.face_indices.is_empty());
    assert_eq!((m.normals.len(), m.uvs.len()), (m.positions.len(), m.positions.len()));
    // The edges of a unit square cell split until below 0.3: at least
    // (1 / 0.3)² · 2 triangles per cell.
    assert!(m.face_count() >= 9 * 2 * 12, "{} triangles", m.face_count());
    let want_z = scale * value;
    for p in &m.positions {
        assert!((p.z - want_z).abs() <= 1e-6 * want_z, "z = {} (want {want_z})", p.z);
        assert!((0.0..=3.0).contains(&p.x) && (0.0..=3.0).contains(&p.y));
    }
    // A plane stays a plane: recomputed normals are +z.
    for n in &m.normals {
        assert!((*n - Vec3::Z).length() < 1e-5, "{n}");
    }
    let flat: Vec<Vec3> = m.positions.iter().map(|p| Vec3::new(p.x, p.y, 0.0)).collect();
    let tris: Vec<i32> = m.indices.iter().map(|&i| i as i32).collect();
    edges_shorter_than(&flat, &tris, 0.3);

    // A sphere, through the library function: each output vertex is the
    // refined vertex (edges bisected until shorter than the limit) moved
    // by scale · value along the refined vertex's normal.
    let ball = sphere(6, 8);
    let (tq, _) = TriQuadMesh::from_mesh(ball).unwrap();
    let image = Image::from_f32(vec![value; 4], [2, 2], &["R"]).unwrap();
    let opts = plytool::displace::Options {
        scale: -0.5,
        uv_scale: 3.0,
        edge_length: 0.2,
        image: String::new(),
        outfile: String::new(),
        filename: String::new(),
    };
    let tri = TriMesh {
        positions: tq.p.clone(),
        normals: tq.n.clone(),
        uvs: tq.uv.clone(),
        triangles: tq.tri_indices.chunks_exact(3).map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        face_indices: Vec::new(),
    };
    let refined = split_edges(&tri, 0.2).unwrap();
    let out = plytool::displace::displace_mesh(tq, &image, &opts).unwrap();
    let moved = opts.scale * value;
    assert_eq!(out.p.len(), refined.positions.len());
    assert!(out.p.len() > 4 * tri.positions.len());
    for (i, p) in out.p.iter().enumerate() {
        let want = refined.positions[i] + moved * refined.normals[i];
        assert!((*p - want).length() <= 1e-6, "vertex {i}: {p} vs {want}");
    }
    let flat: Vec<i32> = refined.triangles.iter().flatten().map(|&i| i as i32).collect();
    assert_eq!(out.tri_indices, flat);
    edges_shorter_than(&refined.positions, &flat, 0.2);

    // No uvs: pbrt-v4's fatal error.
    let mut no_uv = grid.clone();
    no_uv.uvs.clear();
    write_mesh_ply(&f, &no_uv, PlyFormat::Ascii).unwrap();
    let r = run(&["displace", "--image", s(&img), "--outfile", s(&dir.join("x.ply")), s(&f)]);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("Vertex uvs are currently required by Displace(). Sorry."), "{}", r.err);
    // A non-positive edge length is refused (pbrt-v4 would never stop).
    write_mesh_ply(&f, &grid, PlyFormat::Ascii).unwrap();
    let r = run(&["displace", "--edge-length", "0", "--image", s(&img), "--outfile", s(&dir.join("x.ply")), s(&f)]);
    assert_eq!(r.code, 1);
    assert!(r.err.starts_with("Error: "), "{}", r.err);
}

//! PLY load throughput (issue 6): a binary little-endian PLY of a finely
//! tessellated sphere (≥ 5 M triangles, positions, normals and uvs, `list
//! uchar int` faces, about 150 MB) read into the general `Mesh`
//! (`read_ply`) and into pbrt-v4's `TriQuadMesh` (`read_tri_quad_ply`);
//! also the same mesh gzip-compressed, big-endian and ASCII (a smaller
//! mesh for ASCII), and the binary write.
//!
//! ```text
//! cargo run --release --example ply_bench [-- [--tris N] [--keep DIR]]
//! ```
//!
//! `--tris` sets the triangle count (default 5,000,000); `--keep DIR` keeps
//! the generated files in DIR and reuses them next time (default: a
//! temporary folder, removed afterwards). MB/s is file bytes per second of
//! wall time, the best of three runs, with the very first run beside it
//! (see `report`). Target: ≥ 500 MB/s binary.

use std::f32::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use pbrt::mesh::ply::{read_ply, read_tri_quad_ply, write_mesh_ply, PlyFormat};
use pbrt::mesh::Mesh;

/// A latitude-longitude unit sphere with `rings` × `segments` quads, each
/// split into two triangles (poles included as degenerate-free fans would
/// complicate nothing here; the triangles at the poles are thin, that is all).
fn sphere(rings: usize, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let theta = PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = 2.0 * PI * s as f32 / segments as f32;
            let p = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            m.positions.push(p);
            m.normals.push(p);
            m.uvs.push([s as f32 / segments as f32, r as f32 / rings as f32]);
        }
    }
    let row = segments as u32 + 1;
    for r in 0..rings as u32 {
        for s in 0..segments as u32 {
            let a = r * row + s;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            m.face_sizes.extend([3, 3]);
            m.indices.extend([a, c, b, b, c, d]);
        }
    }
    m
}

/// Wall times of `n` runs of `f`: (first, best), and the last result.
fn timed<T>(n: usize, mut f: impl FnMut() -> T) -> ((f64, f64), T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = f();
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    let best = times.iter().copied().fold(f64::INFINITY, f64::min);
    ((times[0], best), last.expect("at least one run"))
}

/// One line: best of the runs, and the first run, whose output arrays
/// come fresh from the kernel (page faults included) as in a process that
/// loads one mesh; later runs reuse memory the allocator kept.
fn report(what: &str, file: &Path, tris: usize, (first, best): (f64, f64)) {
    let mb = std::fs::metadata(file).map(|m| m.len() as f64 / 1e6).unwrap_or(0.0);
    println!(
        "  {what:<34} {:>6.0} MB/s {:>6.2} Mtriangles/s   first run {:>5.0} MB/s   ({mb:.1} MB in {:.3} s)",
        mb / best,
        tris as f64 / 1e6 / best,
        mb / first,
        best
    );
}

/// Writes `mesh` to `path` unless a file is already there.
fn ensure(path: &Path, mesh: &Mesh, format: PlyFormat, gzip: bool) {
    if path.exists() {
        return;
    }
    if gzip {
        let mut raw = Vec::new();
        pbrt::mesh::ply::write_mesh_ply_to(&mut raw, mesh, format).expect("encode");
        let f = std::fs::File::create(path).expect("create");
        let mut gz = flate2::write::GzEncoder::new(f, flate2::Compression::fast());
        std::io::Write::write_all(&mut gz, &raw).expect("write");
        gz.finish().expect("finish");
    } else {
        write_mesh_ply(path, mesh, format).expect("write");
    }
}

fn main() {
    let mut tris = 5_000_000usize;
    let mut keep: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--tris" => tris = args.next().and_then(|v| v.parse().ok()).expect("--tris N"),
            "--keep" => keep = args.next().map(PathBuf::from),
            other => panic!("unknown argument {other}"),
        }
    }
    let dir = keep.clone().unwrap_or_else(|| std::env::temp_dir().join(format!("ply_bench.{}", std::process::id())));
    std::fs::create_dir_all(&dir).expect("create the bench folder");

    // rings × segments × 2 ≥ tris with segments = 2 × rings.
    let rings = ((tris as f64 / 4.0).sqrt().ceil() as usize).max(2);
    let mesh = sphere(rings, 2 * rings);
    let nt = mesh.face_count();
    println!(
        "sphere: {} vertices, {} triangles (positions, normals, uvs; list uchar int faces)",
        mesh.positions.len(),
        nt
    );

    let le = dir.join(format!("sphere-{nt}-le.ply"));
    let t = Instant::now();
    let existed = le.exists();
    ensure(&le, &mesh, PlyFormat::BinaryLittleEndian, false);
    if !existed {
        let s = t.elapsed().as_secs_f64();
        report("write binary little endian", &le, nt, (s, s));
    }
    let be = dir.join(format!("sphere-{nt}-be.ply"));
    ensure(&be, &mesh, PlyFormat::BinaryBigEndian, false);
    let gz = dir.join(format!("sphere-{nt}-le.ply.gz"));
    ensure(&gz, &mesh, PlyFormat::BinaryLittleEndian, true);
    let small = sphere(rings / 4, rings / 2);
    let ascii = dir.join(format!("sphere-{}-ascii.ply", small.face_count()));
    ensure(&ascii, &small, PlyFormat::Ascii, false);
    drop(mesh);

    let (s, m) = timed(3, || read_ply(&le).expect("read"));
    assert_eq!(m.mesh.face_count(), nt);
    drop(m);
    report("read_ply binary little endian", &le, nt, s);
    let (s, m) = timed(3, || read_tri_quad_ply(&le).expect("read"));
    assert_eq!(m.mesh.triangle_count(), nt);
    drop(m);
    report("read_tri_quad_ply little endian", &le, nt, s);
    let (s, _) = timed(3, || read_ply(&be).expect("read"));
    report("read_ply binary big endian", &be, nt, s);
    let (s, _) = timed(3, || read_ply(&gz).expect("read"));
    report("read_ply gzip (compressed bytes)", &gz, nt, s);
    let (s, _) = timed(3, || read_ply(&ascii).expect("read"));
    report("read_ply ascii", &ascii, small.face_count(), s);

    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

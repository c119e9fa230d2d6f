//! Intersects a batch of rays with a mesh through one of our accelerators,
//! for checks against other ray casters (tests/python/test_accel_rays.py).
//!
//!     ray_query MESH RAYS OUT [--accel bvh|kdtree] [--splitmethod sah|hlbvh|middle|equal]
//!               [--layout wide|binary] [--maxnodeprims N]
//!
//! MESH: any mesh file the mesh module reads (PLY, OBJ, glTF, USD), faces
//! triangulated, or `.bin`: u32 vertex count, u32 triangle count, the
//! positions as f32 triples, the indices as u32 triples. RAYS: u32 count,
//! then per ray 7 f32 (origin, direction, t_max; t_max may be inf). OUT:
//! per ray f32 distance of the closest hit (inf for none), i32 triangle
//! (-1 for none), i32 any-hit answer (0 or 1). All little-endian.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use glam::Vec3;
use rayon::prelude::*;

use pbrt::accel::testing::TriangleMesh;
use pbrt::accel::{source_bounds, Accelerator, Bvh, BvhParams, KdTree, KdTreeParams, SplitMethod, WideBvh};
use pbrt::geometry::Ray;

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]])
}

fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_bits(u32_at(b, i))
}

/// Reads a mesh: `.bin` as documented above, anything else with the mesh
/// readers.
fn read_mesh(path: &Path) -> Result<TriangleMesh> {
    if path.extension().is_some_and(|e| e == "bin") {
        let b = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
        if b.len() < 8 {
            bail!("{}: shorter than its 8-byte header", path.display());
        }
        let (nv, nt) = (u32_at(&b, 0) as usize, u32_at(&b, 1) as usize);
        if b.len() as u64 != 8 + 12 * (nv as u64 + nt as u64) {
            bail!("{}: {} bytes, expected {} for {nv} vertices and {nt} triangles", path.display(), b.len(), 8 + 12 * (nv + nt));
        }
        let positions = (0..nv).map(|i| Vec3::new(f32_at(&b, 2 + 3 * i), f32_at(&b, 3 + 3 * i), f32_at(&b, 4 + 3 * i))).collect();
        let base = 2 + 3 * nv;
        let indices: Vec<[u32; 3]> =
            (0..nt).map(|i| [u32_at(&b, base + 3 * i), u32_at(&b, base + 3 * i + 1), u32_at(&b, base + 3 * i + 2)]).collect();
        if let Some(t) = indices.iter().position(|t| t.iter().any(|&v| v as usize >= nv)) {
            bail!("{}: triangle {t} has a vertex index out of range (vertex count {nv})", path.display());
        }
        return Ok(TriangleMesh { positions, indices });
    }
    let set = pbrt::mesh::io::read_mesh_file(path)?;
    let mesh = pbrt::mesh::io::merge_meshes(&set);
    Ok(TriangleMesh { indices: mesh.triangulate(), positions: mesh.positions })
}

fn read_rays(path: &Path) -> Result<Vec<(Ray, f32)>> {
    let b = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if b.len() < 4 {
        bail!("{}: shorter than its 4-byte header", path.display());
    }
    let n = u32_at(&b, 0) as usize;
    if b.len() as u64 != 4 + 28 * n as u64 {
        bail!("{}: {} bytes, expected {} for {n} rays", path.display(), b.len(), 4 + 28 * n);
    }
    Ok((0..n)
        .map(|i| {
            let f = |k| f32_at(&b, 1 + 7 * i + k);
            (Ray::new(Vec3::new(f(0), f(1), f(2)), Vec3::new(f(3), f(4), f(5))), f(6))
        })
        .collect())
}

struct Options {
    accel: String,
    split: SplitMethod,
    wide: bool,
    max_prims: usize,
    files: Vec<String>,
}

fn parse_args(args: &[String]) -> Result<Options> {
    let mut o = Options { accel: "bvh".into(), split: SplitMethod::Sah, wide: true, max_prims: 4, files: Vec::new() };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().with_context(|| format!("{a} needs a value"));
        match a.as_str() {
            "--accel" => o.accel = value()?.clone(),
            "--splitmethod" => {
                let v = value()?;
                o.split = SplitMethod::from_name(v).with_context(|| format!("unknown split method {v}"))?;
            }
            "--layout" => o.wide = value()? == "wide",
            "--maxnodeprims" => o.max_prims = value()?.parse().context("--maxnodeprims needs a number")?,
            f if !f.starts_with("--") => o.files.push(f.to_string()),
            f => bail!("unknown option {f}"),
        }
    }
    if o.files.len() != 3 {
        bail!("usage: ray_query MESH RAYS OUT [--accel bvh|kdtree] [--splitmethod M] [--layout wide|binary] [--maxnodeprims N]");
    }
    Ok(o)
}

fn run(args: &[String]) -> Result<()> {
    let o = parse_args(args)?;
    let mesh = read_mesh(Path::new(&o.files[0]))?;
    let rays = read_rays(Path::new(&o.files[1]))?;
    let bounds = source_bounds(&mesh);
    let accel = match o.accel.as_str() {
        "bvh" => {
            let bvh = Bvh::build(&bounds, &BvhParams { max_prims_in_node: o.max_prims.clamp(1, 255), split_method: o.split });
            if o.wide {
                Accelerator::Wide(WideBvh::from_bvh(&bvh))
            } else {
                Accelerator::Bvh(bvh)
            }
        }
        "kdtree" => Accelerator::KdTree(KdTree::build(&bounds, &KdTreeParams::default())),
        a => bail!("unknown accelerator {a}"),
    };
    let out: Vec<u8> = rays
        .par_iter()
        .flat_map_iter(|(r, t_max)| {
            let (t, prim) = accel.intersect(&mesh, r, *t_max).map_or((f32::INFINITY, -1), |h| (h.0, h.1 as i32));
            let any = accel.intersect_p(&mesh, r, *t_max) as i32;
            let mut rec = [0u8; 12];
            rec[..4].copy_from_slice(&t.to_le_bytes());
            rec[4..8].copy_from_slice(&prim.to_le_bytes());
            rec[8..].copy_from_slice(&any.to_le_bytes());
            rec
        })
        .collect();
    std::fs::write(&o.files[2], out).with_context(|| format!("{}: cannot write", o.files[2]))?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

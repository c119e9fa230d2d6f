//! Accelerator benchmark (issue 6): BVH build time and ray throughput.
//!
//!     ray_bench [--mesh FILE] [--nu N] [--nv N] [--rays N] [--kdtree] [--methods sah,hlbvh,...]
//!               [--dump DIR]
//!
//! The mesh is a bumpy torus of `2 nu nv` triangles (default 2000 × 1280,
//! 5.12 M) or any mesh file the mesh readers take. Reported: build time
//! and Mtriangles/s for each split method with 1 thread and with all
//! threads; then Mrays/s, 1 and 2 threads, closest hit and any hit, for
//! coherent rays (a pinhole camera's 1024 × 1024 grid aimed at the mesh)
//! and incoherent rays (origins uniform in the bounds, uniform
//! directions), for the binary and the 4-wide layout, each over the
//! indexed mesh (vertices read through the index buffer, as a renderer's
//! mesh) and over a leaf-ordered triangle soup. `--kdtree` adds the
//! kd-tree (its build is serial and slow on millions of triangles).
//! `--dump DIR` writes the mesh and both ray sets in `ray_query`'s formats
//! (`mesh.bin`, `camera.bin`, `random.bin`) for other ray casters to time
//! the same work.

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use pbrt::accel::testing::{camera_rays, random_rays, torus_mesh, TriangleMesh};
use pbrt::accel::{source_bounds, Accelerator, Bvh, BvhParams, KdTree, KdTreeParams, PrimitiveSource, SplitMethod, WideBvh};
use pbrt::geometry::{Bounds3f, Ray};

struct Args {
    mesh: Option<String>,
    nu: u32,
    nv: u32,
    rays: usize,
    kdtree: bool,
    methods: Vec<SplitMethod>,
    dump: Option<String>,
}

fn parse_args() -> Args {
    let mut a = Args { mesh: None, nu: 2000, nv: 1280, rays: 1 << 20, kdtree: false, methods: vec![SplitMethod::Sah, SplitMethod::Hlbvh], dump: None };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    let num = |s: &str| -> u64 { s.parse().unwrap_or_else(|_| panic!("not a number: {s}")) };
    while i < argv.len() {
        let v = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--mesh" => a.mesh = Some(v),
            "--dump" => a.dump = Some(v),
            "--nu" => a.nu = num(&v) as u32,
            "--nv" => a.nv = num(&v) as u32,
            "--rays" => a.rays = num(&v) as usize,
            "--methods" => a.methods = v.split(',').map(|m| SplitMethod::from_name(m).expect("unknown split method")).collect(),
            "--kdtree" => {
                a.kdtree = true;
                i += 1;
                continue;
            }
            o => panic!("unknown option {o}"),
        }
        i += 2;
    }
    a
}

fn load_mesh(a: &Args) -> (TriangleMesh, String) {
    match &a.mesh {
        Some(f) => {
            let set = pbrt::mesh::io::read_mesh_file(Path::new(f)).unwrap_or_else(|e| panic!("{e:#}"));
            let m = pbrt::mesh::io::merge_meshes(&set);
            (TriangleMesh { indices: m.triangulate(), positions: m.positions }, f.clone())
        }
        None => (torus_mesh(a.nu, a.nv, 37.0), format!("bumpy torus {} x {}", a.nu, a.nv)),
    }
}

/// Writes the mesh and rays in `ray_query`'s little-endian formats.
fn dump(dir: &str, mesh: &TriangleMesh, sets: &[(&str, &[Ray])]) -> std::io::Result<()> {
    let words = |v: &mut Vec<u8>, w: &[u32]| w.iter().for_each(|x| v.extend_from_slice(&x.to_le_bytes()));
    let mut m = Vec::new();
    words(&mut m, &[mesh.positions.len() as u32, mesh.indices.len() as u32]);
    mesh.positions.iter().for_each(|p| words(&mut m, &p.to_array().map(f32::to_bits)));
    mesh.indices.iter().for_each(|t| words(&mut m, t));
    std::fs::create_dir_all(dir)?;
    std::fs::write(Path::new(dir).join("mesh.bin"), m)?;
    for (name, rays) in sets {
        let mut b = Vec::new();
        words(&mut b, &[rays.len() as u32]);
        for r in *rays {
            let f = [r.o.x, r.o.y, r.o.z, r.d.x, r.d.y, r.d.z, f32::INFINITY];
            words(&mut b, &f.map(f32::to_bits));
        }
        std::fs::write(Path::new(dir).join(format!("{name}.bin")), b)?;
    }
    Ok(())
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("thread pool")
}

/// Best of `reps` wall times of `f`, in seconds, with its last result.
fn time_best<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let r = f();
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("at least one repetition"))
}

/// Mrays/s of closest-hit and any-hit queries over `rays` with `threads`.
fn throughput<S: PrimitiveSource>(accel: &Accelerator, src: &S, rays: &[Ray], threads: usize) -> (f64, f64, usize) {
    let p = pool(threads);
    let (tc, hits) = time_best(3, || {
        p.install(|| {
            rays.par_chunks(4096)
                .map(|c| c.iter().filter(|r| accel.intersect(src, r, f32::INFINITY).is_some()).count())
                .sum::<usize>()
        })
    });
    let (ta, _) = time_best(3, || {
        p.install(|| {
            rays.par_chunks(4096).map(|c| c.iter().filter(|r| accel.intersect_p(src, r, f32::INFINITY)).count()).sum::<usize>()
        })
    });
    let n = rays.len() as f64 / 1e6;
    (n / tc, n / ta, hits)
}

fn main() {
    let args = parse_args();
    let all_threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let t0 = Instant::now();
    let (mesh, name) = load_mesh(&args);
    let n_tris = mesh.len();
    println!("mesh: {name}, {n_tris} triangles (made in {:.2} s); {all_threads} hardware threads", t0.elapsed().as_secs_f64());
    let bounds = source_bounds(&mesh);
    let world = bounds.iter().fold(Bounds3f::EMPTY, |a, b| a.union(b));

    let mut sah = None;
    for &m in &args.methods {
        let params = BvhParams { max_prims_in_node: 4, split_method: m };
        let mut line = format!("build {:<12}", format!("{m:?}"));
        for threads in [1, all_threads] {
            let (t, bvh) = time_best(2, || pool(threads).install(|| Bvh::build(&bounds, &params)));
            line += &format!("  {threads} thread(s) {t:.2} s = {:.2} Mtri/s", n_tris as f64 / 1e6 / t);
            if m == SplitMethod::Sah {
                sah = Some(bvh);
            }
        }
        println!("{line}");
    }
    let bvh = sah.unwrap_or_else(|| Bvh::build(&bounds, &BvhParams::default()));
    let (tw, wide) = time_best(2, || WideBvh::from_bvh(&bvh));
    println!("collapse to 4-wide: {tw:.3} s; {} binary nodes (depth {}), {} wide nodes", bvh.nodes().len(), bvh.depth(), wide.nodes().len());

    let c = world.centroid();
    let diag = world.diagonal().length();
    let eye = c + Vec3::new(0.0, -0.75, 0.55) * diag;
    let camera = camera_rays(eye, c, 45.0, 1024, args.rays / 1024);
    let random = random_rays(&world, 0.0, args.rays, 1);
    if let Some(dir) = &args.dump {
        dump(dir, &mesh, &[("camera", &camera), ("random", &random)]).unwrap_or_else(|e| panic!("{dir}: {e}"));
        println!("wrote {dir}/mesh.bin, camera.bin, random.bin");
    }

    let soup_order: Vec<u32> = bvh.prim_order().to_vec();
    let soup = mesh.to_soup(&soup_order);
    let mut bin_soup = bvh.clone();
    bin_soup.set_identity_order();
    let mut wide_soup = wide.clone();
    wide_soup.set_identity_order();
    let mut layouts: Vec<(&str, Accelerator, bool)> = vec![
        ("binary/mesh", Accelerator::Bvh(bvh.clone()), false),
        ("binary/soup", Accelerator::Bvh(bin_soup), true),
        ("wide4/mesh", Accelerator::Wide(wide.clone()), false),
        ("wide4/soup", Accelerator::Wide(wide_soup), true),
    ];
    if args.kdtree {
        let (t, kd) = time_best(1, || KdTree::build(&bounds, &KdTreeParams::default()));
        println!("build kdtree        1 thread {t:.2} s = {:.2} Mtri/s, {} nodes", n_tris as f64 / 1e6 / t, kd.node_count());
        layouts.push(("kdtree/mesh", Accelerator::KdTree(kd), false));
    }

    println!("Mrays/s ({} rays each)     camera closest  camera any   random closest  random any   (hit fraction camera / random)", args.rays);
    for (label, accel, is_soup) in &layouts {
        for threads in [1, 2] {
            let run = |rays: &[Ray]| {
                if *is_soup {
                    throughput(accel, &soup, rays, threads)
                } else {
                    throughput(accel, &mesh, rays, threads)
                }
            };
            let (cc, ca, ch) = run(&camera);
            let (rc, ra, rh) = run(&random);
            println!(
                "  {label:<12} {threads} thread(s) {cc:>9.2} {ca:>13.2} {rc:>14.2} {ra:>13.2}      ({:.2} / {:.2})",
                ch as f64 / camera.len() as f64,
                rh as f64 / random.len() as f64
            );
        }
    }
}

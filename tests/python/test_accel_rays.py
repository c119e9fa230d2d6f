"""Our accelerators against trimesh's ray caster (issue 6).

A bumpy icosphere (1280 triangles) and a box are written as a binary PLY (with plyfile),
100,000 random rays are cast through `examples/ray_query.rs` with every BVH
split method, both BVH layouts and the kd-tree, and the closest hits are
compared with trimesh's triangle intersector (`RayMeshIntersector`, the
embree-less one, in float64): the same rays hit, at the same distance within
1e-4 relative. Our triangle test is float32 and trimesh's float64 with its own
tolerances, so a ray passing within 1e-4 (barycentric) of an edge may
legitimately go either way; such rays are counted, must stay rare, and
every other difference fails the test. Any-hit answers are checked with
per-ray t_max limits against trimesh's distances.

Needs the `ray_query` example: the fixture builds it with `cargo build --release` unless
`PBRT_RS_PROFILE` names another profile (`scripts/test` uses `test`, whose build it already has).
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh
from plyfile import PlyData, PlyElement

ROOT = Path(__file__).resolve().parents[2]
N_RAYS = 100_000


@pytest.fixture(scope="module")
def ray_query():
    profile = os.environ.get("PBRT_RS_PROFILE", "release")
    r = subprocess.run(
        ["cargo", "build", "--profile", profile, "--quiet", "--example", "ray_query"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    base = Path(os.environ.get("PBRT_RS_BIN", ROOT / "target" / "release"))
    exe = base / "examples" / "ray_query"
    assert exe.exists(), exe
    return exe


def make_mesh():
    rng = np.random.default_rng(6)
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    v = sphere.vertices
    bump = 1.0 + 0.08 * np.sin(7 * v[:, 0]) * np.cos(5 * v[:, 1]) + 0.02 * rng.standard_normal(len(v))
    sphere = trimesh.Trimesh(v * bump[:, None], sphere.faces, process=False)
    box = trimesh.creation.box(extents=(0.8, 1.5, 0.6))
    box.apply_translation((2.2, 0.3, -0.2))
    mesh = trimesh.util.concatenate([sphere, box])
    # float32 vertices, so both sides see the same numbers.
    verts = mesh.vertices.astype(np.float32)
    return trimesh.Trimesh(verts.astype(np.float64), mesh.faces, process=False), verts


def write_ply(path, verts, faces):
    vertex = np.array([tuple(p) for p in verts], dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    face = np.empty(len(faces), dtype=[("vertex_indices", "i4", (3,))])
    face["vertex_indices"] = faces
    PlyData([PlyElement.describe(vertex, "vertex"), PlyElement.describe(face, "face")], text=False).write(str(path))


def make_rays(mesh):
    rng = np.random.default_rng(7)
    lo, hi = mesh.bounds
    pad = 0.25 * (hi - lo)
    o = rng.uniform(lo - pad, hi + pad, size=(N_RAYS, 3)).astype(np.float32)
    d = rng.standard_normal((N_RAYS, 3))
    d = (d / np.linalg.norm(d, axis=1)[:, None]).astype(np.float32)
    diag = float(np.linalg.norm(hi - lo))
    t_max = np.where(rng.uniform(size=N_RAYS) < 0.5, np.inf, rng.uniform(0, diag, N_RAYS)).astype(np.float32)
    return o, d, t_max


def min_barycentric(mesh, tri, points):
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[tri], points)
    return bary.min(axis=1)


def trimesh_first_hits(mesh, o, d):
    """Distance and triangle of the first hit per ray (inf / -1 for none)."""
    caster = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
    tri, ray, loc = caster.intersects_id(
        o.astype(np.float64), d.astype(np.float64), multiple_hits=False, return_locations=True
    )
    t = np.full(len(o), np.inf)
    idx = np.full(len(o), -1, dtype=np.int64)
    t[ray] = np.einsum("ij,ij->i", loc - o[ray].astype(np.float64), d[ray].astype(np.float64))
    idx[ray] = tri
    return t, idx


def run_query(exe, tmp_path, ply, o, d, t_max, extra):
    rays = tmp_path / "rays.bin"
    with open(rays, "wb") as f:
        f.write(np.uint32(len(o)).tobytes())
        f.write(np.column_stack([o, d, t_max]).astype("<f4").tobytes())
    out = tmp_path / "out.bin"
    subprocess.run([str(exe), str(ply), str(rays), str(out), *extra], check=True)
    rec = np.fromfile(out, dtype=[("t", "<f4"), ("prim", "<i4"), ("any", "<i4")])
    assert len(rec) == len(o)
    return rec


CONFIGS = [
    ["--splitmethod", "sah"],
    ["--splitmethod", "sah", "--layout", "binary", "--maxnodeprims", "1"],
    ["--splitmethod", "hlbvh"],
    ["--splitmethod", "middle", "--layout", "binary"],
    ["--splitmethod", "equal"],
    ["--accel", "kdtree"],
]


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    mesh, verts = make_mesh()
    ply = tmp_path_factory.mktemp("mesh") / "mesh.ply"
    write_ply(ply, verts, mesh.faces)
    o, d, t_max = make_rays(mesh)
    t_ref, tri_ref = trimesh_first_hits(mesh, o, d)
    return mesh, ply, o, d, t_max, t_ref, tri_ref


@pytest.mark.parametrize("extra", CONFIGS, ids=lambda c: "-".join(a.strip("-") for a in c))
def test_closest_and_any_hit_match_trimesh(ray_query, tmp_path, scene, extra):
    mesh, ply, o, d, t_max, t_ref, tri_ref = scene
    rec = run_query(ray_query, tmp_path, ply, o, d, t_max, extra)
    # trimesh knows no t_max: its hit counts when before the limit.
    ref_hit = t_ref < t_max
    our_hit = rec["prim"] >= 0
    assert 0.1 < ref_hit.mean() < 0.9, "rays should both hit and miss"

    same_t = np.abs(rec["t"].astype(np.float64) - t_ref) <= 1e-4 * np.maximum(np.abs(t_ref), 1e-30)
    ok = (ref_hit == our_hit) & (~our_hit | (rec["prim"] == tri_ref) | same_t)
    # Our answer for any-hit must be our closest-hit answer, and trimesh's.
    assert np.array_equal(rec["any"] == 1, our_hit), "any-hit disagrees with closest-hit"

    bad = np.nonzero(~ok)[0]
    # Excuse rays whose hit (either side's) is within 1e-4 of an edge, or
    # whose distance is within 1e-4 of t_max.
    excused = np.zeros(len(bad), dtype=bool)
    near_limit = np.abs(t_ref[bad] - t_max[bad]) <= 1e-4 * np.abs(t_ref[bad])
    excused |= near_limit
    for who_tri, who_t in ((tri_ref[bad], t_ref[bad]), (rec["prim"][bad], rec["t"][bad].astype(np.float64))):
        has = (who_tri >= 0) & np.isfinite(who_t)
        if has.any():
            pts = o[bad][has].astype(np.float64) + who_t[has][:, None] * d[bad][has].astype(np.float64)
            near_edge = min_barycentric(mesh, who_tri[has], pts) < 1e-4
            excused[np.nonzero(has)[0][near_edge]] = True
    unexplained = bad[~excused]
    assert len(unexplained) == 0, (
        f"{len(unexplained)} rays differ from trimesh, e.g. ray {unexplained[0]}: "
        f"ours t={rec['t'][unexplained[0]]} tri={rec['prim'][unexplained[0]]}, "
        f"trimesh t={t_ref[unexplained[0]]} tri={tri_ref[unexplained[0]]}, t_max={t_max[unexplained[0]]}"
    )
    assert excused.sum() <= N_RAYS // 1000, f"{excused.sum()} near-edge disagreements"


def test_bad_input_is_an_error(ray_query, tmp_path):
    mesh = tmp_path / "bad.bin"
    mesh.write_bytes(np.array([3, 1], dtype="<u4").tobytes() + np.zeros(9, "<f4").tobytes() + np.array([0, 1, 7], "<u4").tobytes())
    rays = tmp_path / "rays.bin"
    rays.write_bytes(np.uint32(0).tobytes())
    r = subprocess.run([str(ray_query), str(mesh), str(rays), str(tmp_path / "o.bin")], capture_output=True, text=True)
    assert r.returncode == 1
    assert "bad.bin: triangle 0 has a vertex index out of range" in r.stderr
    mesh.write_bytes(mesh.read_bytes()[:-4] + np.array([2], "<u4").tobytes())
    rays.write_bytes(np.uint32(5).tobytes())
    r = subprocess.run([str(ray_query), str(mesh), str(rays), str(tmp_path / "o.bin")], capture_output=True, text=True)
    assert r.returncode == 1 and "rays.bin: 4 bytes, expected 144 for 5 rays" in r.stderr, r.stderr

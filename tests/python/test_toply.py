"""`pbrt --toply`, checked with an independent PLY reader (plyfile).

The test writes a scene with large triangle meshes (float32 data printed in
the shortest form that reads back exactly), runs the pbrt binary with
--toply in a temporary directory, and compares the PLY files it writes with
the original arrays, value for value.
"""

import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from plyfile import PlyData

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("PBRT_RS_BIN", REPO / "target" / "release"))
PBRT = BIN_DIR / "pbrt"

# scripts/test sets PBRT_RS_BIN: there a missing binary is a failure, not a skip.
pytestmark = pytest.mark.skipif(
    not PBRT.exists() and "PBRT_RS_BIN" not in os.environ,
    reason=f"{PBRT} not built (run scripts/setup or cargo build --release)",
)


def f32_text(a):
    return " ".join(np.format_float_scientific(np.float32(v), unique=True, trim="-") for v in np.ravel(a))


def int_text(a):
    return " ".join(str(int(v)) for v in np.ravel(a))


def grid(n, seed):
    """(n+1)^2 vertices and 2 n^2 triangles with irregular float32 data."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    p = np.stack([u * 3.7 - 1.1, rng.normal(size=u.shape) * 1e-3, v * 2.3], axis=-1).reshape(-1, 3)
    nrm = rng.normal(size=p.shape)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    uv = np.stack([u, 1 - v], axis=-1).reshape(-1, 2)
    tris = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            tris += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    tris = np.array(tris, dtype=np.int32)
    face = rng.integers(-1000, 1000, size=len(tris), dtype=np.int32)
    return (p.astype(np.float32), nrm.astype(np.float32), uv.astype(np.float32), tris, face)


def run_pbrt(args, cwd, env_extra=None):
    env = dict(os.environ)
    env.pop("PLY_PREFIX", None)
    env.update(env_extra or {})
    r = subprocess.run([str(PBRT), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"pbrt {' '.join(args)} failed ({r.returncode}):\n{r.stderr}"
    return r


def test_toply_writes_the_original_arrays(tmp_path):
    p, n, uv, tris, face = grid(24, seed=1)  # 625 vertices, 1152 triangles
    p2, _, _, tris2, _ = grid(12, seed=2)  # 169 vertices, 288 triangles (864 indices)
    small_p, _, _, small_t, _ = grid(3, seed=3)  # 54 indices: stays inline
    scene = tmp_path / "scene.pbrt"
    scene.write_text(
        "WorldBegin\n"
        f'Shape "trianglemesh" "point3 P" [ {f32_text(p)} ] "normal N" [ {f32_text(n)} ]\n'
        f'    "point2 uv" [ {f32_text(uv)} ] "integer indices" [ {int_text(tris)} ]\n'
        f'    "integer faceIndices" [ {int_text(face)} ] "float alpha" 0.25\n'
        "AttributeBegin\n"
        f'Shape "trianglemesh" "point3 P" [ {f32_text(p2)} ] "integer indices" [ {int_text(tris2)} ]\n'
        "AttributeEnd\n"
        f'Shape "trianglemesh" "point3 P" [ {f32_text(small_p)} ] "integer indices" [ {int_text(small_t)} ]\n'
    )
    out = run_pbrt(["--toply", "scene.pbrt"], tmp_path).stdout

    names = re.findall(r'Shape "plymesh" "string filename" "([^"]+)"', out)
    assert names == ["mesh_00001.ply", "mesh_00002.ply"]
    assert out.count('Shape "trianglemesh"') == 1, out
    assert '"float alpha" [ 0.25 ]' in out

    ply = PlyData.read(str(tmp_path / "mesh_00001.ply"))
    assert not ply.text and ply.byte_order == "<"
    vert, faces = ply["vertex"], ply["face"]
    assert [prop.name for prop in vert.properties] == ["x", "y", "z", "nx", "ny", "nz", "u", "v"]
    assert vert.count == len(p) and faces.count == len(tris)
    for k, name in enumerate("xyz"):
        np.testing.assert_array_equal(vert[name], p[:, k])
    for k, name in enumerate(["nx", "ny", "nz"]):
        np.testing.assert_array_equal(vert[name], n[:, k])
    np.testing.assert_array_equal(vert["u"], uv[:, 0])
    np.testing.assert_array_equal(vert["v"], uv[:, 1])
    np.testing.assert_array_equal(np.vstack(faces["vertex_indices"]), tris)
    np.testing.assert_array_equal(faces["face_indices"], face)

    ply2 = PlyData.read(str(tmp_path / "mesh_00002.ply"))
    assert [prop.name for prop in ply2["vertex"].properties] == ["x", "y", "z"]
    assert [prop.name for prop in ply2["face"].properties] == ["vertex_indices"]
    pts = np.stack([ply2["vertex"][c] for c in "xyz"], axis=-1)
    np.testing.assert_array_equal(pts, p2)
    np.testing.assert_array_equal(np.vstack(ply2["face"]["vertex_indices"]), tris2)

    # The printed scene formats, and formatting it again changes nothing.
    (tmp_path / "out.pbrt").write_text(out)
    once = run_pbrt(["--format", "out.pbrt"], tmp_path).stdout
    (tmp_path / "once.pbrt").write_text(once)
    assert run_pbrt(["--format", "once.pbrt"], tmp_path).stdout == once


def test_ply_prefix_names_the_files(tmp_path):
    p, _, _, tris, _ = grid(20, seed=4)
    (tmp_path / "s.pbrt").write_text(
        f'Shape "trianglemesh" "point3 P" [ {f32_text(p)} ] "integer indices" [ {int_text(tris)} ]\n'
    )
    out = run_pbrt(["--toply", "s.pbrt"], tmp_path, {"PLY_PREFIX": "part"}).stdout
    assert 'Shape "plymesh" "string filename" "part_00001.ply"' in out
    ply = PlyData.read(str(tmp_path / "part_00001.ply"))
    np.testing.assert_array_equal(np.vstack(ply["face"]["vertex_indices"]), tris)

"""Our PLY reader and writer against plyfile and trimesh (issue 6).

* Files plyfile writes (binary little and big endian, ASCII; double
  positions, colours and other extra properties, extra elements, uv under
  each name pbrt-v4 accepts, list count and index types from int8 to
  uint32, `face_indices`) are read by `plytool cat` and `plytool info`:
  every printed value equals plyfile's, as float32, exactly; triangles and
  quads (the latter in pbrt-v4's bilinear order 0 1 3 2) in file order;
  other polygons skipped with pbrt-v4's warning.
* What we write loads in plyfile and trimesh with the same values: general
  polygon meshes through `plytool convert` (binary and `--ascii`), the
  pieces of `plytool split`, the output of `plytool displace`.

Run after `cargo build --release --bin plytool` with PBRT_RS_BIN pointing at
target/release.
"""

import os
import re
import subprocess

import numpy as np
import pytest
import trimesh
from plyfile import PlyData, PlyElement

BIN = os.environ.get("PBRT_RS_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "target", "release"))
PLYTOOL = os.path.join(BIN, "plytool")

pytestmark = pytest.mark.skipif(
    not os.path.exists(PLYTOOL) and "PBRT_RS_BIN" not in os.environ, reason="plytool not built"
)


def plytool(*args, code=0):
    r = subprocess.run([PLYTOOL, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == code, r.stderr
    return r


# ---- a mesh with triangles, quads and a pentagon ----

RNG = np.random.default_rng(6)
N_VERTS = 40
POS = (RNG.standard_normal((N_VERTS, 3)) * [1.0, 10.0, 1e-3]).astype(np.float64)
NRM = RNG.standard_normal((N_VERTS, 3)).astype(np.float32)
NRM /= np.linalg.norm(NRM, axis=1, keepdims=True)
UV = RNG.random((N_VERTS, 2)).astype(np.float32)
FACES = [list(RNG.choice(N_VERTS, size=n, replace=False)) for n in [3, 4, 3, 5, 4, 3, 3, 4, 6, 3]]
FACE_IDX = np.arange(len(FACES), dtype=np.int32) * 7 - 20


def write_plyfile(path, *, text=False, byte_order="<", pos_type="f4", uv_names=("u", "v"), normals=True,
                  extra=True, count_type="u1", index_type="i4", index_name="vertex_indices",
                  face_indices=False, extra_element=False):
    fields = [("x", pos_type), ("y", pos_type), ("z", pos_type)]
    if normals:
        fields += [("nx", "f4"), ("ny", "f4"), ("nz", "f4")]
    fields += [(uv_names[0], "f4"), (uv_names[1], "f4")]
    if extra:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1"), ("quality", "f4")]
    v = np.zeros(N_VERTS, dtype=fields)
    v["x"], v["y"], v["z"] = POS.T
    if normals:
        v["nx"], v["ny"], v["nz"] = NRM.T
    v[uv_names[0]], v[uv_names[1]] = UV.T
    if extra:
        v["red"] = np.arange(N_VERTS)
        v["quality"] = 0.5
    face_fields = [(index_name, "O")]
    if face_indices:
        face_fields.append(("face_indices", "i4"))
    if extra:
        face_fields.append(("flags", "u2"))
    f = np.empty(len(FACES), dtype=face_fields)
    f[index_name] = [np.array(x, dtype=index_type) for x in FACES]
    if face_indices:
        f["face_indices"] = FACE_IDX
    elements = [
        PlyElement.describe(v, "vertex"),
        PlyElement.describe(f, "face", len_types={index_name: count_type}, val_types={index_name: index_type[-2:]}),
    ]
    if extra_element:
        e = np.array([(0, 1), (2, 3)], dtype=[("vertex1", "i4"), ("vertex2", "i4")])
        elements.insert(1, PlyElement.describe(e, "edge"))
    PlyData(elements, text=text, byte_order=byte_order, comments=["written by plyfile"]).write(str(path))


VARIANTS = {
    "binary_le_colours": dict(),
    "binary_be_double": dict(byte_order=">", pos_type="f8", uv_names=("s", "t")),
    "ascii_texture_uv": dict(text=True, uv_names=("texture_u", "texture_v"), normals=False),
    "ascii_texture_st_short_lists": dict(text=True, uv_names=("texture_s", "texture_t"), count_type="u2",
                                         index_type="i2"),
    "binary_le_uint_lists_face_indices": dict(count_type="u4", index_type="u4", face_indices=True,
                                              extra_element=True),
    "binary_be_int8_vertex_index": dict(byte_order=">", count_type="i1", index_type="i1",
                                        index_name="vertex_index", extra=False),
}


def parse_cat(text):
    """plytool cat output -> (triangles, quads, positions, normals, uvs)."""
    tris, quads, pos, nrm, uv = [], [], [], [], []
    vec = r"\[ ([^\]]*) \]"
    for line in text.splitlines():
        if m := re.fullmatch(r"Triangle: (-?\d+) (-?\d+) (-?\d+)", line):
            tris.append([int(g) for g in m.groups()])
        elif m := re.fullmatch(r"Quad: (-?\d+) (-?\d+) (-?\d+) (-?\d+)", line):
            quads.append([int(g) for g in m.groups()])
        elif m := re.fullmatch(r"Vertex (position|normal|uv) (\d+): " + vec, line):
            kind, i, values = m.groups()
            target = {"position": pos, "normal": nrm, "uv": uv}[kind]
            assert int(i) == len(target), line
            target.append([float(x) for x in values.split(", ")])
        else:
            raise AssertionError(f"unexpected line: {line!r}")
    arr = lambda a, w: np.array(a, dtype=np.float32).reshape(-1, w)
    return tris, quads, arr(pos, 3), arr(nrm, 3), arr(uv, 2)


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_files_plyfile_writes_read_with_equal_values(tmp_path, variant):
    opts = VARIANTS[variant]
    path = tmp_path / f"{variant}.ply"
    write_plyfile(path, **opts)
    r = plytool("cat", path)
    tris, quads, pos, nrm, uv = parse_cat(r.stdout)
    assert tris == [f for f in FACES if len(f) == 3]
    assert quads == [[f[0], f[1], f[3], f[2]] for f in FACES if len(f) == 4]
    # Every value exactly plyfile's, in float32 (pbrt's Float).
    data = PlyData.read(str(path))["vertex"]
    want_pos = np.stack([data["x"], data["y"], data["z"]], axis=1).astype(np.float32)
    np.testing.assert_array_equal(pos, want_pos)
    if opts.get("normals", True):
        np.testing.assert_array_equal(nrm, NRM)
    else:
        assert nrm.size == 0
    np.testing.assert_array_equal(uv, UV)
    # The pentagon and the hexagon, with pbrt-v4's warning.
    assert "Warning: plymesh: Ignoring face with 5 vertices (only triangles and quads are supported!)" in r.stderr
    assert "Warning: plymesh: Ignoring face with 6 vertices" in r.stderr

    info = plytool("info", path).stdout.splitlines()
    n_tri, n_quad = len(tris), len(quads)
    assert info[:7] == [
        f"{path}:",
        f"\tTriangles: {n_tri}",
        f"\tQuads: {n_quad}",
        f"\tVertex positions: {N_VERTS}",
        f"\tVertex normals: {N_VERTS if opts.get('normals', True) else 0}",
        f"\tVertex uvs: {N_VERTS}",
        # Kept faces only (pbrt-v4 also counts the skipped ones').
        f"\tFace indices: {n_tri + n_quad if opts.get('face_indices') else 0}",
    ]
    used = {v for f in FACES if len(f) in (3, 4) for v in f}
    notices = [f"Notice: vertex {i} is not used." for i in range(N_VERTS) if i not in used]
    assert info[7:-1] == notices
    m = re.fullmatch(r"\tBounding box: \[ \[ (.*) \] - \[ (.*) \] \]", info[-1])
    lo, hi = (np.array([float(x) for x in g.split(", ")], dtype=np.float32) for g in m.groups())
    np.testing.assert_array_equal(lo, want_pos.min(axis=0))
    np.testing.assert_array_equal(hi, want_pos.max(axis=0))


def general_mesh_file(tmp_path):
    path = tmp_path / "general.ply"
    write_plyfile(path, face_indices=True, extra=False)
    return path


@pytest.mark.parametrize("flags", [[], ["--ascii"]])
def test_our_general_mesh_writes_load_in_plyfile_and_trimesh(tmp_path, flags):
    src = general_mesh_file(tmp_path)
    out = tmp_path / "out.ply"
    plytool("convert", *flags, src, out)
    ply = PlyData.read(str(out))
    assert ply.text == bool(flags)
    v = ply["vertex"]
    np.testing.assert_array_equal(np.stack([v["x"], v["y"], v["z"]], axis=1), POS.astype(np.float32))
    np.testing.assert_array_equal(np.stack([v["nx"], v["ny"], v["nz"]], axis=1), NRM)
    np.testing.assert_array_equal(np.stack([v["u"], v["v"]], axis=1), UV)
    faces = ply["face"]
    # Every polygon kept, in order, with its face index.
    assert [list(f) for f in faces["vertex_indices"]] == FACES
    np.testing.assert_array_equal(faces["face_indices"], FACE_IDX)

    # trimesh reads binary PLY lists of one length only, so a triangle mesh
    # (a trimesh icosphere, every vertex used) for it.
    sphere = trimesh.creation.icosphere(subdivisions=2)
    src = tmp_path / "ico.ply"
    sphere.export(str(src))
    plytool("convert", *flags, src, out)
    tm = trimesh.load(str(out), process=False)
    np.testing.assert_array_equal(tm.vertices, sphere.vertices.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(tm.faces, sphere.faces)


def test_split_pieces_load_in_plyfile_and_are_the_input(tmp_path):
    # A triangle mesh from trimesh: 320 faces, cut into pieces of at most 100.
    sphere = trimesh.creation.icosphere(subdivisions=2)
    v = np.zeros(len(sphere.vertices), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("u", "f4"), ("v", "f4")])
    v["x"], v["y"], v["z"] = sphere.vertices.T
    v["u"], v["v"] = (sphere.vertices[:, :2] * 0.5 + 0.5).T
    f = np.empty(len(sphere.faces), dtype=[("vertex_indices", "O")])
    f["vertex_indices"] = list(sphere.faces.astype(np.int32))
    src = tmp_path / "ico.ply"
    PlyData([PlyElement.describe(v, "vertex"), PlyElement.describe(f, "face")]).write(str(src))
    r = plytool("split", "--maxfaces", 100, src)
    assert r.stderr == f"{src}: mesh has 320 faces and will be split into 4 meshes.\n"
    corners, corner_uvs = [], []
    for i in range(4):
        piece = PlyData.read(str(tmp_path / f"ico-{i:03d}.ply"))
        pv = piece["vertex"]
        p = np.stack([pv["x"], pv["y"], pv["z"]], axis=1)
        uv = np.stack([pv["u"], pv["v"]], axis=1)
        idx = np.stack(piece["face"]["vertex_indices"])
        assert len(idx) == 80
        corners.append(p[idx])
        corner_uvs.append(uv[idx])
        tm = trimesh.load(str(tmp_path / f"ico-{i:03d}.ply"), process=False)
        np.testing.assert_array_equal(tm.vertices, p.astype(np.float64))
        np.testing.assert_array_equal(tm.faces, idx)
    want = sphere.vertices.astype(np.float32)[sphere.faces]
    np.testing.assert_array_equal(np.concatenate(corners), want)
    np.testing.assert_array_equal(np.concatenate(corner_uvs), np.stack([v["u"], v["v"]], axis=1)[sphere.faces])


def test_displace_output_loads_in_trimesh(tmp_path):
    from PIL import Image

    # A flat 4 x 4 quad grid and a grey PNG: every vertex rises by the same
    # amount (8-bit 128 in sRGB is a linear 0.2158605...).
    n = 5
    xs, ys = np.meshgrid(np.arange(n, dtype=np.float32), np.arange(n, dtype=np.float32))
    v = np.zeros(n * n, dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("u", "f4"), ("v", "f4")])
    v["x"], v["y"] = xs.ravel(), ys.ravel()
    v["u"], v["v"] = xs.ravel() / (n - 1), ys.ravel() / (n - 1)
    quads = [[j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i] for j in range(n - 1) for i in range(n - 1)]
    f = np.empty(len(quads), dtype=[("vertex_indices", "O")])
    f["vertex_indices"] = [np.array(q, dtype=np.int32) for q in quads]
    src, img, out = tmp_path / "g.ply", tmp_path / "d.png", tmp_path / "d.ply"
    PlyData([PlyElement.describe(v, "vertex"), PlyElement.describe(f, "face")], text=True).write(str(src))
    Image.fromarray(np.full((8, 8, 3), 128, dtype=np.uint8)).save(img)
    plytool("displace", "--scale", 2, "--edge-length", 0.4, "--image", img, "--outfile", out, src)
    tm = trimesh.load(str(out), process=False)
    ply = PlyData.read(str(out))
    names = [p.name for p in ply["vertex"].properties]
    assert names == ["x", "y", "z", "nx", "ny", "nz", "u", "v"]
    linear = ((128 / 255 + 0.055) / 1.055) ** 2.4
    np.testing.assert_allclose(tm.vertices[:, 2], 2 * linear, rtol=2e-3)
    np.testing.assert_allclose(np.stack([ply["vertex"][c] for c in ("nx", "ny", "nz")], axis=1),
                               np.tile([0.0, 0.0, 1.0], (len(tm.vertices), 1)), atol=1e-6)
    edges = tm.vertices[tm.edges_unique][:, :, :2]
    assert np.linalg.norm(edges[:, 0] - edges[:, 1], axis=1).max() < 0.4
    assert len(tm.faces) >= 16 * 2 * 6

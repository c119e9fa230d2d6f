"""`plytool convert` between PLY, OBJ, glTF, GLB and USD, checked with
independent readers: trimesh (process=False) for PLY/OBJ/glTF/GLB and
usd-core (pxr) for USD.

Every source is converted to every format A and from there to every
format B; each result must match the source triangle by triangle: corner
positions within 1e-6 of the source's size, per-corner normals and uvs,
triangle count and total area. Triangles are matched by centroid and
compared up to a rotation of their corners (winding kept), since formats
re-index vertices and glTF stores polygons as fans.

Sources: meshes trimesh makes (icosphere, torus, box, a uv/normal grid),
quads written as OBJ and PLY text here, usd-core stages written here, and
the files of tests/data/meshes (PROVENANCE.md there).

Run after `cargo build --release --bin plytool` with PBRT_RS_BIN pointing at
target/release.
"""

import os
import subprocess

import numpy as np
import pytest
import trimesh
from pxr import Gf, Sdf, Usd, UsdGeom, Vt

BIN = os.environ.get("PBRT_RS_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "target", "release"))
PLYTOOL = os.path.join(BIN, "plytool")
DATA = os.path.join(os.path.dirname(__file__), "..", "data", "meshes")

# Output formats: (file suffix, extra flags).
FORMATS = {
    "ply": (".ply", []),
    "ascii.ply": (".ascii.ply", ["--ascii"]),
    "obj": (".obj", []),
    "gltf": (".gltf", []),
    "glb": (".glb", []),
    "usda": (".usda", []),
}

# scripts/test sets PBRT_RS_BIN: there a missing binary is a failure, not a skip.
pytestmark = pytest.mark.skipif(
    not os.path.exists(PLYTOOL) and "PBRT_RS_BIN" not in os.environ, reason="plytool not built"
)


def convert(src, dst, flags=()):
    r = subprocess.run([PLYTOOL, "convert", *flags, str(src), str(dst)], capture_output=True, text=True)
    assert r.returncode == 0, f"{src} -> {dst}: {r.stderr}"
    assert r.stdout == "" and r.stderr == "", (r.stdout, r.stderr)


# ---- loading into per-triangle corner arrays ----


class Tris:
    """Per-triangle corners: pos (T,3,3); nrm (T,3,3) and uv (T,3,2) with
    NaN where the file has none."""

    def __init__(self, pos, nrm, uv):
        self.pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3, 3)
        t = len(self.pos)
        self.nrm = np.full((t, 3, 3), np.nan) if nrm is None else np.asarray(nrm, dtype=np.float64).reshape(-1, 3, 3)
        self.uv = np.full((t, 3, 2), np.nan) if uv is None else np.asarray(uv, dtype=np.float64).reshape(-1, 3, 2)

    def area(self):
        p = self.pos
        return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()

    def transformed(self, m3, scale):
        """Positions and normals through a linear map (rows: p' = m3 @ p)."""
        pos = np.einsum("ij,tkj->tki", m3, self.pos) * scale
        nrm = np.einsum("ij,tkj->tki", m3, self.nrm)
        return Tris(pos, nrm, self.uv)


def mesh_tris(m, transform=None):
    """Triangles of one trimesh mesh, with the normals and uvs it loaded."""
    f = np.asarray(m.faces)
    nrm = np.asarray(m.vertex_normals)[f] if "vertex_normals" in m._cache else None
    uv = getattr(m.visual, "uv", None)
    uv = np.asarray(uv)[f] if uv is not None and len(uv) == len(m.vertices) else None
    t = Tris(np.asarray(m.vertices)[f], nrm, uv)
    if transform is None:
        return t
    t = Tris(t.pos @ transform[:3, :3].T + transform[:3, 3], t.nrm, t.uv)
    inv_t = np.linalg.inv(transform[:3, :3]).T
    n = t.nrm @ inv_t.T
    t.nrm = n / np.linalg.norm(n, axis=2, keepdims=True)
    return t


def concat(parts):
    return Tris(np.concatenate([p.pos for p in parts]), np.concatenate([p.nrm for p in parts]), np.concatenate([p.uv for p in parts]))


def ply_tris(path):
    """A PLY through plyfile, faces fan-triangulated: for binary files with
    faces of mixed sizes, which trimesh's binary reader cannot take (it
    assumes every list as long as the first)."""
    import plyfile

    d = plyfile.PlyData.read(str(path))
    v = d["vertex"]
    names = v.data.dtype.names
    p = np.stack([v["x"], v["y"], v["z"]], 1)
    n = np.stack([v["nx"], v["ny"], v["nz"]], 1) if "nx" in names else None
    uv = next((np.stack([v[a], v[b]], 1) for a, b in (("u", "v"), ("s", "t"), ("texture_u", "texture_v")) if a in names), None)
    tris = [[f[0], f[k], f[k + 1]] for f in d["face"]["vertex_indices"] for k in range(1, len(f) - 1)]
    tris = np.array(tris)
    return Tris(p[tris], None if n is None else n[tris], None if uv is None else uv[tris])


def trimesh_tris(path):
    """Every mesh trimesh loads (process=False), node transforms applied
    here (trimesh's own scene flattening drops loaded normals)."""
    try:
        s = trimesh.load(str(path), process=False)
    except ValueError as e:
        if "unexpected length" not in str(e):
            raise
        return ply_tris(path)
    if isinstance(s, trimesh.Trimesh):
        return mesh_tris(s)
    parts = []
    for node in s.graph.nodes_geometry:
        transform, geom = s.graph[node]
        parts.append(mesh_tris(s.geometry[geom], np.asarray(transform)))
    return concat(parts)


def usd_tris(path):
    """World-space triangles of every Mesh prim as usd-core computes them
    (fan triangulation from each face's first corner)."""
    stage = Usd.Stage.Open(str(path))
    pos, nrm, uv = [], [], []
    for prim in stage.Traverse():
        if not prim.IsA(UsdGeom.Mesh):
            continue
        mesh = UsdGeom.Mesh(prim)
        m = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default()))
        pts = np.array(mesh.GetPointsAttr().Get(), dtype=np.float64) @ m[:3, :3] + m[3, :3]
        counts = np.array(mesh.GetFaceVertexCountsAttr().Get())
        idx = np.array(mesh.GetFaceVertexIndicesAttr().Get())
        corner_face = np.repeat(np.arange(len(counts)), counts)

        def per_corner(values, interp):
            if values is None:
                return np.full((len(idx), 3), np.nan)
            values = np.asarray(values, dtype=np.float64)
            return {
                "vertex": lambda: values[idx],
                "varying": lambda: values[idx],
                "faceVarying": lambda: values,
                "uniform": lambda: values[corner_face],
                "constant": lambda: np.repeat(values[:1], len(idx), 0),
            }[interp]()

        n = mesh.GetNormalsAttr().Get()
        n_c = per_corner(n, mesh.GetNormalsInterpolation())
        inv_t = np.linalg.inv(m[:3, :3]).T
        n_c = n_c @ inv_t
        n_c /= np.linalg.norm(n_c, axis=1, keepdims=True)
        pv = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
        st_c = per_corner(pv.ComputeFlattened(), pv.GetInterpolation()) if pv and pv.HasValue() else np.full((len(idx), 2), np.nan)
        start = 0
        for c in counts:
            for k in range(1, c - 1):
                corners = [start, start + k, start + k + 1]
                pos.append(pts[idx[corners]])
                nrm.append(n_c[corners])
                uv.append(st_c[corners][:, :2])
            start += c
    return Tris(np.array(pos), np.array(nrm), np.array(uv))


def load(path):
    return usd_tris(path) if str(path).endswith((".usda", ".usdc", ".usd")) else trimesh_tris(path)


# ---- comparison ----


def match(result, truth, attrs="all"):
    """Asserts `result` has the same triangles as `truth` (see the module
    doc). `attrs`: "all" — normals and uvs must be present where the truth
    has them; "where-both" — compared only where both have them."""
    assert len(result.pos) == len(truth.pos), (len(result.pos), len(truth.pos))
    scale = np.linalg.norm(np.ptp(truth.pos.reshape(-1, 3), axis=0))
    tol = 1e-6 * scale
    assert abs(result.area() - truth.area()) <= 1e-5 * truth.area()
    c_r, c_t = result.pos.mean(1), truth.pos.mean(1)
    d = np.linalg.norm(c_r[:, None, :] - c_t[None, :, :], axis=2)
    order = d.argmin(1)
    assert len(set(order.tolist())) == len(order), "triangles do not pair up one to one"
    t_pos, t_nrm, t_uv = truth.pos[order], truth.nrm[order], truth.uv[order]
    # The rotation of each result triangle's corners that lines up with its truth.
    errs = np.stack([np.abs(np.roll(result.pos, -r, axis=1) - t_pos).max(axis=(1, 2)) for r in range(3)], 1)
    rot = errs.argmin(1)
    assert errs[np.arange(len(rot)), rot].max() <= tol, errs.min(1).max()
    r_nrm = np.stack([np.roll(n, -r, axis=0) for n, r in zip(result.nrm, rot)])
    r_uv = np.stack([np.roll(u, -r, axis=0) for u, r in zip(result.uv, rot)])
    for name, got, want, atol in (("normals", r_nrm, t_nrm, 1e-5), ("uvs", r_uv, t_uv, 1e-6)):
        have = ~np.isnan(want)
        if attrs == "all":
            assert not np.isnan(got[have]).any(), f"{name} lost"
        both = have & ~np.isnan(got)
        assert np.abs(got[both] - want[both]).max(initial=0) <= atol, f"{name} differ"


# ---- sources ----

QUADS_OBJ = """# two quads and a triangle, with uvs
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0.5
v 2 1 0.5
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.25 0.5
f 1/1 2/2 3/3 4/4
f 2/1 5/2 6/3 3/4
f 3/5 6/5 4/5
"""

QUADS_PLY = """ply
format ascii 1.0
element vertex 6
property float x
property float y
property float z
property float nx
property float ny
property float nz
element face 3
property list uchar int vertex_indices
end_header
0 0 0 0 0 1
1 0 0 0 0 1
1 1 0 0 0 1
0 1 0 0 0 1
2 0 1 0.6 0 0.8
2 1 1 0.6 0 0.8
4 0 1 2 3
4 1 4 5 2
3 2 5 3
"""


def uv_grid():
    """A bumpy height field with analytic normals and uvs."""
    n = 6
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    h = 0.2 * np.sin(3 * u) * np.cos(2 * v)
    verts = np.stack([u, v, h], -1).reshape(-1, 3)
    dhdu, dhdv = 0.6 * np.cos(3 * u) * np.cos(2 * v), -0.4 * np.sin(3 * u) * np.sin(2 * v)
    nrm = np.stack([-dhdu, -dhdv, np.ones_like(u)], -1).reshape(-1, 3)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    faces = []
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            faces += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return trimesh.Trimesh(verts, faces, vertex_normals=nrm, visual=trimesh.visual.TextureVisuals(uv=np.stack([u, v], -1).reshape(-1, 2)), process=False)


def usd_stage(path):
    """A usd-core stage: a quad and a triangle with faceVarying normals and
    indexed faceVarying st (a seam on the shared edge) under two Xforms."""
    st = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(st, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(st, 1.0)
    a = UsdGeom.Xform.Define(st, "/A")
    a.AddTranslateOp().Set(Gf.Vec3d(1, 2, 3))
    a.AddRotateXYZOp().Set(Gf.Vec3f(30, 45, 60))
    b = UsdGeom.Xform.Define(st, "/A/B")
    b.AddScaleOp().Set(Gf.Vec3f(2, 1, 0.5))
    b.AddRotateYOp().Set(20.0)
    m = UsdGeom.Mesh.Define(st, "/A/B/M")
    m.CreatePointsAttr([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 1)])
    m.CreateFaceVertexCountsAttr([4, 3])
    m.CreateFaceVertexIndicesAttr([0, 1, 2, 3, 1, 4, 2])
    m.CreateNormalsAttr([(0, 0, 1)] * 4 + [(0.5, 0, 0.8660254)] * 3)
    m.SetNormalsInterpolation(UsdGeom.Tokens.faceVarying)
    pv = UsdGeom.PrimvarsAPI(m).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.faceVarying)
    pv.Set([(0, 0), (0.5, 0), (0.5, 1), (0, 1), (0.6, 0), (1, 0.5), (0.6, 1)])
    pv.SetIndices(Vt.IntArray([0, 1, 2, 3, 4, 5, 6]))
    st.GetRootLayer().Save()


def make_sources(tmp):
    """{name: (path, attrs mode, z_up)}: every source file."""
    out = {}

    def export(name, mesh):
        p = tmp / name
        mesh.export(str(p))
        out[name] = (p, "all")

    export("icosphere.ply", trimesh.creation.icosphere(subdivisions=2))
    export("torus.obj", trimesh.creation.torus(major_radius=1.0, minor_radius=0.25, major_sections=12, minor_sections=6))
    export("box.glb", trimesh.creation.box(extents=(1, 2, 3)))
    grid = uv_grid()
    p = tmp / "grid.obj"
    p.write_text(trimesh.exchange.obj.export_obj(grid, include_normals=True, include_texture=True))
    out["grid.obj"] = (p, "all")
    for name, text in (("quads.obj", QUADS_OBJ), ("quads.ply", QUADS_PLY)):
        (tmp / name).write_text(text)
        out[name] = (tmp / name, "all")
    usd_stage(tmp / "stage.usda")
    out["stage.usda"] = (tmp / "stage.usda", "all")
    for name in ("bunny_like.ply", "colored_binary.ply", "textured.glb", "negative_indices.obj", "polygons.obj"):
        out[name] = (os.path.join(DATA, name), "all")
    # trimesh counts negative OBJ indices from the end of the file rather
    # than from the line, so its truth is read from a copy with absolute
    # indices.
    absolute = tmp / "negative_indices_absolute.obj"
    absolute.write_text(absolute_obj(os.path.join(DATA, "negative_indices.obj")))
    out["negative_indices.obj"] = (out["negative_indices.obj"][0], "all", absolute)
    # Two meshes, one without normals or uvs: PLY merges them and drops both.
    for name in ("xform_stage.usda", "xform_stage.usdc"):
        out[name] = (os.path.join(DATA, name), "where-both")
    return out


SOURCE_NAMES = [
    "icosphere.ply", "torus.obj", "box.glb", "grid.obj", "quads.obj", "quads.ply", "stage.usda",
    "bunny_like.ply", "colored_binary.ply", "textured.glb", "negative_indices.obj", "polygons.obj",
    "xform_stage.usda", "xform_stage.usdc",
]


def absolute_obj(path):
    """OBJ text with relative (negative) face indices made absolute, each
    counted back from the last element of its kind read before the line."""
    counts = {"v": 0, "vt": 0, "vn": 0}
    out = []
    for line in open(path).read().splitlines():
        words = line.split()
        if words and words[0] in counts:
            counts[words[0]] += 1
        if words and words[0] == "f":
            corners = []
            for c in words[1:]:
                parts = c.split("/")
                for k, kind in enumerate(("v", "vt", "vn")[: len(parts)]):
                    if parts[k] and int(parts[k]) < 0:
                        parts[k] = str(counts[kind] + 1 + int(parts[k]))
                corners.append("/".join(parts))
            line = "f " + " ".join(corners)
        out.append(line)
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    return make_sources(tmp_path_factory.mktemp("sources"))


def expected(truth, src_name, chain):
    """The source's triangles as the end of `chain` should hold them: a
    Z-up USD stage in centimetres turned Y-up in metres once it reaches
    glTF while the units are still known (they survive only USD → USD)."""
    if not src_name.startswith("xform_stage"):
        return truth
    for fmt in chain:
        if fmt in ("gltf", "glb"):
            zup_to_yup = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=np.float64)
            return truth.transformed(zup_to_yup, 0.01)
        if fmt != "usda":
            return truth
    return truth


@pytest.mark.parametrize("src_name", SOURCE_NAMES)
@pytest.mark.parametrize("fmt_a", list(FORMATS))
def test_every_pair_of_formats(sources, tmp_path, src_name, fmt_a):
    src, attrs, *truth_path = sources[src_name]
    truth = load(truth_path[0] if truth_path else src)
    assert len(truth.pos) > 0
    suffix_a, flags_a = FORMATS[fmt_a]
    a = tmp_path / ("a" + suffix_a)
    convert(src, a, flags_a)
    match(load(a), expected(truth, src_name, [fmt_a]), attrs)
    for fmt_b, (suffix_b, flags_b) in FORMATS.items():
        b = tmp_path / ("b" + suffix_b)
        convert(a, b, flags_b)
        try:
            match(load(b), expected(truth, src_name, [fmt_a, fmt_b]), attrs)
        except AssertionError as e:
            raise AssertionError(f"{src_name} -> {fmt_a} -> {fmt_b}: {e}") from e


def test_usda_attributes_match_in_usd_core(tmp_path):
    """The UsdGeom.Mesh attributes usd-core reads from our .usda are the
    OBJ's content exactly (polygons kept, names as prims)."""
    out = tmp_path / "p.usda"
    convert(os.path.join(DATA, "polygons.obj"), out)
    st = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageUpAxis(st) == "Y"
    assert UsdGeom.GetStageMetersPerUnit(st) == 1.0
    assert st.GetDefaultPrim().GetPath() == Sdf.Path("/Root")
    hexagon = UsdGeom.Mesh(st.GetPrimAtPath("/Root/hexagon"))
    others = UsdGeom.Mesh(st.GetPrimAtPath("/Root/others"))
    assert list(hexagon.GetFaceVertexCountsAttr().Get()) == [6]
    assert list(others.GetFaceVertexCountsAttr().Get()) == [5, 3]
    assert list(others.GetFaceVertexIndicesAttr().Get()) == [0, 1, 2, 3, 4, 5, 6, 7]
    pts = np.array(others.GetPointsAttr().Get())
    want = np.array([[1, 0, 1], [2, 0, 1], [2, 1, 1], [1.5, 2, 1], [1, 1, 1], [3, 0, 0], [4, 0, 0], [3, 1, 0]])
    np.testing.assert_array_equal(pts, want)
    assert hexagon.GetSubdivisionSchemeAttr().Get() == "none"
    ext = np.array(others.GetExtentAttr().Get())
    np.testing.assert_array_equal(ext, [pts.min(0), pts.max(0)])
    # usd-core's own extent computation agrees.
    np.testing.assert_allclose(np.array(UsdGeom.Boundable.ComputeExtentFromPlugins(others, Usd.TimeCode.Default())), ext)


def test_usda_normals_and_st_in_usd_core(tmp_path):
    out = tmp_path / "g.usda"
    src = tmp_path / "g.obj"
    grid = uv_grid()
    src.write_text(trimesh.exchange.obj.export_obj(grid, include_normals=True, include_texture=True))
    convert(src, out)
    st = Usd.Stage.Open(str(out))
    meshes = [UsdGeom.Mesh(p) for p in st.Traverse() if p.IsA(UsdGeom.Mesh)]
    assert len(meshes) == 1
    m = meshes[0]
    assert m.GetNormalsInterpolation() == "vertex"
    pv = UsdGeom.PrimvarsAPI(m).GetPrimvar("st")
    assert pv.GetInterpolation() == "vertex"
    assert pv.GetTypeName() == Sdf.ValueTypeNames.TexCoord2fArray
    pts = np.array(m.GetPointsAttr().Get())
    # Each point's normal and st are the grid's at the same position.
    assert len(pts) == len(grid.vertices)
    for p, n, t in zip(pts, np.array(m.GetNormalsAttr().Get()), np.array(pv.Get())):
        k = np.linalg.norm(grid.vertices - p, axis=1).argmin()
        np.testing.assert_allclose(p, grid.vertices[k], atol=1e-7)
        np.testing.assert_allclose(n, grid.vertex_normals[k], atol=1e-6)
        np.testing.assert_allclose(t, grid.visual.uv[k], atol=1e-7)


def test_ascii_and_binary_ply_flags(tmp_path):
    src = os.path.join(DATA, "polygons.obj")
    convert(src, tmp_path / "a.ply", ["--ascii"])
    convert(src, tmp_path / "b.ply", ["--binary"])
    convert(src, tmp_path / "c.ply")
    assert (tmp_path / "a.ply").read_bytes().startswith(b"ply\nformat ascii 1.0\n")
    assert (tmp_path / "b.ply").read_bytes().startswith(b"ply\nformat binary_little_endian 1.0\n")
    assert (tmp_path / "c.ply").read_bytes() == (tmp_path / "b.ply").read_bytes()


@pytest.mark.parametrize(
    "name,content,needle",
    [
        ("bad.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "out of range"),
        ("bad.glb", b"glTF\x02\x00\x00\x00\xff\x00\x00\x00", "truncated GLB"),
        ("bad.gltf", b'{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"nope.bin"}]}', "nope.bin"),
        ("bad.usda", b"#usda 1.0\ndef Mesh \"m\" {\n  point3f[] points = [(0, 0, 0)\n}\n", "line 4"),
    ],
)
def test_bad_input_exits_1_naming_the_file(tmp_path, name, content, needle):
    p = tmp_path / name
    p.write_bytes(content)
    r = subprocess.run([PLYTOOL, "convert", str(p), str(tmp_path / "out.ply")], capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.startswith("Error: ") and name in r.stderr and needle in r.stderr, r.stderr
    assert not (tmp_path / "out.ply").exists()

"""Makes the mesh fixtures of this folder (see PROVENANCE.md).

Run from anywhere with the project's venv:
    .venv/bin/python tests/data/meshes/make_meshes.py
The output is deterministic (no random numbers), so rerunning it rewrites
the same files.
"""
import os

import numpy as np
import plyfile
import trimesh
from pxr import Gf, Sdf, Usd, UsdGeom, Vt

HERE = os.path.dirname(os.path.abspath(__file__))


def bunny_like_ply():
    """An ASCII PLY laid out like the Stanford bunny's (x y z confidence
    intensity; uchar/int face lists): an icosphere pushed into a lumpy body
    with two ears."""
    s = trimesh.creation.icosphere(subdivisions=2)
    v = s.vertices.copy()
    v[:, 1] *= 0.8
    ears = np.exp(-((v[:, 0] - 0.35) ** 2 + (v[:, 2]) ** 2) * 20) + np.exp(-((v[:, 0] + 0.35) ** 2 + v[:, 2] ** 2) * 20)
    v[:, 1] += np.where(v[:, 1] > 0, 0.6 * ears, 0)
    v *= 0.1
    conf = np.linspace(0.5, 1.0, len(v))
    inten = np.linspace(0.1, 0.9, len(v))
    vert = np.array([tuple(p) + (c, i) for p, c, i in zip(v, conf, inten)],
                    dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("confidence", "f4"), ("intensity", "f4")])
    face = np.empty(len(s.faces), dtype=[("vertex_indices", "O")])
    face["vertex_indices"] = [np.array(f, dtype="i4") for f in s.faces]
    el_v = plyfile.PlyElement.describe(vert, "vertex")
    el_f = plyfile.PlyElement.describe(face, "face", val_types={"vertex_indices": "i4"}, len_types={"vertex_indices": "u1"})
    plyfile.PlyData([el_v, el_f], text=True, comments=["bunny-like test mesh made by make_meshes.py"]).write(
        os.path.join(HERE, "bunny_like.ply"))


def colored_binary_ply():
    """A binary little-endian PLY of a torus with per-vertex normals and
    uchar RGBA colours."""
    t = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3, major_sections=16, minor_sections=8)
    n = t.vertex_normals
    col = ((t.vertices - t.vertices.min(0)) / np.ptp(t.vertices, 0) * 255).astype(np.uint8)
    vert = np.array([tuple(p) + tuple(q) + tuple(c) + (255,) for p, q, c in zip(t.vertices, n, col)],
                    dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("nx", "f4"), ("ny", "f4"), ("nz", "f4"),
                           ("red", "u1"), ("green", "u1"), ("blue", "u1"), ("alpha", "u1")])
    face = np.empty(len(t.faces), dtype=[("vertex_indices", "O")])
    face["vertex_indices"] = [np.array(f, dtype="i4") for f in t.faces]
    el_f = plyfile.PlyElement.describe(face, "face", val_types={"vertex_indices": "i4"}, len_types={"vertex_indices": "u1"})
    plyfile.PlyData([plyfile.PlyElement.describe(vert, "vertex"), el_f], byte_order="<").write(
        os.path.join(HERE, "colored_binary.ply"))


def textured_glb():
    """A GLB written by trimesh: a 4x3 grid of quads (as triangles) bent
    into an arc, with normals and uvs, under a node with a transform."""
    nu, nv = 5, 4
    u, v = np.meshgrid(np.linspace(0, 1, nu), np.linspace(0, 1, nv))
    ang = u * np.pi / 2
    verts = np.stack([np.cos(ang), v, np.sin(ang)], -1).reshape(-1, 3)
    normals = np.stack([np.cos(ang), np.zeros_like(v), np.sin(ang)], -1).reshape(-1, 3)
    uv = np.stack([u, v], -1).reshape(-1, 2)
    faces = []
    for j in range(nv - 1):
        for i in range(nu - 1):
            a = j * nu + i
            faces += [[a, a + nu, a + 1], [a + 1, a + nu, a + nu + 1]]
    m = trimesh.Trimesh(verts, faces, vertex_normals=normals, process=False,
                        visual=trimesh.visual.TextureVisuals(uv=uv))
    scene = trimesh.Scene()
    scene.add_geometry(m, node_name="arc", geom_name="arc",
                       transform=trimesh.transformations.translation_matrix([0.5, -1.0, 2.0]))
    with open(os.path.join(HERE, "textured.glb"), "wb") as f:
        f.write(scene.export(file_type="glb"))


def usd_stages():
    """The same stage as text and binary USD: Z up, centimetres, a mesh
    under two transformed Xforms with faceVarying indexed st and
    faceVarying normals, and a second mesh with a matrix and an inverted
    op."""
    for ext in ("usda", "usdc"):
        path = os.path.join(HERE, f"xform_stage.{ext}")
        if os.path.exists(path):
            os.remove(path)
        st = Usd.Stage.CreateNew(path)
        UsdGeom.SetStageUpAxis(st, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(st, 0.01)
        w = UsdGeom.Xform.Define(st, "/World")
        w.AddTranslateOp().Set(Gf.Vec3d(10, 0, 0))
        w.AddRotateXYZOp().Set(Gf.Vec3f(0, 0, 90))
        w.AddScaleOp().Set(Gf.Vec3f(2, 2, 2))
        g = UsdGeom.Xform.Define(st, "/World/Group")
        g.AddOrientOp().Set(Gf.Quatf(0.7071068, 0.7071068, 0, 0))
        g.AddTranslateOp(opSuffix="offset").Set(Gf.Vec3d(0, 0, 1))
        m = UsdGeom.Mesh.Define(st, "/World/Group/Quad")
        m.CreatePointsAttr([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)])
        m.CreateFaceVertexCountsAttr([4, 3])
        m.CreateFaceVertexIndicesAttr([0, 1, 2, 3, 1, 4, 2])
        m.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        pv = UsdGeom.PrimvarsAPI(m).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.faceVarying)
        pv.Set([(0, 0), (0.5, 0), (0.5, 1), (0, 1), (1, 0), (1, 1)])
        # Point 1 of the shared edge 1-2 has another uv in the triangle: a seam.
        pv.SetIndices(Vt.IntArray([0, 1, 2, 3, 4, 5, 2]))
        m.CreateNormalsAttr([(0, 0, 1)] * 7)
        m.SetNormalsInterpolation(UsdGeom.Tokens.faceVarying)
        t = UsdGeom.Mesh.Define(st, "/World/Tri")
        t.CreatePointsAttr([(0, 0, 0), (1, 0, 0), (0, 1, 0)])
        t.CreateFaceVertexCountsAttr([3])
        t.CreateFaceVertexIndicesAttr([0, 1, 2])
        t.AddTransformOp().Set(Gf.Matrix4d(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1))
        inv = t.AddTranslateOp(opSuffix="pivot")
        inv.Set(Gf.Vec3d(1, 1, 1))
        t.GetXformOpOrderAttr().Set(Vt.TokenArray(["xformOp:transform", "!invert!xformOp:translate:pivot"]))
        st.GetRootLayer().Save()


if __name__ == "__main__":
    bunny_like_ply()
    colored_binary_ply()
    textured_glb()
    usd_stages()

"""Writes the Loop-subdivision fixtures read by tests/loopsubdiv.rs, computed
with trimesh's independent implementation (trimesh.remesh.subdivide_loop,
trimesh 5.2.5 as pinned in requirements.txt).

trimesh uses Loop's original even-vertex weight
beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n, pbrt-v4 Warren's 3 / (8 n);
the two agree for valence 3 and 6, so the fixtures use only such closed
meshes: a tetrahedron (every vertex valence 3, new ones 6) and a regularly
triangulated torus (every vertex valence 6). (trimesh 5.2.5 mishandles some
boundary vertices, e.g. it moves the boundary vertex (3, 1) of a 3x3 grid
to (3.25, 1), so meshes with boundaries are not compared.)

Run from the repository root:
    .venv/bin/python tests/data/loopsubdiv/make_fixtures.py
"""
import os
import numpy as np
from trimesh.remesh import subdivide_loop

HERE = os.path.dirname(os.path.abspath(__file__))


def tetrahedron():
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=np.float64)
    f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return v, f


def torus(n, m, big_r=2.0, small_r=0.7):
    """n x m vertices around the major and minor circles, each quad split
    along the same diagonal."""
    v = []
    for i in range(n):
        for j in range(m):
            theta, phi = 2 * np.pi * i / n, 2 * np.pi * j / m
            rho = big_r + small_r * np.cos(phi)
            v.append([rho * np.cos(theta), rho * np.sin(theta), small_r * np.sin(phi)])
    idx = lambda i, j: (i % n) * m + (j % m)
    f = []
    for i in range(n):
        for j in range(m):
            f.append([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)])
            f.append([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)])
    return np.array(v), np.array(f)


def write(name, mesh, levels):
    v, f = mesh
    v2, f2 = subdivide_loop(v, f, iterations=levels)
    with open(os.path.join(HERE, name), "w") as out:
        out.write(f"# trimesh.remesh.subdivide_loop, {levels} levels: {len(v2)} vertices, {len(f2)} faces\n")
        for p in v2:
            out.write(" ".join(repr(float(x)) for x in p) + "\n")


write("tetrahedron_l2.txt", tetrahedron(), 2)
write("torus_8x6_l2.txt", torus(8, 6), 2)

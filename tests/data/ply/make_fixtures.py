"""Writes the binary fixtures of this folder from cube_ascii_crlf.ply with
plyfile (an independent PLY writer): the same values re-encoded.

    .venv/bin/python tests/data/ply/make_fixtures.py
"""

import gzip
import os

import numpy as np
from plyfile import PlyData, PlyElement

HERE = os.path.dirname(os.path.abspath(__file__))
src = PlyData.read(os.path.join(HERE, "cube_ascii_crlf.ply"))
v, f = src["vertex"].data, src["face"].data
faces = [np.array(x) for x in f["vertex_index"]]

# Big-endian, double positions, ushort counts and uint indices, gzipped.
dv = np.zeros(len(v), dtype=[("x", ">f8"), ("y", ">f8"), ("z", ">f8"), ("red", "u1"), ("green", "u1"), ("blue", "u1")])
for c in ("x", "y", "z", "red", "green", "blue"):
    dv[c] = v[c]
df = np.empty(len(faces), dtype=[("vertex_indices", "O")])
df["vertex_indices"] = [x.astype(">u4") for x in faces]
ply = PlyData(
    [
        PlyElement.describe(dv, "vertex"),
        PlyElement.describe(df, "face", len_types={"vertex_indices": "u2"}, val_types={"vertex_indices": "u4"}),
    ],
    byte_order=">",
    comments=["cube_ascii_crlf.ply re-encoded by plyfile"],
)
raw = os.path.join(HERE, "cube_be_double.ply")
ply.write(raw)
with open(raw, "rb") as a, open(raw + ".gz", "wb") as out:
    with gzip.GzipFile(fileobj=out, mode="wb", mtime=0) as b:
        b.write(a.read())
os.remove(raw)

# Little-endian, float positions, short indices, an extra element first.
lv = np.zeros(len(v), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("confidence", "<f4")])
for c in ("x", "y", "z", "confidence"):
    lv[c] = v[c]
lf = np.empty(len(faces), dtype=[("vertex_indices", "O")])
lf["vertex_indices"] = [x.astype("<i2") for x in faces]
extra = np.array([(1, 2.5)], dtype=[("id", "<i4"), ("scale", "<f8")])
PlyData(
    [
        PlyElement.describe(extra, "camera"),
        PlyElement.describe(lv, "vertex"),
        PlyElement.describe(lf, "face", len_types={"vertex_indices": "u1"}, val_types={"vertex_indices": "i2"}),
    ],
    byte_order="<",
    comments=["cube_ascii_crlf.ply re-encoded by plyfile"],
).write(os.path.join(HERE, "cube_le_short.ply"))

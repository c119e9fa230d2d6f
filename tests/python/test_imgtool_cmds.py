"""`imgtool` assemble, average, bloom, cat, makeequiarea, scalenormalmap and
whitebalance, checked with independent tools: the inputs are written and the
outputs read with the OpenEXR Python bindings, and the expected results are
computed with numpy (means, convolutions, the published sRGB matrix).
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import OpenEXR
import pytest

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("PBRT_RS_BIN", REPO / "target" / "release"))
IMGTOOL = BIN_DIR / "imgtool"

# scripts/test sets PBRT_RS_BIN: there a missing binary is a failure, not a skip.
pytestmark = pytest.mark.skipif(
    not IMGTOOL.exists() and "PBRT_RS_BIN" not in os.environ,
    reason=f"{IMGTOOL} not built (run scripts/setup or cargo build --release)",
)


def imgtool(*args, check=True):
    r = subprocess.run([str(IMGTOOL), *map(str, args)], capture_output=True, text=True)
    if check:
        assert r.returncode == 0, r.stderr
    return r


def box(x0, y0, x1, y1):
    """An OpenEXR box2i (inclusive corners)."""
    return (np.array([x0, y0], dtype=np.int32), np.array([x1, y1], dtype=np.int32))


def write_exr(path, rgb, data_origin=None, full=None):
    """Float RGB `rgb` (h, w, 3); optionally a data window at `data_origin`
    inside a display window of size `full` (w, h)."""
    h, w = rgb.shape[:2]
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    if data_origin is not None:
        x0, y0 = data_origin
        header["dataWindow"] = box(x0, y0, x0 + w - 1, y0 + h - 1)
        header["displayWindow"] = box(0, 0, full[0] - 1, full[1] - 1)
    with OpenEXR.File(header, {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}) as f:
        f.write(str(path))


def read_exr(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = f.channels()
        return np.stack([ch[c].pixels.astype(np.float64) for c in "RGB"], axis=-1)


def test_assemble_of_tiles_written_by_openexr_equals_the_full_image(tmp_path):
    rng = np.random.default_rng(1)
    h, w = 29, 41
    full = rng.uniform(-1, 5, (h, w, 3)).astype(np.float32)
    tiles = []
    for (x0, x1) in [(0, 13), (13, 41)]:
        for (y0, y1) in [(0, 7), (7, 29)]:
            f = tmp_path / f"tile-{x0}-{y0}.exr"
            write_exr(f, full[y0:y1, x0:x1], data_origin=(x0, y0), full=(w, h))
            tiles.append(f)
    out = tmp_path / "full.exr"
    r = imgtool("assemble", "--outfile", out, *tiles)
    assert r.stderr == ""
    np.testing.assert_array_equal(read_exr(out), full.astype(np.float64))


def test_average_equals_numpy_mean(tmp_path):
    rng = np.random.default_rng(2)
    images = [rng.uniform(0, 10, (13, 17, 3)).astype(np.float32) for _ in range(5)]
    for i, im in enumerate(images):
        write_exr(tmp_path / f"frame-{i:02d}.exr", im)
    out = tmp_path / "mean.exr"
    imgtool("average", "--outfile", out, tmp_path / "frame-")
    expected = np.mean(np.stack(images).astype(np.float64), axis=0)
    np.testing.assert_allclose(read_exr(out), expected, rtol=1e-6, atol=1e-6)


def blur(img, radius, sigma):
    """Separable Gaussian blur by numpy shifts with edge padding."""
    d = np.arange(-radius, radius + 1)
    k = np.exp(-(d**2) / (2 * sigma**2))
    k /= k.sum()
    h, w = img.shape[:2]
    p = np.pad(img, ((radius, radius), (radius, radius), (0, 0)), mode="edge")
    out = np.zeros_like(img)
    for i, ky in enumerate(k):
        for j, kx in enumerate(k):
            out += ky * kx * p[i : i + h, j : j + w]
    return out


def test_bloom_matches_numpy_convolution(tmp_path):
    rng = np.random.default_rng(3)
    im = rng.uniform(0, 0.9, (24, 31, 3)).astype(np.float32)
    im[4, 6] = [5, 4, 3]
    im[20, 30] = [0.1, 8, 0.1]
    write_exr(tmp_path / "in.exr", im)
    out = tmp_path / "out.exr"
    imgtool("bloom", "--level", "1", "--width", "7", "--iterations", "3", "--scale", "0.6", "--outfile", out, tmp_path / "in.exr")
    src = im.astype(np.float64)
    t = np.where((src > 1).any(axis=-1, keepdims=True), src, 0.0)
    blurred, total = t, np.zeros_like(t)
    for _ in range(3):
        blurred = blur(blurred, 3, 1.5)
        total += blurred
    np.testing.assert_allclose(read_exr(out), src + 0.6 / 3 * total, atol=2e-5)


def test_cat_csv_reads_back_with_numpy(tmp_path):
    rng = np.random.default_rng(4)
    im = rng.normal(0, 100, (5, 7, 3)).astype(np.float32)
    write_exr(tmp_path / "c.exr", im)
    r = imgtool("cat", "--csv", tmp_path / "c.exr")
    vals = np.loadtxt(r.stdout.splitlines(), delimiter=",", dtype=np.float64).astype(np.float32)
    # Shortest round-trip text: every float32 comes back exactly. The
    # channels print in file order, which EXR sorts by name: B, G, R (as
    # pbrt-v4's ReadEXR keeps them).
    np.testing.assert_array_equal(vals, im[..., ::-1].reshape(-1, 3))
    r = imgtool("cat", tmp_path / "c.exr")
    first = r.stdout.splitlines()[8]
    assert first.startswith("(1, 1): ")


def test_makeequiarea_of_constant_is_constant(tmp_path):
    im = np.full((32, 64, 3), [0.25, 0.5, 2.0], dtype=np.float32)
    write_exr(tmp_path / "ll.exr", im)
    out = tmp_path / "eq.exr"
    imgtool("makeequiarea", "--resolution", "40", "--outfile", out, tmp_path / "ll.exr")
    got = read_exr(out)
    assert got.shape == (40, 40, 3)
    np.testing.assert_allclose(got, np.broadcast_to([0.25, 0.5, 2.0], got.shape), rtol=1e-5)


def test_scalenormalmap_normals_are_unit(tmp_path):
    rng = np.random.default_rng(5)
    v = rng.normal(size=(16, 16, 3))
    v[..., 2] = np.abs(v[..., 2]) + 0.5
    n = v / np.linalg.norm(v, axis=-1, keepdims=True)
    write_exr(tmp_path / "n.exr", ((n + 1) / 2).astype(np.float32))
    out = tmp_path / "n2.exr"
    imgtool("scalenormalmap", "--scale", "0.75", "--outfile", out, tmp_path / "n.exr")
    m = 2 * read_exr(out) - 1
    np.testing.assert_allclose(np.linalg.norm(m, axis=-1), 1.0, atol=1e-5)
    np.testing.assert_allclose(m[..., :2], 0.75 * n[..., :2], atol=1e-5)


# XYZ -> linear sRGB, IEC 61966-2-1.
SRGB_FROM_XYZ = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])


def test_whitebalance_takes_illuminant_a_white_to_srgb_white(tmp_path):
    x, y = 0.44757, 0.40745  # CIE illuminant A
    white = SRGB_FROM_XYZ @ np.array([x / y, 1.0, (1 - x - y) / y])
    scale = np.linspace(0.1, 2, 12).reshape(3, 4, 1)
    im = (scale * white).astype(np.float32)
    write_exr(tmp_path / "a.exr", im)
    out = tmp_path / "wb.exr"
    imgtool("whitebalance", "--illuminant", "A", "--outfile", out, tmp_path / "a.exr")
    np.testing.assert_allclose(read_exr(out), np.broadcast_to(scale, im.shape), rtol=3e-3)

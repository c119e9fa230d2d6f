"""Image formats and `imgtool convert` / `imgtool info` (issue 4 §1, §3;
spec §1.2, §4), checked with independent libraries.

* Files we write (through `imgtool convert`, from files numpy, Pillow or
  OpenEXR wrote) are read by OpenEXR (pixels and attributes; half, float,
  many channels with G-buffer names), Pillow (8-bit PNG, QOI), numpy (PFM)
  and a small RGBE decoder written here from Greg Ward's description of the
  Radiance format (imageio's HDR plugin needs the FreeImage library, which
  is not installed).
* Our readers read files those libraries write (16-bit PNG, half and float
  EXRs with many channels and every metadata attribute), checked through
  `imgtool info` and `imgtool convert`.
* `info` output is compared line by line with lines built here from the C
  printf formats of pbrt-v4's `printImageStats` (Python's `%` operator
  implements C's conversions) and numpy statistics.
* `convert`'s operations are compared with numpy evaluations of their
  formulas (spec §1.2).
"""

import os
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import OpenEXR
import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("PBRT_RS_BIN", REPO / "target" / "release"))
IMGTOOL = BIN_DIR / "imgtool"

# scripts/test sets PBRT_RS_BIN: there a missing binary is a failure, not a skip.
pytestmark = pytest.mark.skipif(
    not IMGTOOL.exists() and "PBRT_RS_BIN" not in os.environ,
    reason=f"{IMGTOOL} not built (run scripts/setup or cargo build --release)",
)

GBUFFER = [
    "R", "G", "B", "Albedo.R", "Albedo.G", "Albedo.B", "P.X", "P.Y", "P.Z", "dzdx", "dzdy", "N.X", "N.Y",
    "N.Z", "Ns.X", "Ns.Y", "Ns.Z", "u", "v", "Variance.R", "Variance.G", "Variance.B", "RelativeVariance.R",
    "RelativeVariance.G", "RelativeVariance.B",
]


def imgtool(*args, check=True):
    r = subprocess.run([str(IMGTOOL), *map(str, args)], capture_output=True, text=True, timeout=300)
    if check:
        assert r.returncode == 0, f"imgtool {' '.join(map(str, args))}: {r.returncode}\n{r.stderr}"
    return r


def box(x0, y0, x1, y1):
    return (np.array([x0, y0], dtype=np.int32), np.array([x1, y1], dtype=np.int32))


def write_exr(path, channels, header_extra=None):
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    header.update(header_extra or {})
    with OpenEXR.File(header, {k: np.ascontiguousarray(v) for k, v in channels.items()}) as f:
        f.write(str(path))


def read_exr(path):
    f = OpenEXR.File(str(path), separate_channels=True)
    return f.header(), {k: v.pixels for k, v in f.channels().items()}


# ---------------------------------------------------------------- sRGB curves (IEC 61966-2-1)


def srgb_to_linear(v):
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(v):
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(np.maximum(v, 0), 1 / 2.4) - 0.055)


# ---------------------------------------------------------------- independent PNG, PFM, RGBE code


def write_png16_rgb(path, a):
    """A 16-bit RGB PNG (filter 0 on every row), from the PNG specification."""
    h, w, _ = a.shape
    raw = b"".join(b"\0" + a[y].astype(">u2").tobytes() for y in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)
    Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def write_pfm(path, a, little=True):
    """`a` (h, w, 3) or (h, w) float32; rows bottom to top."""
    h, w = a.shape[:2]
    kind = b"PF" if a.ndim == 3 else b"Pf"
    scale = b"-1.0" if little else b"1.0"
    data = np.ascontiguousarray(a[::-1]).astype("<f4" if little else ">f4").tobytes()
    Path(path).write_bytes(kind + b"\n%d %d\n" % (w, h) + scale + b"\n" + data)


def read_pfm(path):
    data = Path(path).read_bytes()
    parts = data.split(b"\n", 3)
    kind, dims, scale, raster = parts
    w, h = map(int, dims.split())
    nc = 3 if kind == b"PF" else 1
    dt = "<f4" if float(scale) < 0 else ">f4"
    a = np.frombuffer(raster, dtype=dt, count=w * h * nc).reshape(h, w, nc)[::-1]
    return kind, (w, h), float(scale), a * abs(float(scale))


def read_rgbe(path):
    """Radiance RGBE: header lines up to a blank line, the resolution line
    `-Y h +X w`, then scan lines, each either new-style run-length encoded
    (2, 2, w>>8, w&255, then four channel runs) or flat RGBE quadruples."""
    data = Path(path).read_bytes()
    end = data.index(b"\n\n") + 2
    nl = data.index(b"\n", end)
    res = data[end:nl].split()
    assert res[0] == b"-Y" and res[2] == b"+X", res
    h, w = int(res[1]), int(res[3])
    pos = nl + 1
    out = np.zeros((h, w, 4), dtype=np.uint8)
    for y in range(h):
        if data[pos] == 2 and data[pos + 1] == 2 and ((data[pos + 2] << 8) | data[pos + 3]) == w and w >= 8:
            pos += 4
            for c in range(4):
                x = 0
                while x < w:
                    n = data[pos]
                    pos += 1
                    if n > 128:
                        n -= 128
                        out[y, x : x + n, c] = data[pos]
                        pos += 1
                    else:
                        out[y, x : x + n, c] = np.frombuffer(data[pos : pos + n], dtype=np.uint8)
                        pos += n
                    x += n
        else:
            out[y] = np.frombuffer(data[pos : pos + 4 * w], dtype=np.uint8).reshape(w, 4)
            pos += 4 * w
    e = out[..., 3].astype(np.int32)
    f = np.where(e == 0, 0.0, np.ldexp(1.0, e - (128 + 8)))
    return (out[..., :3].astype(np.float64) + np.where(e == 0, 0, 0.5)[..., None]) * f[..., None]


def write_rgbe_flat(path, rgb):
    """Flat (uncompressed) RGBE, with the frexp encoding of the format."""
    h, w, _ = rgb.shape
    m = rgb.max(axis=2)
    mant, ex = np.frexp(m)
    scale = np.where(m > 1e-32, mant * 256.0 / np.where(m > 0, m, 1), 0)
    q = np.zeros((h, w, 4), dtype=np.uint8)
    q[..., :3] = np.floor(rgb * scale[..., None]).astype(np.uint8)
    q[..., 3] = np.where(m > 1e-32, ex + 128, 0)
    Path(path).write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + q.tobytes())


# ---------------------------------------------------------------- info, with C formats


def fmt_float(v):
    """pbrt-v4's `%f` of a Float (shortest round trip, positional for
    exponents in [-6, 9)); the test values keep to that range."""
    return np.format_float_positional(np.float32(v), unique=True, trim="-")


def info_lines(name, img_channels, res, fmt, color_space, metadata=()):
    lines = [f"{name}:", "\tresolution (%d, %d)" % res, f"\tpixel format: {fmt}", f"\tcolor space : {color_space}"]
    lines += list(metadata)
    lines.append("\tChannels:")
    for ch, v in img_channels:
        v = np.asarray(v, dtype=np.float32).ravel()
        finite = v[np.isfinite(v)]
        n_inf = int(np.isinf(v).sum())
        n_nan = int(np.isnan(v).sum())
        if finite.size:
            mn, mx, avg = float(finite.min()), float(finite.max()), float(finite.astype(np.float64).sum()) / finite.size
            avg_s = "%12g" % avg
        else:
            mn, mx = float("inf"), float("-inf")
            avg_s = "%12s" % "-nan"
        lines.append("\t    %20s: min %12g max %12g avg %s (%d infinite, %d not-a-number)" % (ch, mn, mx, avg_s, n_inf, n_nan))
    return lines


def matrix_text(m):
    rows = ["[ " + ", ".join(fmt_float(x) for x in row) + " ]" for row in m]
    return "[ " + ", ".join(rows) + " ]"


def test_info_of_multichannel_exrs_written_by_openexr(tmp_path):
    rng = np.random.default_rng(1)
    h, w = 7, 11
    chans = {n: (rng.normal(size=(h, w)) * 3).astype(np.float32) for n in GBUFFER}
    chans["P.X"][0, 0] = np.inf
    chans["P.X"][1, 2] = -np.inf
    chans["P.Y"][3, 3] = np.nan
    chans["dzdx"][:] = np.nan
    w2c = np.array([[1, 0.5, 0, 2], [0, 1, 0, -3.25], [0, 0, 1, 8], [0, 0, 0, 1]], dtype=np.float32)
    w2n = np.array([[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 1, -0.5], [0, 0, 1, 0]], dtype=np.float32)
    extra = {
        "dataWindow": box(4, 3, 4 + w - 1, 3 + h - 1),
        "displayWindow": box(0, 0, 31, 19),
        "renderTimeSeconds": 3725.25,
        "worldToCamera": w2c,
        "worldToNDC": w2n,
        "samplesPerPixel": 256,
        "MSE": 0.0123,
        "renderer": "test suite",
        "owner": "nobody",
        "tags": ["a", "b c"],
        "chromaticities": (0.708, 0.292, 0.170, 0.797, 0.131, 0.046, 0.3127, 0.3290),
    }
    for dtype, fmt in [(np.float32, "Float"), (np.float16, "Half")]:
        path = tmp_path / f"g-{fmt}.exr"
        write_exr(path, {k: v.astype(dtype) for k, v in chans.items()}, extra)
        r = imgtool("info", path)
        assert r.returncode == 0
        meta = [
            "\tfull resolution (32, 20)",
            "\tpixel bounds (4, 3) - (15, 10)",
            "\trender time: 1h 2m %.02fs (total %.02fs)" % (np.float32(5.25), np.float32(3725.25)),
            f"\tcamera from world: {matrix_text(w2c)}",
            f"\tNDC from world: {matrix_text(w2n)}",
            "\tsamples per pixel: 256",
            "\tMSE vs. reference image: %g" % float(np.float32(0.0123)),
            '\t"owner": "nobody"',
            '\t"renderer": "test suite"',
            '\t"tags": [ "a" "b c" ]',
        ]
        # EXR keeps channels sorted; pbrt-v4 reads them in that order.
        order = sorted(GBUFFER)
        want = info_lines(str(path), [(n, chans[n].astype(dtype)) for n in order], (w, h), fmt, "rec2020", meta)
        assert r.stdout.splitlines() == want


def test_info_of_png_pfm_and_plain_exr(tmp_path):
    rng = np.random.default_rng(2)
    a = rng.integers(0, 256, size=(5, 6, 3), dtype=np.uint8)
    Image.fromarray(a).save(tmp_path / "a.png")
    r = imgtool("info", tmp_path / "a.png")
    lin = srgb_to_linear(a / 255.0).astype(np.float32)
    want = info_lines(str(tmp_path / "a.png"), [(c, lin[..., i]) for i, c in enumerate("RGB")], (6, 5), "U256", "sRGB")
    assert r.stdout.splitlines() == want
    # Grey PNGs have no colour space.
    Image.fromarray(a[..., 0]).save(tmp_path / "g.png")
    r = imgtool("info", tmp_path / "g.png")
    lin = srgb_to_linear(a[..., 0] / 255.0).astype(np.float32)
    assert r.stdout.splitlines() == info_lines(str(tmp_path / "g.png"), [("Y", lin)], (6, 5), "U256", " (unspecified)")

    f = rng.normal(size=(4, 3, 3)).astype(np.float32)
    write_pfm(tmp_path / "a.pfm", f, little=False)
    r = imgtool("info", tmp_path / "a.pfm")
    want = info_lines(str(tmp_path / "a.pfm"), [(c, f[..., i]) for i, c in enumerate("RGB")], (3, 4), "Float", "sRGB")
    assert r.stdout.splitlines() == want

    # An EXR with no chromaticities: colour space unspecified; data window
    # and display window always present.
    write_exr(tmp_path / "p.exr", {"Y": f[..., 0]})
    r = imgtool("info", tmp_path / "p.exr", tmp_path / "a.pfm")
    meta = ["\tfull resolution (3, 4)", "\tpixel bounds (0, 0) - (3, 4)"]
    want = info_lines(str(tmp_path / "p.exr"), [("Y", f[..., 0])], (3, 4), "Float", " (unspecified)", meta)
    want += info_lines(str(tmp_path / "a.pfm"), [(c, f[..., i]) for i, c in enumerate("RGB")], (3, 4), "Float", "sRGB")
    assert r.stdout.splitlines() == want

    r = imgtool("info", tmp_path / "missing.exr", check=False)
    assert r.returncode == 1 and "missing.exr" in r.stderr and r.stderr.startswith("Error: ")


# ---------------------------------------------------------------- EXR written by us, read by OpenEXR


def test_exr_convert_keeps_channels_values_and_attributes(tmp_path):
    rng = np.random.default_rng(3)
    h, w = 9, 13
    chans = {n: (rng.normal(size=(h, w)) * 10).astype(np.float32) for n in GBUFFER}
    w2c = np.arange(16, dtype=np.float32).reshape(4, 4) / 8
    extra = {
        "dataWindow": box(2, 5, 2 + w - 1, 5 + h - 1),
        "displayWindow": box(0, 0, 39, 29),
        "worldToCamera": w2c,
        "worldToNDC": w2c.T.copy(),
        "chromaticities": (0.68, 0.32, 0.265, 0.69, 0.15, 0.06, 0.3127, 0.329),
    }
    for dtype in (np.float32, np.float16):
        src = tmp_path / "in.exr"
        write_exr(src, {k: v.astype(dtype) for k, v in chans.items()}, extra)
        out = tmp_path / "out.exr"
        imgtool("convert", "--outfile", out, src)
        hdr, px = read_exr(out)
        assert sorted(px) == sorted(GBUFFER)
        assert [c.name for c in hdr["channels"]] == sorted(GBUFFER)
        for n in GBUFFER:
            assert px[n].dtype == dtype
            np.testing.assert_array_equal(px[n], chans[n].astype(dtype))
        assert hdr["compression"] == OpenEXR.ZIP_COMPRESSION
        np.testing.assert_array_equal(hdr["dataWindow"][0], [2, 5])
        np.testing.assert_array_equal(hdr["dataWindow"][1], [2 + w - 1, 5 + h - 1])
        np.testing.assert_array_equal(hdr["displayWindow"][1], [39, 29])
        np.testing.assert_array_equal(hdr["worldToCamera"], w2c)
        np.testing.assert_array_equal(hdr["worldToNDC"], w2c.T)
        # Primaries as given; the white is the colour space's, computed (as in
        # pbrt-v4) from the D65 spectrum: (0.31273, 0.32902).
        np.testing.assert_allclose(hdr["chromaticities"][:6], extra["chromaticities"][:6], rtol=1e-6)
        np.testing.assert_allclose(hdr["chromaticities"][6:], extra["chromaticities"][6:], atol=1e-4)

    # --fp16 rounds to half; --crop keeps the crop as the data window.
    src = tmp_path / "in.exr"
    write_exr(src, {k: v for k, v in chans.items()}, extra)
    out = tmp_path / "crop.exr"
    imgtool("convert", "--fp16", "--crop", "4,-5,6,9", "--outfile", out, src)
    hdr, px = read_exr(out)
    np.testing.assert_array_equal(hdr["dataWindow"][0], [4, 6])
    np.testing.assert_array_equal(hdr["dataWindow"][1], [8, 8])
    np.testing.assert_array_equal(hdr["displayWindow"][1], [39, 29])
    for n in GBUFFER:
        assert px[n].dtype == np.float16
        np.testing.assert_array_equal(px[n], chans[n][1:4, 2:7].astype(np.float16))

    # A crop outside the pixel bounds is an error.
    r = imgtool("convert", "--crop", "0,4,0,4", "--outfile", tmp_path / "bad.exr", src, check=False)
    assert r.returncode == 1
    assert "crop window bounds (0,0)-(4,4) are not inside image's pixel bounds (2,5)-(15,14)." in r.stderr


def test_exr_srgb_is_written_without_chromaticities(tmp_path):
    a = np.random.default_rng(4).integers(0, 256, size=(4, 5, 4), dtype=np.uint8)
    Image.fromarray(a, "RGBA").save(tmp_path / "a.png")
    imgtool("convert", "--outfile", tmp_path / "a.exr", tmp_path / "a.png")
    hdr, px = read_exr(tmp_path / "a.exr")
    assert "chromaticities" not in hdr
    # 8-bit input is written as half of the linearised values.
    for i, c in enumerate("RGBA"):
        assert px[c].dtype == np.float16
        np.testing.assert_allclose(px[c].astype(np.float64), srgb_to_linear(a[..., i] / 255.0), rtol=1e-3, atol=1e-4)
    # --colorspace writes the chromaticities of the target.
    imgtool("convert", "--colorspace", "ACES2065-1", "--outfile", tmp_path / "aces.exr", tmp_path / "a.exr")
    hdr, _ = read_exr(tmp_path / "aces.exr")
    np.testing.assert_allclose(hdr["chromaticities"], (0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.077, 0.32168, 0.33767), atol=2e-4)


# ---------------------------------------------------------------- PNG, QOI


def test_png_8bit_through_convert_is_exact(tmp_path):
    rng = np.random.default_rng(5)
    for mode, shape in [("RGB", (6, 7, 3)), ("RGBA", (6, 7, 4)), ("L", (6, 7))]:
        a = rng.integers(0, 256, size=shape, dtype=np.uint8)
        Image.fromarray(a, mode).save(tmp_path / "in.png")
        imgtool("convert", "--outfile", tmp_path / "out.png", tmp_path / "in.png")
        b = np.asarray(Image.open(tmp_path / "out.png"))
        assert Image.open(tmp_path / "out.png").mode == mode
        np.testing.assert_array_equal(b, a)


def test_float_to_png_is_dithered_srgb(tmp_path):
    rng = np.random.default_rng(6)
    f = rng.uniform(0, 1, size=(32, 40, 3)).astype(np.float32)
    f[0, 0] = [-1, 2, 0.5]
    write_exr(tmp_path / "f.exr", {c: f[..., i] for i, c in enumerate("RGB")})
    r = imgtool("convert", "--outfile", tmp_path / "f.png", tmp_path / "f.exr")
    assert f"{tmp_path / 'f.png'}: 2 out of gamut pixel channels clamped to [0,1]." in r.stderr
    b = np.asarray(Image.open(tmp_path / "f.png")).astype(np.float64)
    exact = 255 * linear_to_srgb(np.clip(f, 0, 1))
    assert np.abs(b - exact).max() <= 1.0
    # Dithering is unbiased: a constant mid-grey averages to its exact value.
    c = np.full((64, 64, 3), 0.3, dtype=np.float32)
    write_exr(tmp_path / "c.exr", {ch: c[..., i] for i, ch in enumerate("RGB")})
    imgtool("convert", "--outfile", tmp_path / "c.png", tmp_path / "c.exr")
    b = np.asarray(Image.open(tmp_path / "c.png")).astype(np.float64)
    assert abs(b.mean() - 255 * linear_to_srgb(0.3)) < 0.02
    assert len(np.unique(b)) == 2


def test_png16_read_as_linearised_half(tmp_path):
    rng = np.random.default_rng(7)
    a = rng.integers(0, 65536, size=(5, 9, 3), dtype=np.uint16)
    write_png16_rgb(tmp_path / "p16.png", a)
    imgtool("convert", "--outfile", tmp_path / "p16.exr", tmp_path / "p16.png")
    _, px = read_exr(tmp_path / "p16.exr")
    want = srgb_to_linear(a / 65535.0)
    for i, c in enumerate("RGB"):
        assert px[c].dtype == np.float16
        # Rounded to half from a float32 evaluation: within one half ulp.
        np.testing.assert_allclose(px[c].astype(np.float64), want[..., i], rtol=2 ** -10, atol=1e-7)
    # Grey 16-bit from Pillow.
    g = rng.integers(0, 65536, size=(4, 6), dtype=np.uint16)
    Image.fromarray(g).save(tmp_path / "g16.png")
    imgtool("convert", "--outfile", tmp_path / "g16.exr", tmp_path / "g16.png")
    _, px = read_exr(tmp_path / "g16.exr")
    np.testing.assert_allclose(px["Y"].astype(np.float64), srgb_to_linear(g / 65535.0), rtol=2 ** -10, atol=1e-7)


def test_qoi_read_and_written_by_pillow(tmp_path):
    rng = np.random.default_rng(8)
    for mode, nc in [("RGB", 3), ("RGBA", 4)]:
        a = rng.integers(0, 256, size=(8, 5, nc), dtype=np.uint8)
        a[2:6, 1:4] = a[0, 0]  # runs
        Image.fromarray(a, mode).save(tmp_path / "in.qoi")
        imgtool("convert", "--outfile", tmp_path / "out.qoi", tmp_path / "in.qoi")
        b = np.asarray(Image.open(tmp_path / "out.qoi"))
        np.testing.assert_array_equal(b, a)
        # And through PNG.
        imgtool("convert", "--outfile", tmp_path / "out.png", tmp_path / "in.qoi")
        np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "out.png")), a)
    f = rng.uniform(0, 1, size=(6, 6, 3)).astype(np.float32)
    write_exr(tmp_path / "f.exr", {c: f[..., i] for i, c in enumerate("RGB")})
    imgtool("convert", "--outfile", tmp_path / "f.qoi", tmp_path / "f.exr")
    b = np.asarray(Image.open(tmp_path / "f.qoi")).astype(np.float64)
    assert np.abs(b - 255 * linear_to_srgb(f)).max() <= 1.0


# ---------------------------------------------------------------- PFM, HDR


def test_pfm_both_byte_orders_and_our_writer(tmp_path):
    rng = np.random.default_rng(9)
    f = rng.normal(size=(5, 7, 3)).astype(np.float32)
    for little in (True, False):
        write_pfm(tmp_path / "in.pfm", f, little)
        imgtool("convert", "--outfile", tmp_path / "out.exr", tmp_path / "in.pfm")
        _, px = read_exr(tmp_path / "out.exr")
        for i, c in enumerate("RGB"):
            np.testing.assert_array_equal(px[c], f[..., i])
    write_exr(tmp_path / "f.exr", {c: f[..., i] for i, c in enumerate("RGB")})
    imgtool("convert", "--outfile", tmp_path / "f.pfm", tmp_path / "f.exr")
    kind, size, scale, a = read_pfm(tmp_path / "f.pfm")
    assert (kind, size, scale) == (b"PF", (7, 5), -1.0)
    assert (tmp_path / "f.pfm").read_bytes().startswith(b"PF\n7 5\n-1.000000\n")
    np.testing.assert_array_equal(a, f)
    # Greyscale Pf reads as Y.
    write_pfm(tmp_path / "g.pfm", f[..., 0])
    imgtool("convert", "--outfile", tmp_path / "g.exr", tmp_path / "g.pfm")
    _, px = read_exr(tmp_path / "g.exr")
    np.testing.assert_array_equal(px["Y"], f[..., 0])


def test_hdr_written_and_read(tmp_path):
    rng = np.random.default_rng(10)
    f = (rng.uniform(0, 4, size=(6, 20, 3)) ** 3).astype(np.float32)
    write_exr(tmp_path / "f.exr", {c: f[..., i] for i, c in enumerate("RGB")})
    imgtool("convert", "--outfile", tmp_path / "f.hdr", tmp_path / "f.exr")
    back = read_rgbe(tmp_path / "f.hdr")
    m = f.max(axis=2, keepdims=True)
    assert np.all(np.abs(back - f) <= m / 128)
    # Reading a flat RGBE file written here.
    write_rgbe_flat(tmp_path / "flat.hdr", f.astype(np.float64))
    imgtool("convert", "--outfile", tmp_path / "flat.exr", tmp_path / "flat.hdr")
    _, px = read_exr(tmp_path / "flat.exr")
    got = np.stack([px[c] for c in "RGB"], axis=-1)
    assert np.all(np.abs(got - f) <= m / 128)
    r = imgtool("info", tmp_path / "flat.hdr")
    assert r.stdout.splitlines()[3] == "\tcolor space :  (unspecified)"


# ---------------------------------------------------------------- convert's operations


def rgb_exr(path, f):
    write_exr(path, {c: f[..., i] for i, c in enumerate("RGB")})


def rgb_of(path):
    _, px = read_exr(path)
    return np.stack([px[c] for c in "RGB"], axis=-1).astype(np.float64)


def test_convert_operations_match_their_formulas(tmp_path):
    rng = np.random.default_rng(11)
    f = rng.uniform(0, 3, size=(6, 8, 3)).astype(np.float32)
    src = tmp_path / "in.exr"
    rgb_exr(src, f)
    out = tmp_path / "out.exr"
    f64 = f.astype(np.float64)

    imgtool("convert", "--scale", "2.5", "--outfile", out, src)
    np.testing.assert_allclose(rgb_of(out), f64 * 2.5, rtol=1e-6)

    imgtool("convert", "--gamma", "2.2", "--outfile", out, src)
    np.testing.assert_allclose(rgb_of(out), f64 ** np.float32(2.2), rtol=1e-5)

    imgtool("convert", "--bw", "--outfile", out, src)
    np.testing.assert_allclose(rgb_of(out), np.repeat(f64.mean(axis=2, keepdims=True), 3, axis=2), rtol=1e-6)

    imgtool("convert", "--clamp", "1.5", "--outfile", out, src)
    m = f64.max(axis=2, keepdims=True)
    np.testing.assert_allclose(rgb_of(out), np.where(m > 1.5, f64 * 1.5 / m, f64), rtol=1e-6)

    imgtool("convert", "--tonemap", "--maxluminance", "2", "--outfile", out, src)
    lum = f64.mean(axis=2, keepdims=True)
    np.testing.assert_allclose(rgb_of(out), f64 * (1 + lum / 4) / (1 + lum), rtol=1e-5)

    imgtool("convert", "--preservecolors", "--outfile", out, src)
    np.testing.assert_allclose(rgb_of(out), np.where(m > 1, f64 / m, f64), rtol=1e-6)

    imgtool("convert", "--aces-filmic", "--outfile", out, src)
    aces = np.clip(f64 * (2.51 * f64 + 0.03) / (f64 * (2.43 * f64 + 0.59) + 0.14), 0, 1)
    np.testing.assert_allclose(rgb_of(out), aces, rtol=1e-5)

    # Several value-changing operations are applied in pbrt-v4's order.
    imgtool("convert", "--scale", "0.5", "--gamma", "2", "--tonemap", "--outfile", out, src)
    g = (f64 * 0.5) ** 2
    lum = g.mean(axis=2, keepdims=True)
    np.testing.assert_allclose(rgb_of(out), g * (1 + lum) / (1 + lum), rtol=1e-5)

    imgtool("convert", "--flipy", "--outfile", out, src)
    np.testing.assert_array_equal(rgb_of(out), f64[::-1])

    imgtool("convert", "--repeatpix", "3", "--outfile", out, src)
    np.testing.assert_array_equal(rgb_of(out), np.repeat(np.repeat(f64, 3, axis=0), 3, axis=1))

    imgtool("convert", "--crop", "1,-4,2,5", "--outfile", out, src)
    np.testing.assert_array_equal(rgb_of(out), f64[2:5, 1:5])

    imgtool("convert", "--colorspace", "rec2020", "--outfile", out, src)
    # The published BT.709 → BT.2020 matrix (ITU-R BT.2087, eq. 3).
    M = np.array([[0.6274, 0.3293, 0.0433], [0.0691, 0.9195, 0.0114], [0.0164, 0.0880, 0.8956]])
    np.testing.assert_allclose(rgb_of(out), f64 @ M.T, rtol=2e-3, atol=2e-3)

    # Despike: one hot pixel replaced by the median of its neighbourhood.
    d = np.ones((5, 5, 3), dtype=np.float32)
    d[2, 2] = 100
    d[1, 1] = 2
    rgb_exr(src, d)
    r = imgtool("convert", "--despike", "50", "--outfile", out, src)
    assert r.stderr.strip().endswith(f"{src}: despiked 1 pixels")
    want = d.astype(np.float64).copy()
    want[2, 2] = 1
    np.testing.assert_array_equal(rgb_of(out), want)


def test_convert_channels_and_usage_errors(tmp_path):
    rng = np.random.default_rng(12)
    chans = {n: rng.uniform(size=(3, 4)).astype(np.float32) for n in ["R", "G", "B", "Albedo.R", "N.X"]}
    src = tmp_path / "in.exr"
    write_exr(src, chans)
    # To a format without AOVs: RGB only, with pbrt-v4's warning.
    r = imgtool("convert", "--outfile", tmp_path / "o.pfm", src)
    assert "image has non-RGBA channels but converting to an image format that can't store them. Converting RGB only." in r.stderr
    _, _, _, a = read_pfm(tmp_path / "o.pfm")
    np.testing.assert_array_equal(a, np.stack([chans[c] for c in "RGB"], axis=-1))
    # --channels selects (and orders) channels.
    imgtool("convert", "--channels", "N.X,Albedo.R", "--outfile", tmp_path / "o.exr", src)
    _, px = read_exr(tmp_path / "o.exr")
    assert sorted(px) == ["Albedo.R", "N.X"]
    np.testing.assert_array_equal(px["N.X"], chans["N.X"])
    r = imgtool("convert", "--channels", "R,Q", "--outfile", tmp_path / "o.exr", src, check=False)
    assert r.returncode == 1 and 'image doesn\'t have channels "R,Q".' in r.stderr

    for args, msg in [
        (["--outfile", "x.exr"], "input filename not specified"),
        ([str(src)], "--outfile filename must be specified"),
        (["--scale", "0", "--outfile", "x.exr", str(src)], "--scale value must be non-zero"),
        (["--repeatpix", "0", "--outfile", "x.exr", str(src)], "--repeatpix value must be greater than zero"),
        (["--maxluminance", "-1", "--outfile", "x.exr", str(src)], "--maxluminance value must be greater than zero"),
        (["--bogus", "--outfile", "x.exr", str(src)], "--bogus: unknown command flag"),
        (["--outfile", "x.exr", str(src), str(src)], f"{src}: unknown command flag"),
        (["--crop", "1,2,3", "--outfile", "x.exr", str(src)], 'invalid value "1,2,3" for --crop argument'),
    ]:
        r = imgtool("convert", *args, check=False)
        assert r.returncode == 1
        assert r.stderr.startswith(f"imgtool convert: {msg}\n\nusage: imgtool convert [options] <filename>\n"), r.stderr
    r = imgtool("convert", "--colorspace", "nope", "--outfile", tmp_path / "x.exr", src, check=False)
    assert r.returncode == 1 and "Error: nope: color space unknown." in r.stderr
    r = imgtool("convert", "--outfile", tmp_path / "x.exr", tmp_path / "missing.png", check=False)
    assert r.returncode == 1 and "missing.png" in r.stderr
    r = imgtool("convert", "--outfile", tmp_path / "x.jpg", src, check=False)
    assert r.returncode == 1 and "no support for writing images with this extension" in r.stderr


def test_damaged_files_are_errors_naming_the_file(tmp_path):
    f = np.random.default_rng(13).uniform(size=(16, 16, 3)).astype(np.float32)
    rgb_exr(tmp_path / "a.exr", f)
    Image.fromarray((f * 255).astype(np.uint8)).save(tmp_path / "a.png")
    write_pfm(tmp_path / "a.pfm", f)
    for name in ["a.exr", "a.png", "a.pfm"]:
        data = (tmp_path / name).read_bytes()
        bad = tmp_path / f"bad-{name}"
        bad.write_bytes(data[: len(data) * 2 // 3])
        r = imgtool("info", bad, check=False)
        assert r.returncode == 1, name
        assert r.stderr.startswith(f"Error: {bad}"), r.stderr

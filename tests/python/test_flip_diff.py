"""`imgtool diff` (MAE, MSE, MRSE, FLIP), `makesky` and `falsecolor`,
checked with independent libraries: inputs are written with the OpenEXR
bindings and Pillow, outputs read back with OpenEXR; the expected numbers
come from numpy and from NVIDIA's own FLIP (`flip_evaluator`).

How pbrt-v4 calls FLIP (cmd/imgtool.cpp `diff`): both images are clamped
to [0, 1] and their *linear* values handed to LDR-FLIP, which decodes its
input as sRGB. So the matching `flip_evaluator` call is LDR with the
default sRGB input on the clamped linear arrays, at the default 67.02
pixels per degree.

Needs the release binary (`cargo build --release --bin imgtool`) with EXR
and PNG I/O.
"""

import os
import re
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


def imgtool(*args):
    return subprocess.run([str(IMGTOOL), *map(str, args)], capture_output=True, text=True)


def write_exr(path, rgb):
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}) as f:
        f.write(str(path))


def read_channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: v.pixels.copy() for k, v in f.channels().items()}, dict(f.header())


def read_rgb(path):
    ch, _ = read_channels(path)
    return np.stack([ch[c].astype(np.float64) for c in "RGB"], axis=-1)


REPORT = re.compile(
    r"^Images differ:\n\t(?P<img>\S+) (?P<ref>\S+)\n"
    r"\tavg = (?P<ia>\S+) / (?P<ra>\S+) \((?P<delta>.*)\), (?P<metric>\w+) = (?P<err>\S+)\n$"
)


def diff(img, ref, *flags):
    r = imgtool("diff", *flags, "--reference", ref, img)
    assert r.returncode == 1, r.stderr
    m = REPORT.match(r.stdout)
    assert m, r.stdout
    return m


def make_pair(seed, h=37, w=53):
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    ref = np.stack([0.5 + 0.45 * np.sin(xx / (5.0 + c) + c) * np.cos(yy / 7.0) for c in range(3)], -1)
    img = ref + 0.05 * rng.standard_normal(ref.shape)
    img[h // 3 : h // 2, w // 4 : w // 2] = rng.random(3)
    return img.astype(np.float32), ref.astype(np.float32)


@pytest.mark.parametrize("pixel", [np.float32, np.float16])
@pytest.mark.parametrize(
    "comp_img,comp_ref",
    [
        ("NO", "NO"),
        ("ZIPS", "ZIPS"),
        ("ZIP", "ZIP"),
        ("ZIP", "ZIPS"),
        ("NO", "ZIP"),
        ("PIZ", "ZIP"),
    ],
)
def test_diff_of_exr_files_in_every_layout_matches_numpy(tmp_path, pixel, comp_img, comp_ref):
    """Two EXR files as OpenEXR writes them, band by band in ours (no, ZIPS
    and ZIP compression, read a 16-line band at a time; 37 lines leave a
    partial last band) or whole (PIZ): the same numbers as numpy's, on the
    values the files hold."""
    img, ref = make_pair(3, h=37, w=61)
    img, ref = img.astype(pixel), ref.astype(pixel)
    for name, data, comp in (("img", img, comp_img), ("ref", ref, comp_ref)):
        header = {"compression": getattr(OpenEXR, comp + "_COMPRESSION"), "type": OpenEXR.scanlineimage}
        # Extra channel "A" sorts before B, G, R: channel selection must pick R, G, B by name.
        chans = {"RGB": np.ascontiguousarray(data), "A": np.ones(data.shape[:2], dtype=pixel)}
        with OpenEXR.File(header, chans) as f:
            f.write(str(tmp_path / f"{name}.exr"))
    a, r = img.astype(np.float64), ref.astype(np.float64)
    m = diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--metric", "MSE")
    np.testing.assert_allclose(float(m["err"]), ((a - r) ** 2).mean(axis=(0, 1)).mean(), rtol=1e-6)
    np.testing.assert_allclose(float(m["ia"]), a.mean(axis=(0, 1)).mean(), rtol=1e-6)
    m = diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--metric", "MAE", "--channels", "G")
    np.testing.assert_allclose(float(m["err"]), np.abs(a - r)[..., 1].mean(), rtol=1e-6)


@pytest.mark.parametrize(
    "metric,term",
    [
        ("MAE", lambda a, r: np.abs(a - r)),
        ("MSE", lambda a, r: (a - r) ** 2),
        ("MRSE", lambda a, r: (a - r) ** 2 / (r + 0.01) ** 2),
    ],
)
def test_diff_metrics_match_numpy(tmp_path, metric, term):
    img, ref = make_pair(1)
    write_exr(tmp_path / "img.exr", img)
    write_exr(tmp_path / "ref.exr", ref)
    m = diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--metric", metric)
    a, r = img.astype(np.float64), ref.astype(np.float64)
    assert m["metric"] == metric
    # pbrt-v4: per-channel means, then their average.
    np.testing.assert_allclose(float(m["err"]), term(a, r).mean(axis=(0, 1)).mean(), rtol=1e-6)
    np.testing.assert_allclose(float(m["ia"]), a.mean(axis=(0, 1)).mean(), rtol=1e-6)
    np.testing.assert_allclose(float(m["ra"]), r.mean(axis=(0, 1)).mean(), rtol=1e-6)
    # The error image holds the per-pixel terms.
    out = tmp_path / "err.exr"
    diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--metric", metric, "--outfile", out)
    np.testing.assert_allclose(read_rgb(out), term(a, r), rtol=1e-6, atol=1e-12)


def test_crop_matches_numpy_slices(tmp_path):
    img, ref = make_pair(2)
    write_exr(tmp_path / "img.exr", img)
    write_exr(tmp_path / "ref.exr", ref)
    # x in [5, 5 + 17), y in [3, 20).
    m = diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--crop", "5,-17,3,20", "--metric", "MAE")
    a, r = img[3:20, 5:22].astype(np.float64), ref[3:20, 5:22].astype(np.float64)
    np.testing.assert_allclose(float(m["err"]), np.abs(a - r).mean(axis=(0, 1)).mean(), rtol=1e-6)


def flip_mean(ref, img):
    import flip_evaluator as flip

    _, mean, params = flip.evaluate(
        np.clip(ref, 0, 1).astype(np.float32),
        np.clip(img, 0, 1).astype(np.float32),
        "LDR",
        applyMagma=False,
    )
    # The defaults are pbrt-v4's: 0.7 m from a 0.7 m wide 3840-pixel monitor.
    assert abs(params["ppd"] - 3840 * np.pi / 180) < 1e-3
    return mean


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_flip_mean_matches_flip_evaluator(tmp_path, seed):
    img, ref = make_pair(seed, h=61 + seed, w=97)
    # Values outside [0, 1] too: pbrt-v4 clamps both images first.
    img[0:5, 0:5] = 3.0
    img[-4:, -6:] = -0.5
    write_exr(tmp_path / "img.exr", img)
    write_exr(tmp_path / "ref.exr", ref)
    out = tmp_path / "flip.exr"
    m = diff(tmp_path / "img.exr", tmp_path / "ref.exr", "--metric", "FLIP", "--outfile", out)
    want = flip_mean(ref, img)
    assert abs(float(m["err"]) - want) < 1e-3, (m["err"], want)
    # The per-pixel map too, against flip_evaluator's.
    import flip_evaluator as flip

    emap, _, _ = flip.evaluate(np.clip(ref, 0, 1), np.clip(img, 0, 1), "LDR", applyMagma=False)
    ch, _ = read_channels(out)
    assert list(ch) == ["Error"]
    assert np.abs(ch["Error"].astype(np.float64) - emap[..., 0]).max() < 1e-3


def test_flip_of_8bit_png_inputs_uses_their_linear_values(tmp_path):
    from PIL import Image as PILImage

    rng = np.random.default_rng(7)
    h, w = 48, 64
    yy, xx = np.mgrid[0:h, 0:w]
    ref8 = np.stack([(xx * 4 + c * 40) % 256 for c in range(3)], -1).astype(np.uint8)
    img8 = np.clip(ref8.astype(int) + rng.integers(-20, 21, ref8.shape), 0, 255).astype(np.uint8)
    PILImage.fromarray(ref8).save(tmp_path / "ref.png")
    PILImage.fromarray(img8).save(tmp_path / "img.png")
    m = diff(tmp_path / "img.png", tmp_path / "ref.png", "--metric", "FLIP")

    def linear(v8):
        v = v8.astype(np.float64) / 255
        return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)

    want = flip_mean(linear(ref8), linear(img8))
    assert abs(float(m["err"]) - want) < 1e-3, (m["err"], want)


def test_identical_images_give_zero_flip(tmp_path):
    img, _ = make_pair(4)
    write_exr(tmp_path / "img.exr", img)
    r = imgtool("diff", "--metric", "FLIP", "--reference", tmp_path / "img.exr", tmp_path / "img.exr")
    assert (r.returncode, r.stdout, r.stderr) == (0, "", "")


def test_makesky_file_reads_back_with_openexr(tmp_path):
    out = tmp_path / "sky.exr"
    n = 40
    r = imgtool("makesky", "--outfile", out, "--resolution", n, "--elevation", "20", "--albedo", "0.25")
    assert r.returncode == 0, r.stderr
    ch, header = read_channels(out)
    rgb = np.stack([ch[c].astype(np.float64) for c in "RGB"], axis=-1)
    assert rgb.shape == (n, n, 3)
    # ACES2065-1 (AP0) primaries and its D60-like white.
    chrom = np.asarray(header["chromaticities"], dtype=np.float64).ravel()
    np.testing.assert_allclose(chrom, [0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.077, 0.32168, 0.33767], atol=1e-4)

    def text(v):
        v = v[0] if isinstance(v, (list, tuple)) else v
        return v.decode() if isinstance(v, bytes) else str(v)

    assert text(header["makesky.albedo"]) == "0.250000"
    assert text(header["makesky.elevation"]) == f"{np.radians(np.float32(20)):.6f}"
    assert text(header["makesky.turbidity"]) == "3.000000"
    # Pixel centres in [-1, 1]^2: the lower hemisphere |u| + |v| > 1 is black.
    c = (np.arange(n) + 0.5) / n * 2 - 1
    s = np.abs(c)[None, :] + np.abs(c)[:, None]
    assert (rgb[s > 1 + 1e-9] == 0).all()
    assert (rgb[s < 1 - 1e-9].sum(axis=-1) > 0).all()


def test_falsecolor_ramp_is_viridis(tmp_path):
    out = tmp_path / "ramp.exr"
    r = imgtool("falsecolor", "--ramp", "--outfile", out)
    assert r.returncode == 0, r.stderr
    ch, _ = read_channels(out)
    assert ch["R"].dtype == np.float16
    rgb = np.stack([ch[c].astype(np.float64) for c in "RGB"], axis=-1)
    assert rgb.shape == (300, 10, 3)

    def linear(v):
        v = np.asarray(v, dtype=np.float64)
        return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)

    # matplotlib's published viridis end points, at the top (1) and bottom (0).
    np.testing.assert_allclose(rgb[0], np.tile(linear([0.993248, 0.906157, 0.143936]), (10, 1)), rtol=1e-3)
    np.testing.assert_allclose(rgb[-1], np.tile(linear([0.267004, 0.004874, 0.329415]), (10, 1)), rtol=1e-3)
    # Luminance rises monotonically up the ramp (viridis is designed so).
    lum = rgb[:, 0] @ np.array([0.2126, 0.7152, 0.0722])
    assert (np.diff(lum[::-1]) >= 0).all()

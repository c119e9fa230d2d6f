"""PSD composites (issue 4; spec §4: pbrt-v4 reads PSD through
`stbi_load`), checked with Pillow as the independent reader.

PSD files are written here with `struct` from Adobe's description of the
format (header, colour mode data, image resources, layer and mask
information, raw or PackBits image data, with a PackBits encoder of our
own). Pillow's `PsdImagePlugin` must decode each file to the pixel arrays it
was written from, which validates the writer; then `imgtool convert` must
turn the file into a PNG with the pixels stb_image gives pbrt-v4: R,G,B (a
fourth channel, alpha, removes Photoshop's white matte and is dropped;
stb_image's formula is evaluated here in numpy float32) or one grey `Y`
channel. Pillow reads only 8-bit PSD; 16-bit files, written by the same
code with 2-byte samples, are checked against the arrays directly (stb_image
keeps the high byte). `imgtool info` of a PSD prints pbrt-v4's statistics.
"""

import struct

import numpy as np
import pytest
from PIL import Image

from test_image_formats import imgtool, info_lines, pytestmark, srgb_to_linear  # noqa: F401

RGB, GREY = 3, 1


def packbits(row: bytes) -> bytes:
    """PackBits: runs of 3 or more equal bytes as (1 - n, byte) in up to
    128s, everything else as literals of up to 128 bytes."""
    out = bytearray()
    lit = bytearray()

    def flush():
        for k in range(0, len(lit), 128):
            chunk = lit[k:k + 128]
            out.append(len(chunk) - 1)
            out.extend(chunk)
        lit.clear()

    i = 0
    while i < len(row):
        j = i
        while j < len(row) and row[j] == row[i] and j - i < 128:
            j += 1
        if j - i >= 3:
            flush()
            out.extend(struct.pack(">bB", 1 - (j - i), row[i]))
            i = j
        else:
            lit.append(row[i])
            i += 1
    flush()
    return bytes(out)


def resources() -> bytes:
    """Two image resource blocks: resolution info and one with a name and
    odd-length data (both padded to even lengths)."""
    resolution = struct.pack(">IHHIHH", 72 << 16, 1, 1, 72 << 16, 1, 1)
    r = b"8BIM" + struct.pack(">H", 1005) + b"\0\0" + struct.pack(">I", 16) + resolution
    r += b"8BIM" + struct.pack(">H", 1000) + b"\x02ab\0" + struct.pack(">I", 5) + b"\x09\x08\x07\x06\x05\0"
    return r


def layers() -> bytes:
    """Layer and mask information: a layer info block of zero layers, an
    empty global layer mask, and filler."""
    return struct.pack(">I", 4) + struct.pack(">h", 0) + b"\0\0" + struct.pack(">I", 0) + b"\x55" * 8


def write_psd(path, planes, mode=RGB, rle=False, depth=8):
    """`planes` is (channels, height, width) of uint8 or uint16 samples."""
    planes = np.asarray(planes)
    c, h, w = planes.shape
    out = b"8BPS" + struct.pack(">H6xHIIHH", 1, c, h, w, depth, mode)
    for body in (b"\1" * 12, resources(), layers()):
        out += struct.pack(">I", len(body)) + body
    out += struct.pack(">H", 1 if rle else 0)
    dtype = ">u2" if depth == 16 else "u1"
    rows = [planes[k, y].astype(dtype).tobytes() for k in range(c) for y in range(h)]
    if rle:
        packed = [packbits(r) for r in rows]
        out += b"".join(struct.pack(">H", len(p)) for p in packed) + b"".join(packed)
    else:
        out += b"".join(rows)
    path.write_bytes(out)


def smooth_noisy(rng, shape, hi=256):
    """Random samples with flat stretches, so PackBits writes runs too."""
    a = rng.integers(0, hi, size=shape)
    a[..., ::3, 4:40] = hi // 3
    return a


def unmatte(rgb, alpha):
    """stb_image's removal of the white matte, in float32, truncated; a
    negative result (undefined in C) is 0 in our reader."""
    rgb = rgb.astype(np.float32)
    a = alpha.astype(np.float32)[..., None] / np.float32(255)
    with np.errstate(all="ignore"):
        ra = np.float32(1) / a
        inv = np.float32(255) * (np.float32(1) - ra)
        v = rgb * ra + inv
    keep = (alpha == 0) | (alpha == 255)
    out = np.clip(np.trunc(np.where(keep[..., None], rgb, v)), 0, 255)
    return out.astype(np.uint8)


def convert(tmp_path, src):
    out = tmp_path / "out.png"
    imgtool("convert", "--outfile", out, src)
    return np.asarray(Image.open(out))


@pytest.mark.parametrize("rle", [False, True])
def test_rgb_and_rgba_match_pillow(tmp_path, rle):
    rng = np.random.default_rng(7 + rle)
    for c in (3, 4):
        planes = smooth_noisy(rng, (c, 9, 150)).astype(np.uint8)
        if c == 4:
            planes[3, :, ::7] = 0
            planes[3, :, 1::7] = 255
        src = tmp_path / f"in{c}.psd"
        write_psd(src, planes, rle=rle)
        pil = Image.open(src)
        assert pil.mode == ("RGBA" if c == 4 else "RGB")
        ref = np.asarray(pil)
        np.testing.assert_array_equal(ref, np.moveaxis(planes, 0, -1))
        want = ref if c == 3 else unmatte(ref[..., :3], ref[..., 3])
        got = convert(tmp_path, src)
        assert got.shape == (9, 150, 3)
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("rle", [False, True])
def test_grayscale_matches_pillow(tmp_path, rle):
    rng = np.random.default_rng(3)
    planes = smooth_noisy(rng, (1, 6, 140)).astype(np.uint8)
    src = tmp_path / "g.psd"
    write_psd(src, planes, mode=GREY, rle=rle)
    pil = Image.open(src)
    assert pil.mode == "L"
    np.testing.assert_array_equal(np.asarray(pil), planes[0])
    got = convert(tmp_path, src)
    np.testing.assert_array_equal(got, planes[0])


@pytest.mark.parametrize("rle", [False, True])
def test_16bit_keeps_the_high_byte(tmp_path, rle):
    rng = np.random.default_rng(11)
    planes = smooth_noisy(rng, (3, 5, 60), hi=65536).astype(np.uint16)
    src = tmp_path / "w.psd"
    write_psd(src, planes, rle=rle, depth=16)
    got = convert(tmp_path, src)
    np.testing.assert_array_equal(got, np.moveaxis(planes >> 8, 0, -1).astype(np.uint8))


def test_info_of_a_psd(tmp_path):
    rng = np.random.default_rng(5)
    planes = smooth_noisy(rng, (3, 4, 6)).astype(np.uint8)
    src = tmp_path / "i.psd"
    write_psd(src, planes, rle=True)
    np.testing.assert_array_equal(np.asarray(Image.open(src)), np.moveaxis(planes, 0, -1))
    r = imgtool("info", src)
    lin = srgb_to_linear(planes / 255.0).astype(np.float32)
    # stb_image files carry no metadata: colour space unspecified.
    want = info_lines(str(src), [(ch, lin[i]) for i, ch in enumerate("RGB")], (6, 4), "U256", " (unspecified)")
    assert r.stdout.splitlines() == want


def test_corrupt_psd_is_an_error_naming_the_file(tmp_path):
    planes = np.zeros((3, 4, 5), dtype=np.uint8)
    src = tmp_path / "t.psd"
    write_psd(src, planes)
    src.write_bytes(src.read_bytes()[:-7])
    r = imgtool("info", src, check=False)
    assert r.returncode == 1
    assert str(src) in r.stderr and "truncated PSD file" in r.stderr, r.stderr

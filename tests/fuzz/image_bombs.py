#!/usr/bin/env python3
"""Writes the image bombs the limits on untrusted images are measured with (docs/operations.md,
"Limits on untrusted images"): small files whose headers declare far more pixels than they hold.
  tests/fuzz/image_bombs.py OUT_DIR
    grey_20000.png     20000 x 20000 8-bit grey zeros, deflate 9 (~389 KB)
    rgb16_12000.png    12000 x 12000 16-bit RGB zeros, deflate 9
    deflate_20000.tif  20000 x 20000 8-bit grey zeros, one Adobe-deflate strip (~426 KB)
    bits146.tif        164 bytes declaring 30000 x 30000 RGB of 146 bits per sample
"""
import pathlib
import struct
import sys
import zlib


def zeros_deflated(total, level=9, step=1 << 24):
    """A zlib stream of `total` zero bytes, compressed piece by piece (never held whole)."""
    z, out, block = zlib.compressobj(level), [], bytes(step)
    while total > 0:
        out.append(z.compress(block[:min(step, total)]))
        total -= step
    out.append(z.flush())
    return b"".join(out)


def png(width, height, depth, colour, channels):
    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body))
    row = 1 + width * channels * depth // 8  # filter byte 0, then zeros
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
            chunk(b"IDAT", zeros_deflated(row * height)) + chunk(b"IEND", b""))


def tiff(width, height, spp, bits, compression, strip):
    """Little-endian TIFF 6.0, one IFD, one strip; BitsPerSample as `spp` SHORTs."""
    entries = [(256, 4, 1, width), (257, 4, 1, height), (258, 3, spp, None),
               (259, 3, 1, compression), (262, 3, 1, 2 if spp == 3 else 1), (273, 4, 1, None),
               (274, 3, 1, 1), (277, 3, 1, spp), (278, 4, 1, height), (279, 4, 1, len(strip)),
               (284, 3, 1, 1), (339, 3, 1, 1)]
    ifd_size = 2 + 12 * len(entries) + 4
    bits_at = 8 + ifd_size
    strip_at = bits_at + (2 * spp if spp > 2 else 0)
    out = b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        if tag == 258:
            value = bits_at if spp > 2 else bits | (bits << 16 if spp == 2 else 0)
        if tag == 273:
            value = strip_at
        fmt = "<HHIHH" if kind == 3 and tag != 258 or (tag == 258 and spp <= 2) else "<HHII"
        out += struct.pack(fmt, tag, kind, count, value, 0) if fmt == "<HHIHH" else \
            struct.pack(fmt, tag, kind, count, value)
    out += struct.pack("<I", 0)
    if spp > 2:
        out += struct.pack("<" + "H" * spp, *([bits] * spp))
    return out + strip


def main():
    out = pathlib.Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    (out / "bits146.tif").write_bytes(tiff(30000, 30000, 3, 146, 1, b""))
    (out / "grey_20000.png").write_bytes(png(20000, 20000, 8, 0, 1))
    (out / "rgb16_12000.png").write_bytes(png(12000, 12000, 16, 2, 3))
    (out / "deflate_20000.tif").write_bytes(
        tiff(20000, 20000, 1, 8, 8, zeros_deflated(20000 * 20000)))
    for f in sorted(out.iterdir()):
        print(f.name, f.stat().st_size)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Depth for display: a one-channel PFM from `volrender render --depth d.pfm` (the same values as
an EXR's Z channel) into an 8-bit grey PNG, the nearest finite depth white, the farthest dark
grey, no depth (+inf) black. Standard library only.
    scripts/depth_preview.py DEPTH.pfm OUT.png"""
import math
import struct
import sys
import zlib


def read_pfm_gray(path):
    with open(path, "rb") as f:
        data = f.read()
    header = data.split(b"\n", 3)
    if header[0] != b"Pf":
        sys.exit(f"depth_preview: {path}: not a one-channel PFM")
    width, height = map(int, header[1].split())
    scale = float(header[2])
    fmt = ("<" if scale < 0 else ">") + "f" * (width * height)
    values = struct.unpack(fmt, header[3][: 4 * width * height])
    rows = [values[y * width:(y + 1) * width] for y in range(height)]
    return width, height, rows[::-1]  # PFM rows run bottom to top


def write_png_gray(path, width, height, rows):
    raw = b"".join(b"\0" + bytes(r) for r in rows)
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    width, height, rows = read_pfm_gray(sys.argv[1])
    finite = [v for r in rows for v in r if math.isfinite(v)]
    near, far = (min(finite), max(finite)) if finite else (0.0, 1.0)
    span = far - near or 1.0
    grey = [[0 if not math.isfinite(v) else round(255 - 191 * (v - near) / span) for v in r] for r in rows]
    write_png_gray(sys.argv[2], width, height, grey)
    print(f"depth_preview: {len(finite)} of {width * height} pixels with depth, {near:.4g} .. {far:.4g} world units")


main()

#!/usr/bin/env python3
"""Writes the small hand-made seed inputs in tests/fuzz/seeds/<target>/ (committed; rerun after
changing this file). Larger seeds from data/ are added by scripts/fuzz.sh at run time.
Layout of an input: see tests/fuzz/fuzz_volume.h (HEADER [marker PAYLOAD], raw: 4-byte prefix)."""
import gzip, os, struct, zlib

MARK = b"\n#-fuzz-data-#\n"
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "seeds")


def put(target, name, data):
    d = os.path.join(here, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


vals = [float(i % 7) * 0.25 for i in range(4 * 3 * 2)]  # 4x3x2 voxels
u8 = bytes(int(v * 40) for v in vals)
f32le = struct.pack("<%df" % len(vals), *vals)
f32be = struct.pack(">%df" % len(vals), *vals)
u16be = struct.pack(">%dH" % len(vals), *[int(v * 1000) for v in vals])

# .bin: int32 nx,ny,nz; float32 Lx,Ly,Lz; float32 densities
put("bin", "small.bin", struct.pack("<3i3f", 4, 3, 2, 1.0, 0.5, 0.25) + f32le)
put("bin", "two.bin", struct.pack("<3i3f", 2, 1, 1, 1.0, 1.0, 1.0) + struct.pack("<2f", 0.0, 1.0))

# raw: prefix byte0 = dtype | endian<<3 | header<<4 | spacing<<6; nx; ny; nz (0 = fill)
put("raw", "u8.raw", bytes([0, 4, 3, 2]) + u8)
put("raw", "u16be_spacing.raw", bytes([2 | 8 | (1 << 6), 4, 3, 0]) + u16be)
put("raw", "f32_header.raw", bytes([6 | (1 << 4), 4, 3, 2]) + b"H" + f32le)

# NRRD, attached data
nrrd = b"NRRD0004\ntype: %s\ndimension: 3\nsizes: 4 3 2\nspacings: 1 1 2\nencoding: %s\n%s\n"
put("nrrd", "ascii.nrrd", nrrd % (b"uchar", b"ascii", b"") + b" ".join(b"%d" % b for b in u8) + b"\n")
put("nrrd", "float_be.nrrd", nrrd % (b"float", b"raw", b"endian: big\n") + f32be)
put("nrrd", "gzip.nrrd", nrrd % (b"float", b"gzip", b"endian: little\n") + gzip.compress(f32le))
put("nrrd", "space.nrrd",
    b"NRRD0005\n# comment\ntype: unsigned short\ndimension: 3\nspace: left-posterior-superior\n"
    b"sizes: 4 3 2\nspace directions: (1,0,0) (0,1.5,0) (0,0,2)\nspace origin: (10,20,30)\n"
    b"endian: big\nencoding: raw\n\n" + u16be)
# NRRD, detached: the harness writes the payload after the marker to data.raw
put("nhdr", "raw.nhdr", nrrd % (b"float", b"raw", b"endian: little\ndata file: data.raw\n") + MARK + f32le)
put("nhdr", "gzip.nhdr", nrrd % (b"uint8", b"gzip", b"data file: data.raw\n") + MARK + gzip.compress(u8))
put("nhdr", "skip.nhdr", nrrd % (b"uint8", b"raw", b"byte skip: 3\ndata file: data.raw\n") + MARK + b"abc" + u8)

# MetaImage
mhd = (b"ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSpacing = 1 1 2\nOffset = 0 0 0\n"
       b"ElementType = %s\nBinaryDataByteOrderMSB = %s\n%sElementDataFile = %s\n")
put("mhd", "uchar.mhd", mhd % (b"MET_UCHAR", b"False", b"", b"data.raw") + MARK + u8)
put("mhd", "float.mhd", mhd % (b"MET_FLOAT", b"False", b"HeaderSize = 0\n", b"data.raw") + MARK + f32le)
put("mha", "local.mha", mhd % (b"MET_USHORT", b"True", b"", b"LOCAL") + u16be)
z = zlib.compress(f32le)
put("mha", "compressed.mha",
    mhd % (b"MET_FLOAT", b"False", b"CompressedData = True\nCompressedDataSize = %d\n" % len(z), b"LOCAL") + z)

# VTK legacy STRUCTURED_POINTS
vtk = (b"# vtk DataFile Version 3.0\nseed\n%s\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 2\n"
       b"SPACING 1 1 2\nORIGIN 0 0 0\nPOINT_DATA 24\nSCALARS density %s 1\nLOOKUP_TABLE default\n")
put("vtk", "ascii.vtk", vtk % (b"ASCII", b"unsigned_char") + b" ".join(b"%d" % b for b in u8) + b"\n")
put("vtk", "binary.vtk", vtk % (b"BINARY", b"float") + f32be + b"\n")

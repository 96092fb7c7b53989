#!/usr/bin/env python3
# Writes the malformed-input corpus used by tests/test_formats_malformed.cpp: one tiny file per
# case (text headers where the format allows) and cases.tsv, one line per case:
#   class <TAB> file <TAB> extra command-line arguments <TAB> text the error line must contain
# Run it from anywhere; it rewrites the files next to itself. Helper data files end in ".part".
import gzip
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
cases = []


def write(name, data):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def case(cls, name, data, expect, args=""):
    if data is not None:
        write(name, data)
    cases.append((cls, name, args, expect))


def nrrd(fields, data=b""):
    return ("NRRD0004\n" + "".join(f"{k}: {v}\n" for k, v in fields) + "\n").encode() + data


def u8_nrrd(extra=(), sizes="2 2 2", data=bytes(range(8)), encoding="raw", typ="uint8"):
    return nrrd([("type", typ), ("dimension", "3"), ("sizes", sizes), ("encoding", encoding), *extra], data)


def float_nrrd(values, extra=()):
    return nrrd([("type", "float"), ("dimension", "3"), ("sizes", "2 2 2"), ("endian", "little"),
                 ("encoding", "raw"), *extra], struct.pack("<8f", *values))


def mhd(lines):
    return "".join(f"{k} = {v}\n" for k, v in lines)


def u8_mha(extra=(), dims="2 2 2", data=bytes(range(8)), etype="MET_UCHAR"):
    return mhd([("ObjectType", "Image"), ("NDims", "3"), ("DimSize", dims), ("ElementType", etype), *extra,
                ("ElementDataFile", "LOCAL")]).encode() + data


def vtk(body, mode="ASCII", dims="2 2 2"):
    head = f"# vtk DataFile Version 3.0\ncorpus\n{mode}\nDATASET STRUCTURED_POINTS\nDIMENSIONS {dims}\n"
    return head.encode() + (body.encode() if isinstance(body, str) else body)


def binfile(nx, ny, nz, values, L=(1.0, 1.0, 1.0)):
    return struct.pack("<3i3f", nx, ny, nz, *L) + struct.pack(f"<{len(values)}f", *values)


# Truncated or oversized payload: the data section is shorter or longer than the header says.
P = "payload"
case(P, "trunc_header.bin", b"\x02\x00\x00\x00\x02\x00", "truncated .bin header")
case(P, "trunc.bin", binfile(2, 2, 2, [0.5] * 7), "(truncated)")
case(P, "over.bin", binfile(2, 2, 2, [0.5] * 9), "(oversized)")
case(P, "trunc.nrrd", u8_nrrd(data=bytes(5)), "(truncated)")
case(P, "over.nrrd", u8_nrrd(data=bytes(12)), "(oversized)")
case(P, "trunc_ascii.nrrd", u8_nrrd(encoding="ascii", data=b"1 2 3 4 5 6 7\n"), "(truncated)")
case(P, "over_ascii.nrrd", u8_nrrd(encoding="ascii", data=b"1 2 3 4 5 6 7 8 9\n"), "(oversized)")
case(P, "byte_skip.nrrd", u8_nrrd(extra=[("byte skip", "100")]), "truncated")
case(P, "gzip_short.nrrd", u8_nrrd(encoding="gzip", data=gzip.compress(bytes(5), mtime=0)), "truncated")
case(P, "gzip_long.nrrd", u8_nrrd(encoding="gzip", data=gzip.compress(bytes(12), mtime=0)), "(oversized)")
case(P, "trunc.mha", u8_mha(data=bytes(5)), "(truncated)")
case(P, "over.mha", u8_mha(data=bytes(9)), "(oversized)")
case(P, "trunc.vtk", vtk("POINT_DATA 8\nSCALARS s unsigned_char\nLOOKUP_TABLE default\n".encode() + bytes(3), "BINARY"),
     "(truncated)")
case(P, "trunc_ascii.vtk", vtk("POINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5\n"), "(truncated)")
case(P, "trunc_array.vtk", vtk("POINT_DATA 8\nVECTORS v float\n1 2 3\n"), "truncated")
# Headers that claim 10^9 voxels over a few bytes: refused before the 1 GB is allocated.
case(P, "claims_1e9.nrrd", u8_nrrd(sizes="1000 1000 1000"), "(truncated)")
case(P, "claims_1e9_gzip.nrrd", u8_nrrd(sizes="1000 1000 1000", encoding="gzip", data=gzip.compress(bytes(64), mtime=0)),
     "truncated compressed data")
case(P, "claims_1e9_ascii.nrrd", u8_nrrd(sizes="1000 1000 1000", encoding="ascii", data=b"1 2 3\n"), "(truncated)")
write("short16.raw", bytes(10))
case(P, "short16.raw", None, "(truncated)", "--dims 2,2,2 --dtype uint16")
case(P, "short16.raw", None, "(oversized)", "--dims 2,2,1 --dtype uint16")

# Header/payload size mismatch: the header's own counts disagree.
M = "mismatch"
case(M, "point_data.vtk", vtk("POINT_DATA 7\nSCALARS s unsigned_char\nLOOKUP_TABLE default\n1 2 3 4 5 6 7\n"),
     "does not match DIMENSIONS")
case(M, "list_count.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: LIST\nonly_one.part\n",
     "names 1 files, the sizes need 2")
case(M, "pattern_count.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
     "data file: slice%d.part 0 5 1\n", "gives 6 files, the sizes need 2")
case(M, "pattern_count.mhd", mhd([("NDims", "3"), ("DimSize", "2 2 3"), ("ElementType", "MET_UCHAR"),
                                  ("ElementDataFile", "slice%02d.part 1 2 1")]), "gives 2 files, the sizes need 3")

# Missing or unreadable detached data file.
D = "datafile"
case(D, "missing.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: not_there.raw\n",
     "cannot open: no such file")
case(D, "missing.mhd", mhd([("NDims", "3"), ("DimSize", "2 2 2"), ("ElementType", "MET_UCHAR"),
                            ("ElementDataFile", "not_there.raw")]), "cannot open: no such file")
case(D, "directory.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: .\n",
     "it is a directory")
write("pattern_missing_0.part", bytes(4))
case(D, "pattern_missing.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
     "data file: pattern_missing_%d.part 0 1 1\n", "pattern_missing_1.part': cannot open")

# Zero, negative or absurd dims.
Z = "dims"
case(Z, "zero.nrrd", u8_nrrd(sizes="0 2 2"), "must all be positive")
case(Z, "negative.mhd", u8_mha(dims="2 -2 2"), "must all be positive")
case(Z, "zero.bin", binfile(0, 2, 2, []), "must all be positive")
case(Z, "absurd.vtk", vtk("", dims="100000 1 1"), "exceeds the limit of 65536")
case(Z, "not_integer.nrrd", u8_nrrd(sizes="2 2 two"), "'two' is not an integer")
case(Z, "two_sizes.nrrd", u8_nrrd(sizes="2 2"), "expected 3 integers")
case(Z, "huge_int.nrrd", u8_nrrd(sizes="99999999999999999999 1 1"), "out of range")
case(Z, "dimension4.nrrd", nrrd([("type", "uint8"), ("dimension", "4"), ("sizes", "1 2 2 2"), ("encoding", "raw")],
                                 bytes(8)), "only 3D volumes")
case(Z, "ndims2.mhd", mhd([("NDims", "2"), ("DimSize", "2 2"), ("ElementType", "MET_UCHAR"),
                           ("ElementDataFile", "LOCAL")]), "only 3D volumes")

# A voxel count beyond the memory limit (or whose product would overflow): refused before allocating.
V = "voxels"
case(V, "overflow.nrrd", u8_nrrd(sizes="65536 65536 65536", data=bytes(8)), "exceeds the limit")
case(V, "huge.mhd", u8_mha(dims="60000 60000 60000"), "(--max-voxels)")
case(V, "huge.vtk", vtk("POINT_DATA 8\n", dims="4096 4096 4096"), "(--max-voxels)")
case(V, "huge.bin", binfile(2048, 2048, 2048, []), "(--max-voxels)")
case(V, "limit.nrrd", u8_nrrd(sizes="4 4 4", data=bytes(64)), "exceeds the limit of 10 (--max-voxels)", "--max-voxels 10")

# Unknown or unsupported element type.
T = "type"
case(T, "int64.nrrd", u8_nrrd(typ="int64"), "unsupported type 'int64'")
case(T, "block.nrrd", u8_nrrd(typ="block"), "unsupported type 'block'")
case(T, "met_long.mha", u8_mha(etype="MET_LONG"), "unsupported ElementType 'MET_LONG'")
case(T, "channels.mha", u8_mha(extra=[("ElementNumberOfChannels", "3")]), "only scalar volumes")
case(T, "bit.vtk", vtk("POINT_DATA 8\nSCALARS s bit\nLOOKUP_TABLE default\n0 1 0 1 0 1 0 1\n"), "unknown data type 'bit'")
case(T, "long.vtk", vtk("POINT_DATA 8\nSCALARS s long\nLOOKUP_TABLE default\n0 1 0 1 0 1 0 1\n"), "64-bit integers")
case(T, "components.vtk", vtk("POINT_DATA 8\nSCALARS s float 3\nLOOKUP_TABLE default\n" + "0 " * 24 + "\n"),
     "only 1 is supported")

# Unknown or unsupported encoding.
E = "encoding"
case(E, "bzip2.nrrd", u8_nrrd(encoding="bzip2"), "unsupported encoding 'bzip2'")
case(E, "hex.nrrd", u8_nrrd(encoding="hex", data=b"0001020304050607\n"), "unsupported encoding 'hex'")
case(E, "mode.vtk", "# vtk DataFile Version 3.0\ncorpus\nBINARY64\nDATASET STRUCTURED_POINTS\n", "must be ASCII or BINARY")
case(E, "compressed.mha", u8_mha(extra=[("CompressedData", "Maybe")]), "must be True or False")
case(E, "gzip_skip.nrrd", u8_nrrd(encoding="gzip", extra=[("byte skip", "-1")], data=gzip.compress(bytes(8), mtime=0)),
     "needs raw encoding")

# Corrupt gzip or zlib stream.
G = "gzip"
good = gzip.compress(bytes(range(8)) * 4, mtime=0)
case(G, "garbage.nrrd", u8_nrrd(encoding="gzip", data=b"this is not gzip data"), "corrupt gzip/zlib data")
case(G, "bad_crc.nrrd", u8_nrrd(sizes="4 4 2", encoding="gzip", data=good[:-8] + bytes([good[-8] ^ 0xFF]) + good[-7:]),
     "corrupt gzip/zlib data (incorrect data check)")
case(G, "cut.nrrd", u8_nrrd(sizes="4 4 2", encoding="gzip", data=good[: len(good) // 2]), "truncated compressed data")
case(G, "garbage.mha", u8_mha(extra=[("CompressedData", "True")], data=b"\x78\x9c not zlib"), "corrupt gzip/zlib data")

# Non-positive or non-finite spacing (and non-finite origin).
S = "spacing"
case(S, "zero_spacing.nrrd", u8_nrrd(extra=[("spacings", "1 0 1")]), "every spacing must be positive")
case(S, "nan_spacing.nrrd", u8_nrrd(extra=[("spacings", "nan 1 1")]), "every spacing must be positive")
case(S, "zero_direction.nrrd", u8_nrrd(extra=[("space dimension", "3"), ("space directions", "(0,0,0) (0,1,0) (0,0,1)")]),
     "every spacing must be positive")
case(S, "negative_spacing.mha", u8_mha(extra=[("ElementSpacing", "1 -1 1")]), "every spacing must be positive")
case(S, "zero_spacing.vtk", vtk("SPACING 0 1 1\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n"),
     "every spacing must be positive")
case(S, "inf_origin.nrrd", u8_nrrd(extra=[("space dimension", "3"), ("space origin", "(inf,0,0)")]), "is not finite")

# NaN or Inf values (rejected with their count unless --nan-as V).
N = "nonfinite"
nan, inf = float("nan"), float("inf")
case(N, "nan.nrrd", float_nrrd([0, 1, nan, 3, 4, nan, 6, 7]), "2 NaN or Inf values")
case(N, "nan.bin", binfile(2, 2, 2, [0, inf, 0, 0, 0, 0, 0, 0]), "1 NaN or Inf values")
case(N, "inf.vtk", vtk("POINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 inf 4 5 6 -inf 8\n"), "2 NaN or Inf values")
case(N, "overflow.vtk", vtk("POINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 1e39\n"), "1 NaN or Inf values")
case(N, "nan.mha", u8_mha(etype="MET_DOUBLE", data=struct.pack("<8d", 0, 1, 2, nan, 4, 5, 6, 7)), "1 NaN or Inf values")

# Headers that are not the format they claim, or break its syntax.
H = "header"
case(H, "magic.nrrd", "NRRD9\ntype: uint8\n\n", "not a NRRD file")
case(H, "magic.vtk", "# vtk something else\n", "not a VTK legacy file")
case(H, "junk.xyz", "hello, this is no volume\n", "unknown volume format '.xyz'")
case(H, "no_equals.mhd", "NDims 3\n", "not a MetaImage header")
case(H, "duplicate.nrrd", u8_nrrd(extra=[("sizes", "2 2 2")]), "appears twice")
case(H, "no_type.nrrd", nrrd([("dimension", "3"), ("sizes", "2 2 2"), ("encoding", "raw")], bytes(8)),
     "missing required field 'type'")
case(H, "no_data.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n", "no data")
case(H, "bad_line.nrrd", "NRRD0004\ntype: uint8\nsizes 2 2 2\n\n", "expected 'field: value'")
case(H, "endian.nrrd", u8_nrrd(typ="uint16", extra=[("endian", "middle")], data=bytes(16)), "must be little or big")
case(H, "no_endian.nrrd", u8_nrrd(typ="uint16", data=bytes(16)), "missing field 'endian'")
case(H, "pattern_format.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
     "data file: slice%s.part 0 1 1\n", "one %d conversion")
case(H, "pattern_step.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
     "data file: slice%d.part 0 1 0\n", "step must not be 0")
case(H, "dataset.vtk", "# vtk DataFile Version 3.0\ncorpus\nASCII\nDATASET STRUCTURED_GRID\n", "only STRUCTURED_POINTS")
case(H, "keyword.vtk", vtk("POINT_DATA 8\nBANANAS 3\n"), "unexpected keyword 'BANANAS'")
case(H, "no_scalars.vtk", vtk("POINT_DATA 8\n"), "no POINT_DATA SCALARS array")
case(H, "object.mha", mhd([("ObjectType", "Mesh"), ("NDims", "3")]), "is not an Image")
case(H, "no_header.bin.dat", struct.pack("<3i3f", 2, 2, 2, 1, 1, 1) + bytes(5), "unknown volume format '.dat'")
case(H, "no_dims.raw", bytes(8), "give --dims X,Y,Z and --dtype TYPE")

with open(os.path.join(HERE, "cases.tsv"), "w") as f:
    f.write("# class\tfile\targs\texpected (generated by make_corpus.py)\n")
    for c in cases:
        f.write("\t".join(c) + "\n")
print(f"{len(cases)} cases, {len(set(c[1] for c in cases))} files")

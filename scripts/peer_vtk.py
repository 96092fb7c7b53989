#!/usr/bin/env python3
"""Peer benchmark: render a volrender scene with VTK's vtkFixedPointVolumeRayCastMapper (CPU).

Run with the system Python and Debian's python3-vtk9 under a virtual X server:

    xvfb-run -a /usr/bin/python3 scripts/peer_vtk.py --scene data/scenes/vtk_peer.json \\
        --volume plume256.nrrd --out vtk.png --json vtk.json

The scene is described in volrender's terms (docs/peer-vtk.md): a volrender scene file
(`--scene`, keys = volrender's long flag names) and/or the flags below, which override it.
It renders one pipeline-building frame, WARMUP untimed frames and RUNS timed frames
(`renWin.Render()` timed with time.perf_counter()), prints the median and minimum frame
time, writes the last frame as PNG and every setting and timing as JSON.

`--write-plume N OUT.nrrd` instead writes volrender's procedural smoke plume (`--procedural
plume:N`, dims N/2 x N x N/2) as a float NRRD, for a `volrender convert` that cannot write
procedural volumes; it needs only numpy, not VTK.

VTK is a benchmark-only dependency of volrender: nothing in the build or the tests uses it.
"""
import argparse
import gzip
import json
import math
import os
import platform
import statistics
import sys
import time

import numpy as np

# volrender's defaults for the keys this script maps (host/app/render_options.cpp, settings.h).
DEFAULTS = {
    "dt": 0.005,
    "opacity-unit-distance": 0.005,
    "azimuth": 0.0,
    "elevation": 0.0,
    "distance": None,  # fitted: the box's bounding sphere fills the narrower field of view
    "fov": 45.0,
    "projection": "perspective",
    "ortho-height": None,
    "ambient": 0.05,
    "diffuse": 0.7,
    "specular": 0.2,
    "specular-power": 10,
    "width": 512,
    "height": 512,
    "interp": "trilinear",
    "background": [0.0, 0.0, 0.0],
    "world": "normalized",
    "endian": "little",
    "header-bytes": 0,
}

# Scene keys that describe the run, the output or volrender internals: not part of the picture
# VTK is asked for, never reported.
RUN_KEYS = {"out", "backend", "platform", "device", "seed", "max-voxels", "gamma", "alpha", "lut-size",
            "frame", "nan-as", "orbit", "composite", "runs", "warmup", "json", "no-reference", "classifier"}
# Keys of volrender's report classifier / shadows: irrelevant to a TF render unless switched on.
IGNORED_KEYS = {"gain", "gradient-boost", "shininess", "kappa", "shadow-dt", "iso", "early-termination",
                "light", "light-offset", "light-color", "camera-pos", "look-at", "up", "report-camera"}


# --------------------------------------------------------------------------------------------
# volrender's procedural plume (host/volume/procedural.cpp), vectorised with numpy. The same
# double-precision arithmetic in the same order, so the densities equal volrender's
# `--procedural plume:N` (checked with `volrender render ... --out x.pfm` and `volrender diff`).

M32 = 0xFFFFFFFF


def _u32(a):
    return (np.asarray(a, dtype=np.int64) & M32).astype(np.uint32)


def _hash3(x, y, z, seed):
    h = np.uint32((seed * 0x9E3779B9) & M32)
    with np.errstate(over="ignore"):
        h = h ^ (_u32(x) * np.uint32(0x85EBCA6B))
        h = (h ^ (h >> np.uint32(15))) * np.uint32(0x2C1B3C6D)
        h = h ^ (_u32(y) * np.uint32(0xC2B2AE35))
        h = (h ^ (h >> np.uint32(13))) * np.uint32(0x297A2D39)
        h = h ^ (_u32(z) * np.uint32(0x27D4EB2F))
        h = (h ^ (h >> np.uint32(16))) * np.uint32(0x85EBCA6B)
    return h ^ (h >> np.uint32(16))


def _lattice(x, y, z, seed):
    return (_hash3(x, y, z, seed) >> np.uint32(8)).astype(np.float64) * (1.0 / 16777216.0)


def _smooth(t):
    return t * t * t * (t * (t * 6 - 15) + 10)


def _value_noise(px, py, pz, seed):
    fx, fy, fz = np.floor(px), np.floor(py), np.floor(pz)
    ix, iy, iz = fx.astype(np.int64), fy.astype(np.int64), fz.astype(np.int64)
    u, v, w = _smooth(px - fx), _smooth(py - fy), _smooth(pz - fz)

    def lerp(a, b, s):
        return a + (b - a) * s

    c = {(dz, dy, dx): _lattice(ix + dx, iy + dy, iz + dz, seed) for dz in (0, 1) for dy in (0, 1) for dx in (0, 1)}
    x00 = lerp(c[0, 0, 0], c[0, 0, 1], u)
    x10 = lerp(c[0, 1, 0], c[0, 1, 1], u)
    x01 = lerp(c[1, 0, 0], c[1, 0, 1], u)
    x11 = lerp(c[1, 1, 0], c[1, 1, 1], u)
    return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)


def _fbm(px, py, pz, seed, octaves):
    total, amp, norm = 0.0, 0.5, 0.0
    for o in range(octaves):
        total = total + amp * (_value_noise(px, py, pz, (seed + o * 1013) & M32) - 0.5)
        norm += amp
        px, py, pz = px * 2.03 + 17.1, py * 2.03 + 5.3, pz * 2.03 + 11.7
        amp *= 0.5
    return total / norm


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _plume_density(px, py, pz, width, seed):
    h = py
    drift = 0.35 * width * h
    zero = np.zeros_like(h)
    ax = 0.5 * width + drift * _fbm(zero, h * 2.2, zero + 0.5, seed + 7, 3)
    az = 0.5 * width + drift * _fbm(zero + 3.7, h * 2.2, zero + 1.5, seed + 11, 3)
    warp = 0.05 + 0.5 * h
    qx, qy, qz = px * 6.0, py * 6.0 + (-1.5 * h), pz * 6.0
    ox = _fbm(qx, qy, qz, seed + 101, 4)
    oz = _fbm(qx + 5.2, qy + 1.3, qz + 2.8, seed + 202, 4)
    x = px + warp * 0.18 * ox
    z = pz + warp * 0.18 * oz
    radius = 0.025 + 0.2 * np.power(h, 0.85) * width * 2.0 * 0.5
    d = np.sqrt((x - ax) * (x - ax) + (z - az) * (z - az)) / radius
    core = np.exp(-1.6 * d * d)
    thinning = np.power(0.025 / radius, 0.9)
    detail = _fbm(px * 14.0, py * 14.0 + (-3.0 * h), pz * 14.0, seed + 303, 4)
    turbulence = np.clip(1.0 + (0.4 + 1.6 * h) * 2.0 * detail, 0.0, 2.0)
    fade = _smoothstep(0.0, 0.03, h) * (1.0 - _smoothstep(0.8, 0.99, h))
    edge = np.minimum(np.minimum(px, width - px), np.minimum(pz, width - pz))
    wall = _smoothstep(0.0, 0.06, edge)
    rho = 1.6 * core * thinning * turbulence * fade * wall - 0.02
    return np.clip(rho, 0.0, 1.0).astype(np.float32)


def make_plume(n, seed=1):
    """Returns (densities as float32 [z][y][x], dims (nx, ny, nz), spacing h)."""
    nx, ny, nz = n // 2, n, n // 2
    h = 1.0 / (n - 1)
    width = (n // 2 - 1) * h
    out = np.empty((nz, ny, nx), dtype=np.float32)
    j, i = np.meshgrid(np.arange(ny, dtype=np.float64), np.arange(nx, dtype=np.float64), indexing="ij")
    for k in range(nz):  # one slice at a time keeps the temporaries small
        out[k] = _plume_density(i * h, j * h, np.full_like(i, k * h), width, seed)
    return out, (nx, ny, nz), h


def write_nrrd(path, data, spacing, origin=(0.0, 0.0, 0.0), comment=""):
    """A float32 little-endian raw NRRD in the layout `volrender convert` writes."""
    nz, ny, nx = data.shape
    header = "NRRD0004\n"
    if comment:
        header += "# " + comment + "\n"
    header += "type: float\ndimension: 3\nspace dimension: 3\n"
    header += "sizes: %d %d %d\n" % (nx, ny, nz)
    header += "space directions: (%.17g,0,0) (0,%.17g,0) (0,0,%.17g)\n" % tuple(spacing)
    header += "space origin: (%.17g,%.17g,%.17g)\n" % tuple(origin)
    header += "endian: little\nencoding: raw\n\n"
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(data, dtype="<f4").tobytes())
    os.replace(tmp, path)


# --------------------------------------------------------------------------------------------
# Volume input. VTK's own vtkNrrdReader is replaced by vtkPNrrdReader in Debian's MPI build and
# fails without an MPI controller, so NRRD and raw files are read here with numpy.

NRRD_TYPES = {
    "uchar": "u1", "unsigned char": "u1", "uint8": "u1", "uint8_t": "u1",
    "signed char": "i1", "int8": "i1", "int8_t": "i1", "char": "i1",
    "short": "i2", "short int": "i2", "signed short": "i2", "signed short int": "i2", "int16": "i2",
    "int16_t": "i2", "ushort": "u2", "unsigned short": "u2", "unsigned short int": "u2", "uint16": "u2",
    "uint16_t": "u2", "int": "i4", "signed int": "i4", "int32": "i4", "int32_t": "i4", "uint": "u4",
    "unsigned int": "u4", "uint32": "u4", "uint32_t": "u4", "float": "f4", "double": "f8",
}
RAW_TYPES = {"uint8": "u1", "int8": "i1", "uint16": "u2", "int16": "i2", "uint32": "u4", "int32": "i4",
             "float32": "f4", "float64": "f8"}


class VolumeError(Exception):
    pass


def _nrrd_vector(text):
    text = text.strip()
    if text == "none":
        return None
    return [float(v) for v in text.strip("()").split(",")]


def read_nrrd(path):
    with open(path, "rb") as f:
        blob = f.read()
    end = blob.find(b"\n\n")
    if end < 0 and path.lower().endswith(".nhdr"):
        end = len(blob)  # a detached header may end without a blank line
    if not blob.startswith(b"NRRD") or end < 0:
        raise VolumeError(path + ": not a NRRD file (no magic or no blank line after the header)")
    fields = {}
    for line in blob[:end].decode("latin-1").splitlines()[1:]:
        if line.startswith("#") or not line.strip():
            continue
        key, sep, value = line.partition(":")
        if not sep:
            continue
        fields[key.strip().lower()] = value.lstrip("=").strip()
    try:
        dtype = NRRD_TYPES[fields["type"].lower()]
        sizes = [int(v) for v in fields["sizes"].split()]
    except KeyError as e:
        raise VolumeError("%s: missing or unsupported NRRD field %s" % (path, e))
    if len(sizes) != 3:
        raise VolumeError("%s: %d-dimensional NRRD, expected 3" % (path, len(sizes)))
    spacing = [1.0, 1.0, 1.0]
    if "space directions" in fields:
        vecs = [_nrrd_vector(v) for v in fields["space directions"].replace(") (", ")|(").split("|")]
        vecs = [v for v in vecs if v is not None]
        spacing = [math.sqrt(sum(c * c for c in v)) for v in vecs]
    elif "spacings" in fields:
        spacing = [float(v) for v in fields["spacings"].split()]
    origin = _nrrd_vector(fields["space origin"]) if "space origin" in fields else [0.0, 0.0, 0.0]
    encoding = fields.get("encoding", "raw").lower()
    endian = "<" if fields.get("endian", "little").lower() == "little" else ">"
    if "data file" in fields or "datafile" in fields:
        name = fields.get("data file", fields.get("datafile"))
        data_path = os.path.join(os.path.dirname(os.path.abspath(path)), name)
        with open(data_path, "rb") as f:
            payload = f.read()
    else:
        payload = blob[end + 2:]
    if encoding in ("gzip", "gz"):
        payload = gzip.decompress(payload)
    elif encoding != "raw":
        raise VolumeError("%s: NRRD encoding '%s' is not supported here (use raw or gzip)" % (path, encoding))
    count = sizes[0] * sizes[1] * sizes[2]
    nbytes = count * int(dtype[1:])
    skip = int(fields.get("byte skip", "0"))
    if skip == -1:
        skip = len(payload) - nbytes
    if len(payload) - skip < nbytes:
        raise VolumeError("%s: data holds %d bytes, the header needs %d" % (path, len(payload) - skip, nbytes))
    data = np.frombuffer(payload, dtype=endian + dtype, count=count, offset=skip)
    return data.reshape(sizes[2], sizes[1], sizes[0]), dtype, spacing, origin


def read_raw(path, dims, dtype, endian, header_bytes, spacing):
    if not dims or not dtype:
        raise VolumeError(path + ": a headerless raw file needs --dims X,Y,Z and --dtype")
    code = RAW_TYPES[dtype]
    count = dims[0] * dims[1] * dims[2]
    data = np.fromfile(path, dtype=("<" if endian == "little" else ">") + code, count=count, offset=header_bytes)
    if data.size != count:
        raise VolumeError("%s: holds %d values after %d header bytes, --dims need %d" % (path, data.size, header_bytes, count))
    return data.reshape(dims[2], dims[1], dims[0]), code, list(spacing or (1.0, 1.0, 1.0)), [0.0, 0.0, 0.0]


def read_with_vtk(path):
    import vtk
    from vtk.util import numpy_support

    lower = path.lower()
    reader = vtk.vtkMetaImageReader() if lower.endswith((".mhd", ".mha")) else vtk.vtkStructuredPointsReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    if image is None or image.GetPointData().GetScalars() is None:
        raise VolumeError(path + ": VTK could not read it")
    nx, ny, nz = image.GetDimensions()
    scalars = image.GetPointData().GetScalars()
    if scalars.GetNumberOfComponents() != 1:
        raise VolumeError(path + ": only one-component scalars are supported")
    data = numpy_support.vtk_to_numpy(scalars).reshape(nz, ny, nx)
    return data, data.dtype.str[1:], list(image.GetSpacing()), list(image.GetOrigin())


def load_volume(path, opts):
    lower = path.lower()
    if lower.endswith((".nrrd", ".nhdr")):
        data, dtype, spacing, origin = read_nrrd(path)
    elif lower.endswith((".mhd", ".mha", ".vtk")):
        data, dtype, spacing, origin = read_with_vtk(path)
    else:
        data, dtype, spacing, origin = read_raw(path, opts["dims"], opts["dtype"], opts["endian"],
                                                opts["header-bytes"], opts["spacing"])
    data = np.ascontiguousarray(data, dtype=np.float32)
    if not np.isfinite(data).all():
        raise VolumeError(path + ": NaN or Inf values (volrender rejects them too)")
    return data, dtype, spacing, origin


def world_placement(dims, file_spacing, file_origin, world):
    """volrender's placement (host/volume/volume.cpp): normalized = longest side 1, minimum corner
    at the origin; physical = the file's spacing and origin."""
    if world == "physical":
        return list(file_spacing), list(file_origin)
    extent = [(n - 1) * s for n, s in zip(dims, file_spacing)]
    longest = max(extent)
    scale = 1.0 / longest if longest > 0 else 1.0
    return [s * scale for s in file_spacing], [0.0, 0.0, 0.0]


# --------------------------------------------------------------------------------------------
# Transfer functions in volrender's schema (docs/transfer-functions.md): ours and ParaView's.

TF_KEYS = {"name", "description", "colors", "colormap", "color_space", "opacity"}


def load_tf(path):
    with open(path) as f:
        doc = json.load(f)
    if isinstance(doc, list):
        if not doc:
            raise ValueError(path + ": empty array")
        doc = doc[0]
    if not isinstance(doc, dict):
        raise ValueError(path + ": expected a JSON object")
    if "RGBPoints" in doc:
        rgb = doc["RGBPoints"]
        colors = [rgb[i:i + 4] for i in range(0, len(rgb), 4)]
        pts = doc.get("Points")
        opacity = [[pts[i], pts[i + 1]] for i in range(0, len(pts), 4)] if pts else None
        xs = [c[0] for c in colors] + ([o[0] for o in opacity] if opacity else [])
        lo, hi = min(xs), max(xs)
        if not hi > lo:
            raise ValueError(path + ": all points at one x")
        colors = [[(c[0] - lo) / (hi - lo)] + list(c[1:]) for c in colors]
        if opacity:
            opacity = [[(o[0] - lo) / (hi - lo), o[1]] for o in opacity]
        return {"name": doc.get("Name", os.path.basename(path)), "format": "paraview", "colors": colors,
                "opacity": opacity or [[0, 0], [1, 1]], "color_space": "srgb"}
    unknown = set(doc) - TF_KEYS
    if unknown:
        raise ValueError("%s: unknown key(s) %s" % (path, ", ".join(sorted(unknown))))
    if "colormap" in doc:
        raise ValueError("%s: colormap presets live in volrender's C++ tables; give explicit 'colors' "
                         "for the VTK peer" % path)
    if "colors" not in doc:
        raise ValueError(path + ": 'colors' is required")
    return {"name": doc.get("name", os.path.basename(path)), "format": "volrender", "colors": doc["colors"],
            "opacity": doc.get("opacity", [[0, 0], [1, 1]]), "color_space": doc.get("color_space", "srgb")}


def _spread_steps(points, span):
    """VTK's AddPoint replaces a point at the same x: move a step's second point by a hair."""
    out = []
    for p in points:
        x = p[0]
        if out and x <= out[-1][0]:
            x = out[-1][0] + 1e-6 * span
        out.append([x] + list(p[1:]))
    return out


# --------------------------------------------------------------------------------------------


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Render a volrender scene with VTK 9's vtkFixedPointVolumeRayCastMapper and time it. "
                    "Flags override the scene file; unset ones take volrender's defaults.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example:\n  xvfb-run -a /usr/bin/python3 scripts/peer_vtk.py --scene data/scenes/vtk_peer.json "
               "--volume plume256.nrrd --out vtk.png --json vtk.json\n"
               "  /usr/bin/python3 scripts/peer_vtk.py --write-plume 256 plume256.nrrd\n"
               "The mapping between the two renderers is described in docs/peer-vtk.md.")
    g = p.add_argument_group("scene (volrender's names and meaning)")
    g.add_argument("--scene", help="volrender scene JSON (keys = volrender long flag names), e.g. data/scenes/vtk_peer.json")
    g.add_argument("--volume", help="volume file: .nrrd/.nhdr (raw or gzip), .mhd/.mha, .vtk, or headerless raw with --dims/--dtype")
    g.add_argument("--dims", type=lambda s: [int(v) for v in s.split(",")], help="raw input: X,Y,Z")
    g.add_argument("--dtype", choices=sorted(RAW_TYPES), help="raw input: element type")
    g.add_argument("--endian", choices=["little", "big"], help="raw input: byte order (default little)")
    g.add_argument("--header-bytes", type=int, help="raw input: bytes to skip (default 0)")
    g.add_argument("--spacing", type=lambda s: [float(v) for v in s.split(",")], help="raw input: SX,SY,SZ (default 1,1,1)")
    g.add_argument("--world", choices=["normalized", "physical"],
                   help="normalized (default): longest box side 1, minimum corner at 0, as volrender")
    g.add_argument("--range", type=lambda s: [float(v) for v in s.split(",")],
                   help="LO,HI: data values mapped to TF density 0..1 (default: the data's min..max)")
    g.add_argument("--tf", help="transfer function JSON in volrender's schema (explicit colors) or a ParaView export")
    g.add_argument("--dt", type=float, help="ray step in world units -> SetSampleDistance (default 0.005)")
    g.add_argument("--opacity-unit-distance", type=float, help="-> SetScalarOpacityUnitDistance (default 0.005)")
    g.add_argument("--azimuth", type=float, help="vtkCamera::Azimuth, degrees (default 0)")
    g.add_argument("--elevation", type=float, help="vtkCamera::Elevation, degrees (default 0)")
    g.add_argument("--distance", type=float, help="camera distance from the box centre (default: volrender's fitted distance)")
    g.add_argument("--fov", type=float, help="vertical view angle, degrees (default 45)")
    g.add_argument("--projection", choices=["perspective", "orthographic"], help="default perspective")
    g.add_argument("--ortho-height", type=float, help="orthographic view height (default: the perspective view's at the centre)")
    g.add_argument("--ambient", type=float, help="vtkVolumeProperty ambient (default 0.05)")
    g.add_argument("--diffuse", type=float, help="vtkVolumeProperty diffuse (default 0.7)")
    g.add_argument("--specular", type=float, help="vtkVolumeProperty specular (default 0.2)")
    g.add_argument("--specular-power", type=float, help="vtkVolumeProperty specular power (default 10)")
    g.add_argument("--headlight", action="store_const", const=True,
                   help="accepted for volrender's flag set: the peer always lights with one headlight")
    g.add_argument("--one-sided", action="store_const", const=True, help="renderer two-sided lighting off")
    g.add_argument("--no-shading", action="store_const", const=True, help="vtkVolumeProperty ShadeOff")
    g.add_argument("--interp", choices=["nearest", "trilinear"], help="default trilinear")
    g.add_argument("--background", type=lambda s: [float(v) for v in s.split(",")], help="R,G,B (default 0,0,0)")
    g.add_argument("--width", type=int, help="image width (default 512)")
    g.add_argument("--height", type=int, help="image height (default 512)")
    r = p.add_argument_group("run")
    r.add_argument("--threads", type=int, default=2, help="mapper threads, SetNumberOfThreads (default 2)")
    r.add_argument("--warmup", type=int, default=2, help="untimed frames after the pipeline-building first frame (default 2)")
    r.add_argument("--runs", type=int, default=10, help="timed frames (default 10)")
    r.add_argument("--light-ambient-color", type=lambda s: [float(v) for v in s.split(",")], default=[1.0, 1.0, 1.0],
                   help="the headlight's ambient colour R,G,B. vtkLight's default is 0,0,0, which silences the "
                        "volume property's ambient term; white (the default) gives volrender's ambient * colour")
    r.add_argument("--intermix-geometry", action="store_true",
                   help="keep VTK's IntermixIntersectingGeometry on (reads the z-buffer each frame; off by default: no geometry)")
    r.add_argument("--out", help="PNG of the last timed frame")
    r.add_argument("--json", help="write every setting, the VTK version and the timings as JSON")
    r.add_argument("--write-plume", nargs=2, metavar=("N", "OUT.nrrd"),
                   help="only write volrender's procedural plume:N (N/2 x N x N/2 float32) as NRRD and exit; no VTK needed")
    r.add_argument("--seed", type=int, default=1, help="seed of --write-plume (volrender's --seed, default 1)")
    return p.parse_args(argv)


def resolve(args):
    """Effective scene: flag, else scene file, else volrender's default. Returns (opts, notes)."""
    scene = {}
    if args.scene:
        with open(args.scene) as f:
            scene = json.load(f)
        if not isinstance(scene, dict):
            raise ValueError(args.scene + ": a scene file holds one JSON object")
    keys = set(DEFAULTS) | {"volume", "dims", "dtype", "spacing", "range", "tf", "one-sided", "no-shading",
                            "headlight", "blend", "procedural"}
    opts = {}
    for key in keys:
        flag = getattr(args, key.replace("-", "_"), None)
        opts[key] = flag if flag is not None else scene.get(key, DEFAULTS.get(key))
    notes = []
    for key, value in scene.items():
        if key in keys or key in RUN_KEYS or key in IGNORED_KEYS:
            continue
        default_off = {"shadows": "none", "jitter": False, "clip": [], "gradient-opacity": False}
        if key in default_off and value == default_off[key]:
            continue
        notes.append("scene key '%s' = %s is not reproduced by the VTK peer" % (key, json.dumps(value)))
    if scene.get("light-color") not in (None, [1, 1, 1], [1.0, 1.0, 1.0]):
        notes.append("light-color %s is not reproduced (VTK's headlight is white)" % scene["light-color"])
    if not opts["headlight"]:
        notes.append("volrender's scene does not use --headlight; the VTK peer always uses a headlight")
    if opts["blend"] not in (None, "composite"):
        raise ValueError("blend '%s': the VTK peer renders composite only" % opts["blend"])
    if opts["volume"] is None:
        raise ValueError("no volume: give --volume (for a procedural scene, write it with --write-plume N FILE.nrrd)")
    if opts["tf"] is None:
        raise ValueError("no transfer function: give --tf (volrender's schema with explicit colors)")
    if scene.get("classifier") not in (None, "tf") and not scene.get("tf"):
        raise ValueError("the scene uses volrender's report classifier; the VTK peer needs a TF scene")
    return opts, notes


def fitted_distance(box, fov, width, height):
    """volrender's fitted_distance (host/render/camera.cpp)."""
    radius = 0.5 * math.sqrt(sum(b * b for b in box))
    half_v = 0.5 * math.radians(fov)
    half_h = math.atan(math.tan(half_v) * width / height)
    return radius / math.sin(min(half_v, half_h)) if radius > 0 else 1.0


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main(argv):
    args = parse_args(argv)
    if args.write_plume:
        n, path = int(args.write_plume[0]), args.write_plume[1]
        if n < 4 or n > 1024:
            sys.exit("peer_vtk.py: --write-plume N must be in [4, 1024]")
        t0 = time.perf_counter()
        data, dims, h = make_plume(n, args.seed)
        write_nrrd(path, data, (h, h, h), comment="volrender plume:%d seed %d (scripts/peer_vtk.py --write-plume)" % (n, args.seed))
        print("wrote %s: plume:%d %dx%dx%d float32, range [%g, %g], %.1f s" %
              (path, n, dims[0], dims[1], dims[2], float(data.min()), float(data.max()), time.perf_counter() - t0))
        return 0

    try:
        opts, notes = resolve(args)
    except (ValueError, OSError) as e:
        sys.exit("peer_vtk.py: " + str(e))

    import vtk
    from vtk.util import numpy_support

    # ---- volume, placed like volrender's --world normalized
    try:
        data, dtype, file_spacing, file_origin = load_volume(opts["volume"], opts)
        tf = load_tf(opts["tf"])
    except (VolumeError, ValueError, OSError, KeyError) as e:
        sys.exit("peer_vtk.py: " + str(e))
    nz, ny, nx = data.shape
    dims = (nx, ny, nz)
    spacing, origin = world_placement(dims, file_spacing, file_origin, opts["world"])
    raw_min, raw_max = float(data.min()), float(data.max())
    lo, hi = opts["range"] if opts["range"] else (raw_min, raw_max)
    span = hi - lo if hi > lo else 1.0

    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    scalars = numpy_support.numpy_to_vtk(data.ravel(), deep=True, array_type=vtk.VTK_FLOAT)
    scalars.SetName("density")
    image.GetPointData().SetScalars(scalars)
    box = [(n - 1) * s for n, s in zip(dims, spacing)]
    centre = [o + 0.5 * b for o, b in zip(origin, box)]

    # ---- transfer function: mapped density d -> data value lo + d * (hi - lo), as volrender maps
    # data min..max (or --range) to 0..1. Colours go in as the numbers in the file, interpolated in
    # RGB: VTK treats them as the framebuffer's values (display values), see docs/peer-vtk.md.
    colors = _spread_steps([[lo + c[0] * span] + list(c[1:4]) for c in tf["colors"]], span)
    opacity = _spread_steps([[lo + o[0] * span, o[1]] for o in tf["opacity"]], span)
    ctf = vtk.vtkColorTransferFunction()
    ctf.SetColorSpaceToRGB()
    ctf.ClampingOn()
    for x, r_, g_, b_ in colors:
        ctf.AddRGBPoint(x, r_, g_, b_)
    otf = vtk.vtkPiecewiseFunction()
    otf.ClampingOn()
    for x, a in opacity:
        otf.AddPoint(x, a)

    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(opts["opacity-unit-distance"])
    if opts["interp"] == "nearest":
        prop.SetInterpolationTypeToNearest()
    else:
        prop.SetInterpolationTypeToLinear()
    shade = not opts["no-shading"]
    prop.SetShade(1 if shade else 0)
    prop.SetAmbient(opts["ambient"])
    prop.SetDiffuse(opts["diffuse"])
    prop.SetSpecular(opts["specular"])
    prop.SetSpecularPower(float(opts["specular-power"]))

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetNumberOfThreads(args.threads)
    mapper.SetBlendModeToComposite()
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(opts["dt"])
    mapper.SetInteractiveSampleDistance(opts["dt"])
    mapper.SetImageSampleDistance(1.0)
    mapper.SetMinimumImageSampleDistance(1.0)
    mapper.SetMaximumImageSampleDistance(1.0)
    if hasattr(mapper, "SetLockSampleDistanceToInputSpacing"):
        mapper.SetLockSampleDistanceToInputSpacing(0)
    mapper.SetIntermixIntersectingGeometry(1 if args.intermix_geometry else 0)

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.SetBackground(*opts["background"])
    renderer.AddVolume(volume)
    # One white headlight of intensity 1, no light kit: what AutomaticLightCreation would make,
    # made explicit, except for its ambient colour (vtkLight's default is black, which turns the
    # property's ambient term off; see --light-ambient-color). VTK's volume shading treats the
    # light as directional, along the view axis.
    renderer.AutomaticLightCreationOff()
    light = vtk.vtkLight()
    light.SetLightTypeToHeadlight()
    light.SetColor(1.0, 1.0, 1.0)
    light.SetAmbientColor(*args.light_ambient_color)
    light.SetIntensity(1.0)
    renderer.AddLight(light)
    renderer.SetLightFollowCamera(1)
    renderer.SetTwoSidedLighting(0 if opts["one-sided"] else 1)

    # ---- camera: volrender's orbit = vtkCamera's. Start on +z of the box centre at `distance`,
    # up +y, then Azimuth, Elevation, OrthogonalizeViewUp.
    fov = opts["fov"]
    width, height = int(opts["width"]), int(opts["height"])
    distance = opts["distance"] if opts["distance"] is not None else fitted_distance(box, fov, width, height)
    cam = renderer.GetActiveCamera()
    cam.SetFocalPoint(*centre)
    cam.SetPosition(centre[0], centre[1], centre[2] + distance)
    cam.SetViewUp(0.0, 1.0, 0.0)
    cam.Azimuth(opts["azimuth"])
    cam.Elevation(opts["elevation"])
    cam.OrthogonalizeViewUp()
    cam.SetViewAngle(fov)
    cam.UseHorizontalViewAngleOff()
    if opts["projection"] == "orthographic":
        cam.ParallelProjectionOn()
        ortho = opts["ortho-height"] or 2.0 * distance * math.tan(0.5 * math.radians(fov))
        cam.SetParallelScale(0.5 * ortho)
    renderer.ResetCameraClippingRange()

    window = vtk.vtkRenderWindow()
    window.SetSize(width, height)
    window.SetMultiSamples(0)
    window.AddRenderer(renderer)

    # ---- frames
    t0 = time.perf_counter()
    window.Render()  # builds the pipeline: gradients, normal encoding, tables
    first_ms = (time.perf_counter() - t0) * 1e3
    for _ in range(args.warmup):
        window.Render()
    frames, mapper_ms = [], []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        window.Render()
        frames.append((time.perf_counter() - t0) * 1e3)
        mapper_ms.append(mapper.GetTimeToDraw() * 1e3)
    median, minimum = statistics.median(frames), min(frames)
    print("vtkFixedPointVolumeRayCastMapper (VTK %s, %d threads): %dx%d, %d frames: median %.1f ms, min %.1f ms "
          "(first frame incl. gradients %.0f ms)" % (vtk.vtkVersion.GetVTKVersion(), args.threads, width, height,
                                                      args.runs, median, minimum, first_ms))
    for n in notes:
        print("note: " + n)

    if args.out:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.ShouldRerenderOff()
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(args.out)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()
        print("wrote " + args.out)

    if args.json:
        report = {
            "renderer": "vtkFixedPointVolumeRayCastMapper",
            "vtk_version": vtk.vtkVersion.GetVTKVersion(),
            "python": platform.python_version(),
            "machine": {"nproc": os.cpu_count(), "cpu": cpu_model(), "loadavg_after": list(os.getloadavg())},
            "render_window": window.GetClassName(),
            "opengl": [line.strip() for line in window.ReportCapabilities().splitlines()
                       if line.startswith("OpenGL") and "extensions" not in line],
            "threads": args.threads,
            "warmup": args.warmup,
            "runs": args.runs,
            "frame_ms_median": median,
            "frame_ms_min": minimum,
            "frame_ms_max": max(frames),
            "frame_ms": frames,
            "first_frame_ms": first_ms,
            "mapper_time_to_draw_ms_median": statistics.median(mapper_ms),
            "scene_file": args.scene,
            "settings": {
                "volume": opts["volume"], "dims": list(dims), "file_dtype": dtype, "file_spacing": list(file_spacing),
                "file_origin": list(file_origin), "world": opts["world"], "spacing": spacing, "origin": origin,
                "box": box, "data_range": [raw_min, raw_max], "tf_range": [lo, hi], "tf": opts["tf"],
                "tf_name": tf["name"], "tf_color_space_in_file": tf["color_space"],
                "vtk_color_points": colors, "vtk_opacity_points": opacity, "color_space": "RGB",
                "sample_distance": opts["dt"], "opacity_unit_distance": opts["opacity-unit-distance"],
                "image_sample_distance": 1.0, "auto_adjust_sample_distances": 0,
                "lock_sample_distance_to_input_spacing": 0, "intermix_intersecting_geometry": int(args.intermix_geometry),
                "interpolation": opts["interp"], "shade": shade, "ambient": opts["ambient"], "diffuse": opts["diffuse"],
                "specular": opts["specular"], "specular_power": opts["specular-power"],
                "two_sided_lighting": not opts["one-sided"], "light": "headlight, white, intensity 1",
                "light_ambient_color": args.light_ambient_color,
                "background": opts["background"], "width": width, "height": height, "view_angle": fov,
                "projection": opts["projection"], "azimuth": opts["azimuth"], "elevation": opts["elevation"],
                "distance": distance, "camera_position": list(cam.GetPosition()),
                "camera_focal_point": list(cam.GetFocalPoint()), "camera_view_up": list(cam.GetViewUp()),
                "clipping_range": list(cam.GetClippingRange()),
            },
            "notes": notes,
            "image": args.out,
        }
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
        print("wrote " + args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Depth from Python (render(..., depth=True), Image.depth, save's EXR Z, save_depth) against the
CLI's --depth PFM and .exr bytes, its +inf where rays miss, and the CLI's refusals."""
import numpy as np
import pytest

import volrender
from conftest import field

SIZE = ["--width", "64", "--height", "64"]
# One scene per blend mode the CLI writes depth for; compositing with a TF, so rays reach the
# threshold (the report's classifier is nearly transparent, docs/conventions.md "Depth").
MODES = {
    "composite": (dict(colormap="magma", opacity_points=[(0, 0), (1, 0.9)], depth_threshold=0.3),
                  ["--colormap", "magma", "--opacity-points", "0:0,1:0.9", "--depth-threshold", "0.3"]),
    # Bricked storage (the device's atlas; the reference takes the dense volume).
    "composite-bricks": (dict(colormap="magma", opacity_points=[(0, 0), (1, 0.9)], depth_threshold=0.3, storage="bricks"),
                         ["--colormap", "magma", "--opacity-points", "0:0,1:0.9", "--depth-threshold", "0.3",
                          "--storage", "bricks"]),
    "isosurface": (dict(blend="isosurface", iso=0.4), ["--blend", "isosurface", "--iso", "0.4"]),
    "mip": (dict(blend="mip"), ["--blend", "mip"]),
    "minip": (dict(blend="minip"), ["--blend", "minip"]),
    "average": (dict(blend="average", jitter=True), ["--blend", "average", "--jitter"]),
}


def read_depth_pfm(path):
    """The one-channel PFM `render --depth` writes: "Pf", W H, -1.0, rows bottom first."""
    data = path.read_bytes()
    magic, size, scale, pixels = data.split(b"\n", 3)
    w, h = map(int, size.split())
    assert magic == b"Pf" and float(scale) < 0 and len(pixels) == 4 * w * h
    return np.frombuffer(pixels, "<f4").reshape(h, w)[::-1]


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    a = field()
    raw = tmp_path_factory.mktemp("depth") / "f.raw"
    a.tofile(raw)
    return volrender.Volume(a), ["--volume", raw, "--dims", "16,10,6", "--dtype", "float32"]


@pytest.mark.parametrize("mode", list(MODES))
@pytest.mark.parametrize("backend", ["opencl", "reference"])
def test_depth_is_the_clis(backend, mode, scene, device, reference, cli, tmp_path):
    """Image.depth is the CLI's --depth PFM bit for bit, save_depth writes its bytes and save's
    .exr (with Z) the bytes of the CLI's .exr --out, on both backends in every blend mode."""
    r = device if backend == "opencl" else reference
    volume, source = scene
    options, flags = MODES[mode]
    img = r.render(volume, width=64, height=64, depth=True, **options)
    cli("render", *source, *SIZE, *flags, "--backend", backend, "--out", tmp_path / "cli.exr",
        "--depth", tmp_path / "cli.pfm")
    z = img.depth
    assert isinstance(z, np.ndarray) and z.shape == (64, 64) and z.dtype == np.float32
    assert z.tobytes() == np.ascontiguousarray(read_depth_pfm(tmp_path / "cli.pfm")).tobytes()
    finite = np.isfinite(z)
    assert finite.any() and (z[finite] > 0).all() and not np.isnan(z).any()
    assert np.isinf(z[0, 0]) and z[0, 0] > 0  # the perspective view's corner ray misses the box
    if mode.startswith("composite"):  # finite where the accumulated opacity reached the threshold
        assert np.array_equal(finite, img[..., 3] >= 0.3)
    if mode == "isosurface":  # finite where the ray hit the (opaque) surface
        assert np.array_equal(finite, img[..., 3] > 0)
    volrender.save_depth(img, tmp_path / "py.pfm")
    assert (tmp_path / "py.pfm").read_bytes() == (tmp_path / "cli.pfm").read_bytes()
    volrender.save(img, tmp_path / "py.exr")
    assert (tmp_path / "py.exr").read_bytes() == (tmp_path / "cli.exr").read_bytes()


@pytest.mark.parametrize("backend", ["opencl", "reference"])
def test_depth_inf_exactly_where_rays_miss(backend, scene, device, reference):
    """MIP's depth is +inf exactly where the ray misses the box: an orthographic view along +z
    (world +x on the image's left, docs/conventions.md "Camera") of view height 2 sees the box's x-y
    rectangle centred, pixel (px, py) at offset (-x, y) with x, y the pixel's image coordinates."""
    r = device if backend == "opencl" else reference
    volume = scene[0]
    img = r.render(volume, width=64, height=64, projection="orthographic", ortho_height=2, blend="mip", depth=True)
    half = (np.asarray(volume.box_max) - np.asarray(volume.box_min)) / 2
    x = 2 * (np.arange(64) + 0.5) / 64 - 1
    hits = (np.abs(x)[None, :] < half[0]) & (np.abs(x)[:, None] < half[1])  # |y| of row py is |x| of column py
    assert 0 < hits.sum() < 64 * 64
    assert np.array_equal(np.isinf(img.depth), ~hits)
    # Every finite depth lies in the box's z extent, less the camera's distance to the plane.
    inside = img.depth[hits]
    assert np.ptp(inside) <= 2 * half[2] + 1e-5


def test_default_render_has_no_depth(device, tmp_path):
    """Without depth=True no depth is computed (no depth program) or carried; derived arrays
    carry none; an .exr from such an image has no Z (smaller than the one with Z)."""
    r = volrender.Renderer()
    v = volrender.load(procedural="sphere:16")
    plain = r.render(v, width=64, height=64)
    assert plain.depth is None and r.counters["programs"] == 1
    with_depth = r.render(v, width=64, height=64, depth=True)
    assert with_depth.depth.shape == (64, 64) and r.counters["programs"] == 2  # the depth program
    assert np.array_equal(plain, with_depth)  # depth changes nothing of the colour
    assert r.render(v, width=64, height=64).depth is None and r.counters["programs"] == 2
    assert with_depth[1:].depth is None and with_depth.copy().depth is None
    volrender.save(plain, tmp_path / "plain.exr")
    volrender.save(with_depth, tmp_path / "z.exr")
    assert b"Z\0" not in (tmp_path / "plain.exr").read_bytes()[:400]
    assert b"Z\0" in (tmp_path / "z.exr").read_bytes()[:400]
    # A depth attached by hand (an edited one) is what save writes.
    edited = volrender.Image(with_depth, depth=np.minimum(with_depth.depth, 9))
    volrender.save_depth(edited, tmp_path / "edited.pfm")
    assert np.array_equal(read_depth_pfm(tmp_path / "edited.pfm"), edited.depth)


@pytest.mark.parametrize("backend", ["opencl", "reference"])
def test_depth_refusals_are_the_clis(backend, device, reference, cli, tmp_path):
    """What depth cannot be is refused with the CLI's class and message; without depth the same
    options render."""
    r = device if backend == "opencl" else reference
    v = volrender.load(procedural="sphere:16")
    cases = [({"composite": "backward"}, ["--composite", "backward"]),
             ({"depth_threshold": 0.9, "early_termination": 0.5}, ["--depth-threshold", "0.9", "--early-termination", "0.5"])]
    for kwargs, flags in cases:
        with pytest.raises(volrender.InputError) as e:
            r.render(v, width=8, height=8, depth=True, **kwargs)
        assert e.value.exit_code == 2
        for out in (["--depth", tmp_path / "d.pfm", "--out", tmp_path / "x.png"], ["--out", tmp_path / "x.exr"]):
            res = cli("render", "--procedural", "sphere:16", "--backend", backend, *flags, *out, check=False)
            assert res.returncode == 2 and f"volrender: error: {e.value}" in res.stderr, (kwargs, str(e.value), res.stderr)
        assert r.render(v, width=8, height=8, **kwargs).depth is None
    assert not list(tmp_path.iterdir())


def test_depth_argument_and_writer_errors(device, tmp_path):
    v = volrender.load(procedural="sphere:16")
    with pytest.raises(volrender.InputError, match="depth: expected True or False"):
        device.render(v, width=8, height=8, depth="d.pfm")  # the CLI's spelling is a path: not here
    with pytest.raises(TypeError):
        device.render(v, None, True)  # keyword only
    plain = device.render(v, width=8, height=8)
    with pytest.raises(volrender.InputError, match="the image has no depth: render it with depth=True"):
        volrender.save_depth(plain, tmp_path / "d.pfm")
    img = device.render(v, width=8, height=8, depth=True)
    with pytest.raises(volrender.InputError, match=r"d\.exr: --depth writes a \.pfm"):
        volrender.save_depth(img, tmp_path / "d.exr")
    with pytest.raises(volrender.InputError, match=r"expected the image's depth as an \(8, 8\) float array"):
        volrender.save(volrender.Image(img, depth=img.depth[:4]), tmp_path / "x.exr")
    with pytest.raises(volrender.InputError, match=r"expected the image's depth"):
        volrender.save_depth(volrender.Image(img, depth=np.zeros((8, 8), np.int32)), tmp_path / "d.pfm")
    assert not list(tmp_path.iterdir())  # nothing half-written

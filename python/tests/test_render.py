"""Python renders against the CLI's bytes, dtypes and memory orders, the axis order, reuse."""
import json

import numpy as np
import pytest

import volrender
from conftest import field

# A small scene with a TF, shading, a light offset and a background: every encoder path matters.
OPTIONS = dict(width=40, height=28, colormap="magma", opacity_points=[(0, 0), (0.3, 0.1), (1, 0.8)],
               light_offset=(5, 0, 0), background=(0.1, 0.2, 0.3), azimuth=20, dt=0.01)
FLAGS = ["--width", "40", "--height", "28", "--colormap", "magma", "--opacity-points", "0:0,0.3:0.1,1:0.8",
         "--light-offset", "5,0,0", "--background", "0.1,0.2,0.3", "--azimuth", "20", "--dt", "0.01"]


@pytest.mark.parametrize("backend", ["opencl", "reference"])
def test_save_matches_cli_bytes(backend, device, reference, cli, tmp_path):
    """save() of a Python render writes the CLI's PNG and PFM bytes, for a NumPy array (written as
    raw for the CLI) and for a procedural volume loaded by load()."""
    r = device if backend == "opencl" else reference
    a = field()
    raw = tmp_path / "f.raw"
    a.tofile(raw)  # C order [z, y, x]: x fastest, as --dims X,Y,Z reads it
    sources = [(volrender.Volume(a), ["--volume", raw, "--dims", "16,10,6", "--dtype", "float32"]),
               (volrender.load(procedural="marschner-lobb:24"), ["--procedural", "marschner-lobb:24"])]
    for volume, source in sources:
        img = r.render(volume, **OPTIONS)
        assert img.shape == (28, 40, 4) and img.dtype == np.float32
        for ext in ("png", "pfm"):
            mine, theirs = tmp_path / f"py.{ext}", tmp_path / f"cli.{ext}"
            volrender.save(img, mine)  # background from the render's options
            cli("render", *source, *FLAGS, "--backend", backend, "--out", theirs)
            assert mine.read_bytes() == theirs.read_bytes(), (source, ext)


def test_scene_dict_and_file_match_keywords(device, cli, tmp_path):
    """A scene dict, a scene file and keywords give the same image; a --dump-scene of the CLI
    (with its volume, device and output keys) loads and replays the CLI's bytes."""
    v = volrender.load(procedural="sphere:24")
    scene = {k.replace("_", "-"): v for k, v in OPTIONS.items()}
    by_kw = device.render(v, **OPTIONS)
    by_dict = device.render(v, scene)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(dict(scene, **{"opacity-points": "0:0,0.3:0.1,1:0.8"})))  # the file's spelling
    by_file = device.render(v, str(path))
    assert np.array_equal(by_kw, by_dict) and np.array_equal(by_kw, by_file)
    # Keywords override the scene, as flags override --scene.
    assert not np.array_equal(device.render(v, scene, colormap="gray"), by_kw)
    dumped = tmp_path / "dump.json"
    cli("render", "--procedural", "sphere:24", *FLAGS, "--out", tmp_path / "cli.png", "--dump-scene", dumped)
    volrender.save(device.render(v, dumped), tmp_path / "py.png")
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


def test_every_dtype_and_order_same_image(device):
    base = field()
    opts = dict(width=24, height=20, colormap="viridis", opacity_points=[(0, 0), (1, 1)])
    ref = device.render(volrender.Volume(base), **opts)
    assert ref[..., 3].max() > 0.1  # something is drawn
    for dtype in ("float32", "float64", "uint8", "int8", "uint16", "int16", "uint32", "int32", ">f4", ">i2"):
        for order in ("C", "F"):
            a = np.asarray(base.astype(dtype), order=order)
            img = device.render(volrender.Volume(a), **opts)
            assert np.array_equal(img, ref), (dtype, order)
    # A strided view is the same volume as its copy.
    big = np.zeros((12, 20, 32), np.float32)
    big[::2, ::2, ::2] = base
    assert np.array_equal(device.render(volrender.Volume(big[::2, ::2, ::2]), **opts), ref)


def test_axis_order(device):
    """[z, y, x]: dims and spacing are (x, y, z); a blob at high x shows on the image's left (the
    default view looks along +z, docs/conventions.md "Camera"), one at high y at the top."""
    a = np.zeros((6, 10, 16), np.float32)
    v = volrender.Volume(a + 1, spacing=(1, 1, 4))
    assert v.dims == (16, 10, 6) and v.shape == (6, 10, 16)
    # Box (15, 9, 20) file units, longest side scaled to 1.
    assert np.allclose(v.box_max, (15 / 20, 9 / 20, 1.0))
    ramp = np.arange(6 * 10 * 16, dtype=np.float32).reshape(6, 10, 16)
    assert np.array_equal(volrender.Volume(ramp).densities(), ramp / ramp.max())

    def centroid(volume):
        img = device.render(volume, width=64, height=64, projection="orthographic", classifier="tf",
                            opacity_points=[(0, 0), (0.5, 1), (1, 1)], no_shading=True)
        alpha = img[..., 3]
        rows, cols = np.indices(alpha.shape)
        return (rows * alpha).sum() / alpha.sum(), (cols * alpha).sum() / alpha.sum()

    high_x = a.copy()
    high_x[:, :, 12:] = 1
    high_y = a.copy()
    high_y[:, 7:, :] = 1
    row_x, col_x = centroid(volrender.Volume(high_x))
    row_y, col_y = centroid(volrender.Volume(high_y))
    assert col_x < 32 - 8 and abs(row_x - 32) < 4  # left, centred vertically
    assert row_y < 32 - 8 and abs(col_y - 32) < 4  # top, centred horizontally


def test_loop_reuses_device_work():
    """Changing TFs and cameras reuse the uploaded volume and the compiled program; a changed
    volume is uploaded once; bench reports the CLI's figures."""
    r = volrender.Renderer()
    v = volrender.Volume(field())
    images = []
    for cmap in ("viridis", "magma", "gray", "turbo"):
        images.append(r.render(v, colormap=cmap, width=24, height=16))
        assert r.last_times["leap_codes_ms"] > 0  # a new TF table: new leap codes
    assert r.counters == {"renders": 4, "volume_uploads": 1, "programs": 1}
    assert len({im.tobytes() for im in images}) == 4
    for azimuth in (10, 20, 30):
        r.render(v, colormap="turbo", width=24, height=16, azimuth=azimuth)
        assert r.last_times["leap_codes_ms"] == 0  # camera only: everything reused
    for step in range(3):  # a time series
        r.render(volrender.Volume(field(seed=step)), colormap="turbo", width=24, height=16)
    assert r.counters == {"renders": 10, "volume_uploads": 4, "programs": 1}
    r.render(v, colormap="turbo", width=24, height=16, gradients="on-the-fly")  # another layout
    assert r.counters["volume_uploads"] == 5 and r.counters["programs"] == 2


def test_storage_option_through_the_cli_parsers(device):
    """--storage is an option like the CLI's: bricks render the dense image (nearest: the same
    bytes), a new layout is a new upload, and a bad value is the CLI's error."""
    r = volrender.Renderer()
    v = volrender.Volume(field())
    dense = r.render(v, width=24, height=16, interp="nearest", storage="dense")
    bricks = r.render(v, width=24, height=16, interp="nearest", storage="bricks")
    assert r.counters["volume_uploads"] == 2
    assert dense.tobytes() == bricks.tobytes()
    assert device.bench(v, width=8, height=8, runs=1, no_reference=True, storage="bricks")["storage"] == "bricks"
    with pytest.raises(ValueError):
        r.render(v, width=8, height=8, storage="sparse")


def test_bench_and_compare_keys(device, cli, tmp_path):
    v = volrender.load(procedural="sphere:24")
    b = device.bench(v, width=24, height=16, runs=2, warmup=1, no_reference=True)
    cli("bench", "--procedural", "sphere:24", "--width", "24", "--height", "16", "--runs", "2", "--warmup", "1",
        "--no-reference", "--json", tmp_path / "b.json")
    theirs = json.loads((tmp_path / "b.json").read_text())
    assert set(b) == set(theirs) and set(b["kernels"]) == set(theirs["kernels"])
    assert b["runs"] == 2 and b["volume"]["dims"] == [24, 24, 24] and b["kernels"]["volume_upload_ms"] >= 0
    c = volrender.compare(v, width=24, height=16)
    out = cli("compare", "--procedural", "sphere:24", "--width", "24", "--height", "16").stdout
    assert list(c) == [line.split(":")[0] for line in out.splitlines()]
    assert c["within_tolerance"] is True and c["max_abs_error"] <= c["tolerance_max_abs"]


def test_devices_match_cli(cli):
    ds = volrender.devices()
    out = cli("devices").stdout
    assert ds and f"device {ds[0]['device_index']}: {ds[0]['name']}" in out
    assert {"platform", "name", "type", "global_memory_mib", "max_allocation_mib", "image3d_max"} <= set(ds[0])


def test_repr_png_is_the_saved_png(device, tmp_path):
    img = device.render(volrender.load(procedural="sphere:16"), width=20, height=12, gamma=1.5)
    png = img._repr_png_()
    volrender.save(img, tmp_path / "x.png")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png == (tmp_path / "x.png").read_bytes()
    assert img[..., 0]._repr_png_() is None  # a slice is no picture
    assert img.display().shape == (12, 20, 3)

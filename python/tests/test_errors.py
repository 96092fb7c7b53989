"""Bad arrays and options raise volrender.Error subclasses with the CLI's messages; Ctrl-C raises
KeyboardInterrupt promptly; the GIL is free while rendering."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import volrender
from conftest import field


@pytest.mark.parametrize("array, message", [
    (np.zeros((4, 5), np.float32), "expected a 3-D array indexed [z, y, x], got 2-D, shape (4, 5)"),
    (np.zeros((0, 4, 4), np.float32), "volrender.Volume"),
    (np.array([[["a", "b"]]]), "is not one of float32"),
    (np.zeros((2, 2, 2), dtype=object), "is not one of float32"),
    (np.zeros((2, 2, 2), dtype=np.int64), "convert it with .astype(numpy.float32)"),
    (np.zeros((2, 2, 2), dtype=bool), "is not one of float32"),
])
def test_bad_arrays(array, message):
    with pytest.raises(volrender.InputError) as e:
        volrender.Volume(array)
    assert message in str(e.value) and isinstance(e.value, ValueError) and e.value.exit_code == 2


def test_nan_and_too_large():
    a = field()
    a[1, 2, 3] = np.nan
    with pytest.raises(ValueError, match=r"volrender.Volume: 1 NaN or Inf values"):
        volrender.Volume(a)
    assert volrender.Volume(a, nan_as=0).densities()[1, 2, 3] == 0
    # 2^31 voxels (a view of one value: nothing is allocated before the check).
    huge = np.broadcast_to(np.float32(0), (2048, 2048, 512))
    with pytest.raises(ValueError, match="voxels"):
        volrender.Volume(huge)
    with pytest.raises(ValueError, match="voxels"):
        volrender.Volume(field(), max_voxels=100)
    with pytest.raises(ValueError, match="spacing"):
        volrender.Volume(field(), spacing=(1, 0, 1))
    with pytest.raises(ValueError, match="range and as_stored"):
        volrender.Volume(field(), range=(0, 1), as_stored=True)
    with pytest.raises(ValueError, match="HI must be greater than LO"):
        volrender.Volume(field(), range=(1, 0))


def test_range_and_as_stored():
    a = field()
    assert np.allclose(volrender.Volume(a, range=(0, 50)).densities(), np.clip(a / 50, 0, 1))
    assert np.array_equal(volrender.Volume(a, as_stored=True).densities(), a)


def test_option_errors_are_the_cli_messages(device, cli):
    """A bad value's message is the CLI's own line (after "volrender: usage error: " or
    "volrender: error: ")."""
    v = volrender.load(procedural="sphere:16")
    cases = [({"interp": "cubic"}, ["--interp", "cubic"]),
             ({"width": "wide"}, ["--width", "wide"]),
             ({"light_offset": (1, 2)}, ["--light-offset", "1,2"]),
             ({"clip": ["q:0:1"]}, ["--clip", "q:0:1"]),
             ({"opacity_points": [(0, 0), (2, 1)]}, ["--opacity-points", "0:0,2:1"]),
             ({"light": (0, 0, 1), "light_offset": (1, 0, 0)}, ["--light", "0,0,1", "--light-offset", "1,0,0"]),
             ({"colormap": "nope"}, ["--colormap", "nope"]),
             ({"dt": 0}, ["--dt", "0"])]
    for kwargs, flags in cases:
        with pytest.raises(volrender.InputError) as e:
            device.render(v, width=8, height=8, **kwargs) if "width" not in kwargs else device.render(v, **kwargs)
        stderr = cli("render", "--procedural", "sphere:16", *flags, "--out", "never.png", check=False).stderr
        assert str(e.value) in stderr, (kwargs, str(e.value), stderr)
    for bad in ({"volume": "x.nrrd"}, {"out": "x.png"}, {"frames": 3}, {"sequence": ["a"]}, {"no_such": 1}):
        with pytest.raises(ValueError, match="unknown keyword"):
            device.render(v, **bad)
    with pytest.raises(ValueError, match="expected True or False"):
        device.render(v, headlight="yes")
    with pytest.raises(ValueError, match="unknown key 'no-such'"):
        device.render(v, {"no-such": 1})
    with pytest.raises(ValueError, match="cannot open scene file"):
        device.render(v, "/nonexistent/scene.json")
    with pytest.raises(ValueError, match="--gamma must be positive"):
        device.render(v, gamma=0)


def test_load_and_save_errors(device, cli, tmp_path):
    with pytest.raises(volrender.InputError) as e:
        volrender.load(tmp_path / "missing.nrrd")
    assert str(e.value) in cli("info", "--volume", tmp_path / "missing.nrrd", check=False).stderr
    with pytest.raises(ValueError, match="unknown keyword 'gain'"):
        volrender.load(procedural="sphere:8", gain=2)
    with pytest.raises(ValueError, match="excludes"):
        volrender.load(tmp_path / "x.nrrd", procedural="sphere:8")
    img = device.render(volrender.load(procedural="sphere:8"), width=8, height=8)
    with pytest.raises(ValueError, match="unknown image format"):
        volrender.save(img, tmp_path / "x.jpg")
    with pytest.raises(ValueError, match="--gamma must be positive"):
        volrender.save(img, tmp_path / "x.png", gamma=-1)
    with pytest.raises(ValueError, match=r"\(H, W, 4\)"):
        volrender.save(img[..., :3], tmp_path / "x.png")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_device_errors():
    with pytest.raises(ValueError, match="--backend"):
        volrender.Renderer(backend="gpu")
    with pytest.raises(volrender.NoDeviceError) as e:
        volrender.Renderer(platform="no-such-platform")
    assert e.value.exit_code == 3 and isinstance(e.value, volrender.Error)
    with pytest.raises(ValueError, match="bench times the OpenCL backend"):
        volrender.Renderer(backend="reference").bench(volrender.load(procedural="sphere:8"))


@pytest.mark.parametrize("backend", ["opencl", "reference"])
def test_ctrl_c_raises_keyboard_interrupt(backend, device, reference):
    """SIGINT during a long render stops it between tiles (reference: rows) with
    KeyboardInterrupt, well before it would end; the renderer renders again afterwards."""
    r = device if backend == "opencl" else reference
    v = volrender.load(procedural="marschner-lobb:48")
    opts = dict(dt=0.002, shadows="rays", shadow_dt=0.01, light_offset=(5, 0, 0))
    small = 32 if backend == "reference" else 256
    r.render(v, width=small, height=small, **opts)  # compiles; its time estimates a tile's
    t0 = time.perf_counter()
    r.render(v, width=small, height=small, **opts)
    tile = time.perf_counter() - t0
    n = 1024 if backend == "opencl" else 4 * small  # 16 tiles' worth of work
    timer = threading.Timer(min(0.2, 2 * tile), lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        r.render(v, width=n, height=n, **opts)
    took = time.perf_counter() - t0
    timer.join()
    assert took < 8 * tile + 0.5, (took, tile)  # the whole render would take about 16 tiles
    assert r.render(v, width=16, height=16)[..., 3].max() > 0


def test_gil_released_while_rendering(device):
    """Another Python thread runs while one renders: it gets a good share of the spins it makes
    alone (with the GIL held it would make none until the render returns)."""
    v = volrender.load(procedural="marschner-lobb:48")
    device.render(v, width=64, height=64, dt=0.002)  # compiled

    def spin(seconds):
        n, end = 0, time.perf_counter() + seconds
        while time.perf_counter() < end:
            n += 1
        return n

    rate = spin(0.1) / 0.1
    done = threading.Event()
    took = []

    def work():
        t0 = time.perf_counter()
        device.render(v, width=512, height=512, dt=0.002)
        took.append(time.perf_counter() - t0)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    spins = 0
    while not done.is_set():
        spins += 1
        time.perf_counter()  # the same work per spin as in spin()
    t.join()
    assert took[0] > 0.2, "the render was too short to tell"
    assert spins > 0.05 * rate * took[0], (spins, rate, took)

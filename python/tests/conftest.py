"""Fixtures of the Python module's tests: the renderers (kept for the whole session, as a user's
loop keeps one), the CLI executable of the same build (VOLRENDER_EXE, else <build>/volrender beside
<build>/python/volrender) and a runner for it."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import volrender


def _cli_path():
    exe = os.environ.get("VOLRENDER_EXE")
    if exe:
        return pathlib.Path(exe)
    return pathlib.Path(volrender.__file__).resolve().parents[2] / "volrender"


@pytest.fixture(scope="session")
def cli():
    exe = _cli_path()
    if not exe.exists():
        pytest.fail(f"no volrender executable at {exe}: set VOLRENDER_EXE")

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"volrender {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def device():
    return volrender.Renderer()


@pytest.fixture(scope="session")
def reference():
    return volrender.Renderer(backend="reference")


def field(shape=(6, 10, 16), seed=3):
    """An integer-valued field in [0, 100] indexed [z, y, x] (every dtype holds it exactly)."""
    z, y, x = np.meshgrid(*[np.linspace(-1, 1, n) for n in shape], indexing="ij")
    r = np.sqrt(x * x + 0.5 * y * y + 2 * z * z)
    noise = np.random.default_rng(seed).integers(0, 10, size=shape)
    return np.clip(np.round(100 * np.exp(-2 * r * r)) - noise, 0, 100).astype(np.float32)

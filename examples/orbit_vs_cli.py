"""A 36-frame orbit from Python against the CLI's `render --frames 36` of the same volume: times
both and checks that every frame's PNG is byte-identical.

    PYTHONPATH=build/python /usr/bin/python3 examples/orbit_vs_cli.py build/volrender
"""
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import volrender

cli = sys.argv[1] if len(sys.argv) > 1 else "volrender"
out = pathlib.Path(tempfile.mkdtemp(prefix="orbit-"))
z, y, x = np.meshgrid(np.linspace(-1, 1, 48), np.linspace(-1, 1, 64), np.linspace(-1.5, 1.5, 96), indexing="ij")
ring = np.exp(-((np.hypot(x / 1.5, y) - 0.6) ** 2 + z**2) / 0.05).astype(np.float32)
ring.tofile(out / "ring.raw")  # C order [z, y, x]: x fastest, as --dims X,Y,Z reads it
opts = dict(colormap="magma", opacity_points=[(0, 0), (0.4, 0.05), (1, 0.8)], headlight=True, elevation=30,
            width=256, height=256)
flags = ["--colormap", "magma", "--opacity-points", "0:0,0.4:0.05,1:0.8", "--headlight", "--elevation", "30",
         "--width", "256", "--height", "256"]

t0 = time.perf_counter()
subprocess.run([cli, "render", "--volume", out / "ring.raw", "--dims", "96,64,48", "--dtype", "float32", *flags,
                "--frames", "36", "--orbit", "360", "--out", out / "cli.png"], check=True, capture_output=True)
cli_s = time.perf_counter() - t0

t0 = time.perf_counter()
r = volrender.Renderer()
v = volrender.Volume(ring)
for i in range(36):  # --frames N turns the azimuth by orbit * i / N and seeds frame i
    volrender.save(r.render(v, azimuth=10 * i, frame=i, **opts), out / f"py_{i:04d}.png")
py_s = time.perf_counter() - t0

same = all((out / f"py_{i:04d}.png").read_bytes() == (out / f"cli_{i:04d}.png").read_bytes() for i in range(36))
print(f"CLI --frames 36: {cli_s:.2f} s; Python (Renderer, Volume, 36 render + save): {py_s:.2f} s; "
      f"identical PNGs: {same}; counters {r.counters}; frames in {out}")
sys.exit(0 if same else 1)

"""volrender from Python: an analytic NumPy field, a volume file, and a timed 36-frame orbit.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_render.py [OUT_DIR]   # the build's module
    python examples/python_render.py [OUT_DIR]                                     # after `pip install .`

Shows the images with matplotlib when it is installed, and writes them as PNGs to OUT_DIR
(default: the working directory) either way.
"""
import pathlib
import sys
import time

import numpy as np

import volrender

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
data = pathlib.Path(__file__).resolve().parent.parent / "data"

# An analytic field, indexed [z, y, x] like any C-ordered NumPy volume: a ring (torus) around
# the z axis, longer in x than in y, with spacing (x, y, z) as on the command line.
z, y, x = np.meshgrid(np.linspace(-1, 1, 48), np.linspace(-1, 1, 64), np.linspace(-1.5, 1.5, 96), indexing="ij")
ring = np.exp(-((np.hypot(x / 1.5, y) - 0.6) ** 2 + z**2) / 0.05).astype(np.float32)
field = volrender.Volume(ring, spacing=(1, 1, 1))

r = volrender.Renderer()  # the first GPU, else the CPU (PoCL); backend="reference" for the C++ reference
print("device:", r.device)
a = r.render(field, colormap="magma", opacity_points=[(0, 0), (0.4, 0.05), (1, 0.8)], headlight=True,
             elevation=30, width=384, height=256)
b = r.render(volrender.load(data / "vtk-data" / "HeadMRVolume.mhd"), blend="mip", colormap="gray",
             opacity_points=[(0, 1), (1, 1)], azimuth=90, width=256, height=256)
volrender.save(a, out / "ring.png")
volrender.save(b, out / "head_mip.png")

# A 36-frame orbit: the volume is uploaded and the kernel compiled once, as with --frames 36.
t0 = time.perf_counter()
frames = [r.render(field, colormap="magma", opacity_points=[(0, 0), (0.4, 0.05), (1, 0.8)], headlight=True,
                   elevation=30, azimuth=10 * i, frame=i, width=256, height=256) for i in range(36)]
took = time.perf_counter() - t0
print(f"36-frame orbit at 256x256: {took:.2f} s ({1000 * took / 36:.1f} ms a frame); counters: {r.counters}")

try:
    import matplotlib.pyplot as plt
except ImportError:
    print(f"(matplotlib not installed: images written to {out})")
else:
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, img, title in zip(axes, (a, b, frames[9]), ("NumPy ring", "HeadMRVolume MIP", "orbit frame 9")):
        ax.imshow(img.display())  # over the background, gamma-encoded as the PNG
        ax.set_title(title)
        ax.axis("off")
    plt.show()

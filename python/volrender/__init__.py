"""volrender: render NumPy volumes with volrender's OpenCL ray-caster (or its scalar reference).

Keyword arguments are the CLI's long flags with underscores (``blend="mip"``,
``light_offset=(5, 0, 0)``, ``opacity_points=[(0, 0), (1, 0.8)]``); a ``scene`` is a dict or a
JSON path with the keys of ``volrender render --scene``. Arrays are indexed ``[z, y, x]`` (C order:
x fastest, the volume's own storage order); spacing and origin are (x, y, z) as on the command
line. Errors raise volrender.Error subclasses carrying the CLI's one-line messages. See
docs/python.md.
"""
import os as _os

import numpy as _np

from ._volrender import (  # noqa: F401
    DeviceLimitError,
    Error,
    InputError,
    KernelBuildError,
    NoDeviceError,
    Volume,
    __version__,
    devices,
)
from . import _volrender

__all__ = ["view", "devices", "load", "Volume", "Renderer", "Image", "save", "save_depth", "compare", "Error", "InputError",
           "NoDeviceError", "KernelBuildError", "DeviceLimitError"]

_DEFAULT_ENCODE = {"gamma": 2.2, "background": (0.0, 0.0, 0.0), "alpha": False, "bit_depth": 8, "exr_type": "half"}


class Image(_np.ndarray):
    """A render: (H, W, 4) float32 premultiplied linear RGBA, row 0 at the top.

    ``encode`` holds the render's gamma, background and alpha options: save() and Jupyter's
    display (``_repr_png_``) encode the image with them unless told otherwise. ``depth`` is the
    render's (H, W) float32 depth (docs/conventions.md "Depth": world units along the ray, +inf where
    nothing), row 0 at the top, when it was rendered with depth=True, else None.
    """

    def __new__(cls, pixels, encode=None, depth=None):
        obj = _np.asarray(pixels).view(cls)
        obj.encode = dict(encode or _DEFAULT_ENCODE)
        obj.depth = depth
        return obj

    def __array_finalize__(self, obj):
        self.encode = dict(getattr(obj, "encode", None) or _DEFAULT_ENCODE)
        # Slices, copies and arithmetic carry no depth: a derived array need not hold the same
        # pixels in the same places (a flip keeps the shape), so its depth could be wrong.
        self.depth = None

    def _repr_png_(self):
        if self.ndim != 3 or self.shape[2] != 4:
            return None  # a slice of an image: no picture, the array's text
        return _volrender._encode(_np.asarray(self), self.encode, "png")

    def display(self):
        """(H, W, 3) float32 in [0, 1] as the PNG shows it (over the background, gamma-encoded):
        what matplotlib's imshow wants."""
        rgba = _np.asarray(self, dtype=_np.float32)
        enc = self.encode
        rgb = rgba[..., :3] + (1.0 - rgba[..., 3:4]) * _np.asarray(enc["background"], dtype=_np.float32)
        return _np.clip(rgb, 0.0, 1.0) ** _np.float32(1.0 / enc["gamma"])


def load(path=None, **file_options):
    """A volume file (.bin, .nrrd/.nhdr, .mhd/.mha, .vtk, raw with dims=, dtype=) or, without a
    path, procedural="NAME[:N]" (neither: the CLI's default scene); file_options are the CLI's volume options
    (range=(lo, hi), nan_as=, world="physical", dims=, dtype=, endian=, spacing=, header_bytes=,
    max_voxels=, seed=, channel=["temperature=t.nrrd"] or, for a .vdb, channel=["temperature"]),
    mapped and placed as the CLI does; Volume.channels() returns the channels (docs/media.md)."""
    return _volrender._load(path, file_options)


class Renderer(_volrender.Renderer):
    """A device (platform, device: index or name substring, as --platform/--device; the
    VOLRENDER_PLATFORM/VOLRENDER_DEVICE variables and the default rule as the CLI) or
    backend="reference". Keeps the device, the last uploaded volume and the compiled kernels from
    call to call; ``counters`` says how often it prepared a volume or compiled a program."""

    def render(self, volume, scene=None, /, *, depth=False, **options):
        """Renders a Volume; options are render's long flags with underscores (not volume input,
        outputs, frames, orbit or sequence). Returns an Image (H, W, 4); with depth=True its
        ``depth`` is the (H, W) depth that ``render --depth`` writes (else None: no depth is
        computed). The GIL is released while rendering; Ctrl-C raises KeyboardInterrupt between
        tiles."""
        pixels, encode, z = self._render(volume, scene, options, depth)
        return Image(pixels, encode, z)

    def bench(self, volume, scene=None, /, **options):
        """``volrender bench --json``'s object: render options plus runs=, warmup=,
        reference_runs=, no_reference=."""
        return self._bench(volume, scene, options)


def compare(volume, scene=None, /, **options):
    """``volrender compare``'s keys as a dict (within_tolerance a bool): the scene on the device
    (platform=, device=) and on the reference; tolerance=(max_abs, max_frac_over_1_255); diff=PATH
    writes `compare --diff`'s heat map."""
    return _volrender._compare(volume, scene, options)


def save(image, path, gamma=None, background=None, alpha=None, bit_depth=None, exr_type=None):
    """Writes .png, .pfm or .exr with the CLI's bytes (an .exr has a Z channel when the image
    has ``depth``); the options default to the render's own (an Image's ``encode``), else 2.2,
    (0, 0, 0), False, 8 and "half"."""
    encode = dict(getattr(image, "encode", None) or _DEFAULT_ENCODE)
    for key, value in (("gamma", gamma), ("background", background), ("alpha", alpha), ("bit_depth", bit_depth),
                       ("exr_type", exr_type)):
        if value is not None:
            encode[key] = value
    _volrender._save(_np.asarray(image), _os.fspath(path), encode, getattr(image, "depth", None))


def save_depth(image, path):
    """Writes an Image's ``depth`` (render(..., depth=True)) as the one-channel float32 .pfm that
    ``render --depth`` writes."""
    _volrender._save_depth(_np.asarray(image), _os.fspath(path), getattr(image, "depth", None))


class ViewHandle:
    """A running viewer (volrender.view()): ``url``, ``stop()``; Jupyter shows it inline."""

    def __init__(self, viewer, url):
        self.viewer, self.url = viewer, url

    def _repr_html_(self):
        import html

        return (f'<iframe src="{html.escape(self.url, quote=True)}" width="100%" height="640" '
                f'style="border: 0" title="volrender viewer"></iframe>')

    def __repr__(self):
        return f"<volrender viewer at {self.url}>"

    def stop(self):
        self.viewer.stop()
        srv = self.viewer.server
        loop = getattr(self.viewer, "_thread_loop", None)
        if loop is not None:
            import asyncio

            asyncio.run_coroutine_threadsafe(srv.stop(), loop)


def view(volume=None, /, *, host="127.0.0.1", port=8765, out_dir=".", target_ms=35.0, still_ms=300.0,
         platform=None, device=None, backend="opencl", **options):
    """The browser viewer (docs/viewer.md) in a background thread: ``volume`` is a Volume, a file
    path or None (the default scene); options are Renderer.render's keywords. Returns a
    ViewHandle whose ``url`` a browser opens; in Jupyter it shows inline. Needs the ``view``
    extra: ``pip install .[view]``."""
    from ._viewer_app import Viewer

    render = {k.replace("_", "-"): v for k, v in options.items()}
    volume_options, vol = {}, None
    if isinstance(volume, (str, _os.PathLike)):
        volume_options["volume"] = _os.fspath(volume)
    elif volume is not None:
        vol = volume
    v = Viewer(volume_options, render, out_dir=out_dir, target_ms=target_ms, still_ms=still_ms, platform=platform,
               device=device, backend=backend, volume=vol)
    return ViewHandle(v, v.start_thread(host=host, port=port))

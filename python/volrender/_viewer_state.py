"""The viewer's state as a scene: no trame here, so the mapping is unit-tested without a browser.

The state is a dict of the render command's long option names (``"blend"``, ``"light-offset"``,
``"clip"``) to JSON values, as `volrender render --dump-scene` writes them; every change goes
through the CLI's own parser and checks (``_volrender._dump_scene``) before it is kept, so a
value the CLI refuses is refused here with the CLI's message and the last good state stays. The
controls are generated from the CLI's option table (``_volrender._option_table``): an option
added to the CLI later appears in the viewer without viewer code. See docs/viewer.md.
"""
import json
import math
import re

import numpy as np

from . import _volrender

# Options the browser may not set: paths the server would read or write (--tf, outputs), the
# volume's source and layout (fixed at launch; --range is the one volume option a client may
# change), the run's outputs, and what the viewer sets itself (the size follows the view; the
# device is chosen by its own control, which makes a new Renderer).
_CLIENT_DENIED = {"tf", "width", "height", "backend", "platform", "device"}
_CLIENT_VOLUME = {"range"}
# Camera options the mouse drives (they are still scene keys, saved and replayed).
CAMERA_KEYS = ("azimuth", "elevation", "distance", "look-at", "camera-pos", "report-camera", "up")

_ELEVATION_LIMIT = 89.0  # vtkCamera::Elevation past 90 degrees flips the view over the up vector


def option_table():
    """The render command's options: name, group (volume, device, render, scene, run), help,
    default, type (CLI11's, with a choice list as ``TEXT:{a,b}``), flag, expected, items."""
    if not hasattr(option_table, "_cache"):
        option_table._cache = _volrender._option_table()
    return option_table._cache


def choices(option):
    """The values a choice option takes (CLI11's IsMember list in its type name), else None."""
    m = re.search(r"\{([^{}]*)\}", option["type"])
    if m:
        return [c.strip() for c in m.group(1).split(",") if c.strip()]
    # --colormap has no IsMember check (its names are parsed by the preset loader); its help
    # lists them as "preset colours: a|b|c; ...".
    m = re.search(r"preset colours: ([\w|-]+)", option["help"])
    return m.group(1).split("|") if m else None


def control_kind(option):
    """How the browser shows an option: flag, choice, vec3, list, int, float or text."""
    if option["flag"]:
        return "flag"
    if choices(option):
        return "choice"
    if option["delimiter"] == "," and option["expected"] == 3:
        return "vec3"
    if option["items"] > 1 or option["expected"] > 1:
        return "list"
    t = option["type"].split(":")[0]
    return {"INT": "int", "UINT": "int", "FLOAT": "float"}.get(t, "text")


def client_options():
    """The options a client may change, in the CLI's order: every render option but those the
    viewer sets itself or that name a path, and --range."""
    return [o for o in option_table()
            if (o["group"] == "render" and o["name"] not in _CLIENT_DENIED) or o["name"] in _CLIENT_VOLUME]


class Refused(ValueError):
    """A client value the viewer does not take; the message is shown in the browser."""


def _check_value(name, value, depth=0):
    """Type and finiteness of a JSON value from the client (numbers, strings, booleans, lists)."""
    if isinstance(value, bool) or isinstance(value, str):
        if isinstance(value, str) and len(value) > 4096:
            raise Refused(f"{name}: value too long")
        return
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise Refused(f"{name}: {value!r} is not a finite number")
        return
    if isinstance(value, (list, tuple)) and depth < 2 and len(value) <= 256:
        for item in value:
            _check_value(name, item, depth + 1)
        return
    raise Refused(f"{name}: a {type(value).__name__} is not a value this option takes")


def fitted_distance(volume, fov_degrees, width, height):
    """host/scene/camera.cpp fitted_distance(): the default camera's distance from the box centre."""
    size = np.asarray(volume.box_max, dtype=np.float64) - np.asarray(volume.box_min, dtype=np.float64)
    radius = 0.5 * float(np.linalg.norm(size))
    half_v = 0.5 * math.radians(fov_degrees)
    half_h = math.atan(math.tan(half_v) * width / height)
    half = min(half_v, half_h)
    return radius / math.sin(half) if radius > 0 else 1.0


class ViewerState:
    """The scene the viewer shows: the launch's volume options (fixed) and the render options."""

    def __init__(self, volume_options=None, render_options=None):
        self.volume_options = dict(volume_options or {})  # CLI long names -> values
        self.options = {}
        self._volume = None
        for name, value in (render_options or {}).items():
            self.options[name] = value
        self.check()  # the launch's options: the CLI's message on bad input
        if not any(k in self.options for k in ("camera-pos", "report-camera", "azimuth", "elevation", "distance")):
            # The default camera is on -z looking at the box centre; the orbit starts on +z, so
            # azimuth 180 is the same view, and the mouse can turn it from there.
            self.options["azimuth"] = 180.0
        self.launch = dict(self.options)

    # ---- the scene
    def set_volume(self, volume):
        self._volume = volume

    def scene(self):
        """Volume and render options: a dict `_dump_scene` and `render --scene` take."""
        s = dict(self.volume_options)
        s.update(self.options)
        return s

    def render_scene(self, width, height):
        """The render options Renderer.render takes, at this size."""
        s = {k: v for k, v in self.options.items()}
        s["width"], s["height"] = int(width), int(height)
        return s

    def dump(self, width=None, height=None):
        """`render --dump-scene`'s JSON text for this view (at this size)."""
        s = self.scene()
        if width:
            s["width"], s["height"] = int(width), int(height)
        return _volrender._dump_scene(s, self._volume)

    def check(self, options=None, volume_options=None):
        """Raises volrender.Error (the CLI's message) when the CLI would refuse the scene."""
        s = dict(self.volume_options if volume_options is None else volume_options)
        s.update(self.options if options is None else options)
        _volrender._dump_scene(s, self._volume if volume_options is None else None)

    def set(self, name, value):
        """A client's change: kept if the CLI takes it, else Refused with the reason; returns
        whether the volume must be reloaded (--range)."""
        allowed = {o["name"]: o for o in client_options()}
        if not isinstance(name, str) or name not in allowed:
            raise Refused(f"unknown option {name!r}")
        _check_value(name, value)
        if name in _CLIENT_VOLUME:
            vo = dict(self.volume_options)
            if value in (None, "", []):
                vo.pop(name, None)
            else:
                vo[name] = value
            try:
                self.check(volume_options=vo)
            except _volrender.Error as e:
                raise Refused(str(e)) from None
            changed = vo != self.volume_options
            self.volume_options = vo
            return changed
        opts = dict(self.options)
        if value is None or value == "" or value == [] or (allowed[name]["flag"] and value is False):
            opts.pop(name, None)  # the default
        else:
            opts[name] = value
        try:
            self.check(options=opts)
        except _volrender.Error as e:
            raise Refused(str(e)) from None
        self.options = opts
        return False

    # ---- the mouse (vtkCamera-style orbit of the look-at point, as --azimuth/--elevation)
    def _to_orbit(self):
        for k in ("camera-pos", "report-camera"):
            self.options.pop(k, None)
        self.options.setdefault("azimuth", 180.0)

    def orbit(self, d_azimuth, d_elevation):
        self._to_orbit()
        az = (float(self.options.get("azimuth", 0.0)) + d_azimuth) % 360.0
        el = float(self.options.get("elevation", 0.0)) + d_elevation
        self.options["azimuth"] = round(az, 4)
        self.options["elevation"] = round(max(-_ELEVATION_LIMIT, min(_ELEVATION_LIMIT, el)), 4)

    def distance(self, width, height):
        if "distance" in self.options:
            return float(self.options["distance"])
        return fitted_distance(self._volume, float(self.options.get("fov", 30.0)), width, height)

    def zoom(self, factor, width, height):
        """Distance times factor (> 1: farther)."""
        self._to_orbit()
        self.options["distance"] = round(self.distance(width, height) * float(factor), 6)

    def _basis(self):
        """Camera right and up vectors of the orbit (camera.cpp make_camera())."""
        up = np.asarray(self.options.get("up", (0.0, 1.0, 0.0)), dtype=np.float64)
        up /= np.linalg.norm(up)

        def rotate(v, k, deg):
            a = math.radians(deg)
            return v * math.cos(a) + np.cross(k, v) * math.sin(a) + k * np.dot(k, v) * (1 - math.cos(a))

        offset = rotate(np.array([0.0, 0.0, 1.0]), up, float(self.options.get("azimuth", 0.0)))
        right = np.cross(-offset, up)
        right /= np.linalg.norm(right)
        offset = rotate(offset, -right, float(self.options.get("elevation", 0.0)))
        view_up = np.cross(right, -offset)
        return right, view_up / np.linalg.norm(view_up)

    def pan(self, dx, dy, width, height):
        """Moves the look-at point by (dx, dy) pixels of a (width, height) view."""
        self._to_orbit()
        right, up = self._basis()
        d = self.distance(width, height)
        scale = 2.0 * d * math.tan(0.5 * math.radians(float(self.options.get("fov", 30.0)))) / height
        centre = 0.5 * (np.asarray(self._volume.box_min) + np.asarray(self._volume.box_max))
        look = np.asarray(self.options.get("look-at", centre), dtype=np.float64)
        look = look - right * dx * scale + up * dy * scale
        self.options["look-at"] = [round(float(v), 6) for v in look]

    def reset_view(self):
        for k in CAMERA_KEYS:
            self.options.pop(k, None)
        for k in CAMERA_KEYS:
            if k in self.launch:
                self.options[k] = self.launch[k]


def histogram(volume, bins=64):
    """log10(1 + count) of the mapped densities in [0, 1], scaled to [0, 1]: the TF editor's backdrop."""
    d = volume.densities().ravel()
    counts, _ = np.histogram(d[np.isfinite(d)], bins=bins, range=(0.0, 1.0))
    h = np.log10(1.0 + counts.astype(np.float64))
    top = float(h.max()) or 1.0
    return [round(float(v) / top, 4) for v in h]


def parse_opacity_points(text):
    """"D:A,D:A" (--opacity-points) -> [[d, a], ...]; the default ramp when empty."""
    if not text:
        return [[0.0, 0.0], [1.0, 1.0]]
    if isinstance(text, list):
        text = ",".join(str(t) for t in text)
    pts = []
    for part in str(text).split(","):
        d, a = part.split(":")
        pts.append([float(d), float(a)])
    return pts


def format_opacity_points(points):
    """[[d, a], ...] -> "D:A,..." sorted by density, each finite and in [0, 1] (else Refused)."""
    if not isinstance(points, list) or not points or len(points) > 64:
        raise Refused("opacity-points: expected 1 to 64 points")
    out = []
    for p in points:
        if not isinstance(p, (list, tuple)) or len(p) != 2:
            raise Refused("opacity-points: each point is [density, opacity]")
        for v in p:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not 0 <= v <= 1:
                raise Refused(f"opacity-points: {v!r} is not a number in [0, 1]")
        out.append((float(p[0]), float(p[1])))
    out.sort()
    return ",".join(f"{d:.4g}:{a:.4g}" for d, a in out)


def scene_json(state, width, height):
    """The saved scene as a dict (what `render --scene` reads)."""
    return json.loads(state.dump(width, height))

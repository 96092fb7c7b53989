"""The browser viewer: a trame app over volrender.Renderer (docs/viewer.md).

trame serves the page and its WebSocket (no server code of ours); trame-rca carries the frames.
One render thread renders the newest state only: every change bumps a generation, a frame whose
generation is no longer the newest when it finishes is dropped, so no stale frames queue up.
While the state changes, frames are rendered at a reduced size chosen to hold the target frame
time and sent as JPEG; once nothing has changed for `still_ms`, a full-size frame is rendered
and sent as the PNG the CLI writes for that scene (`volrender._volrender._encode`, the CLI's
bytes).
"""
import asyncio
import base64
import io
import math
import os
import secrets
import socket
import tempfile
import threading
import time

import numpy as np

import volrender
from volrender import _volrender
from volrender import _viewer_state as vs

DEFAULT_PORT = 8765  # docs/viewer.md; the next free one when taken
AREA = "volrender_view"


def free_port(host, port, tries=50):
    """`port` when it is free on host, else the next free one."""
    for p in range(port, port + tries):
        with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((host, p))
                return p
            except OSError:
                continue
    raise OSError(f"no free port in {port}..{port + tries - 1} on {host}")


def is_loopback(host):
    return host in ("127.0.0.1", "localhost", "::1")


class _Area:
    """trame-rca's area adapter (the StreamManager's view of one remote controlled area)."""

    def __init__(self, viewer):
        self.area_name = AREA
        self.streamer = None
        self.viewer = viewer

    def set_streamer(self, streamer):
        self.streamer = streamer

    def update_size(self, _origin, size):
        try:
            w, h = int(size.get("w", 300)), int(size.get("h", 300))
        except (TypeError, ValueError):
            return
        self.viewer.resize(w, h)

    def on_interaction(self, _origin, event):
        if isinstance(event, dict):
            self.viewer.mouse(event)

    def reset(self):
        pass

    def video_codecs(self):
        return []

    def negotiate_video(self, _codecs):
        return {"error": "not-a-video-stream"}

    def push(self, content, meta):
        if self.streamer is not None:
            self.streamer.push_content(self.area_name, meta, content)


def _jpeg(rgb, quality):
    from PIL import Image as PILImage

    buf = io.BytesIO()
    PILImage.fromarray(rgb).save(buf, "JPEG", quality=quality)
    return buf.getvalue()


def _svg(tag):
    """An SVG element for the TF editor (trame's html module has <svg> but not its children,
    and its elements do not declare mousemove/dblclick)."""
    from trame_client.widgets.core import HtmlElement

    class Element(HtmlElement):
        def __init__(self, children=None, **kwargs):
            super().__init__(tag, children, **kwargs)
            self.props += ["x", "y", "width", "height", "fill", "points", "stroke", ("stroke_width", "stroke-width"),
                           "cx", "cy", "r"]
            self.events += ["mousemove", "dblclick", "mousedown", "mouseup", "mouseleave"]

    return Element


def _data_url(png):
    return "data:image/png;base64," + base64.b64encode(png).decode()


class Viewer:
    def __init__(self, volume_options=None, render_options=None, sequence=None, out_dir=".", target_ms=35.0,
                 still_ms=300, platform=None, device=None, backend="opencl", max_size=2048, name="volrender",
                 volume=None):
        from trame.app import get_server

        self.out_dir = os.path.abspath(out_dir)
        self.target_ms = float(target_ms)
        self.still_ms = float(still_ms)
        self.max_size = int(max_size)
        self.state_model = vs.ViewerState(volume_options, render_options)
        self.sequence = list(sequence or [])
        self.volumes = [volume] if volume is not None else []
        if volume is None:
            self._load_volumes()
        self.step = 0
        if self.sequence:  # the scene names the step's file and the sequence's window
            self.state_model.volume_options["volume"] = self.sequence[0]
            if self.window:
                self.state_model.volume_options["range"] = list(self.window)
        self.state_model.set_volume(self.volume)
        self.renderer = volrender.Renderer(platform=platform, device=device, backend=backend)
        self.state_model.check()  # with the volume: the render's own checks (--dt, the camera, ...)
        self._device_choice = self._current_device_choice(backend, platform, device)
        self.size = (768, 768)
        self.scale = 0.5
        self.gen = 0
        self.done_gen = -1  # the generation the last interactive frame showed
        self.still_gen = -1  # ... and the last still frame
        self.released_gen = -1  # the generation a drag ended on (its still frame starts at once)
        self.compare_gen = -1
        self.last_event = 0.0
        self.last_still = None  # (generation, Image, png bytes, (w, h))
        self.frames = {"interactive": 0, "still": 0, "dropped": 0}
        self._cond = threading.Condition()
        self._running = True
        self._drag = None
        self._interactive = True
        self.server = get_server(name, client_type="vue3")
        self.area = _Area(self)
        self._build_ui()
        self._thread = threading.Thread(target=self._render_loop, name="volrender-view-render", daemon=True)
        self._thread.start()

    # ---- volumes
    def _load_volumes(self):
        """The volume, or a sequence's volumes as `render --sequence` maps them: every file by
        one window, --range if given, else the union of the files' stored ranges (none when every
        file holds densities as stored; plan_sequence() in host/volume/load.cpp). Each file is
        read once here to find the window; the volumes of that read are kept where they are
        already mapped by it (the files whose own range is the window, or every file when there is
        no window), and the others are loaded with the window when their step is first shown
        (set_step): at start-up one read per file, not two (the files loaded for their ranges and
        then all loaded again)."""
        vo = self.state_model.volume_options
        kw = {k.replace("-", "_"): v for k, v in vo.items() if k not in ("volume",)}
        if not self.sequence:
            self.volumes = [volrender.load(vo.get("volume"), **kw)]
            return
        self._load_kw = kw
        if "range" in vo:
            self.window = tuple(float(x) for x in vo["range"])
            self.volumes = [None] * len(self.sequence)
            self._load_step(getattr(self, "step", 0))
            return
        scanned, lo, hi, all_stored = [], math.inf, -math.inf, True
        for p in self.sequence:
            v = volrender.load(p, **kw)
            if scanned and (v.dims != scanned[0].dims or v.source["spacing"] != scanned[0].source["spacing"]
                            or v.source["origin"] != scanned[0].source["origin"]):
                e = volrender.InputError(f"{p}: --sequence needs the first file's grid in every file (as in "
                                         f"{self.sequence[0]})")
                e.exit_code = 2
                raise e
            a, b = v.source["range"]
            lo, hi = min(lo, a), max(hi, b)
            all_stored = all_stored and v.source["mapping"] == "as stored"
            scanned.append(v)
        self.window = None if all_stored or not hi > lo else (lo, hi)
        if self.window is None:
            self.volumes = scanned
        else:
            # Mapped by the window already: a file whose stored range is the window (the same
            # (value - lo) / span in double, and the clamp changes nothing inside the range).
            self.volumes = [v if v.source["mapping"] != "as stored" and tuple(v.source["range"]) == self.window
                            else None for v in scanned]
        self._load_step(getattr(self, "step", 0))

    def _load_step(self, step):
        if self.volumes[step] is None:
            kw = dict(self._load_kw)
            if self.window is not None:
                kw["range"] = self.window
            self.volumes[step] = volrender.load(self.sequence[step], **kw)
        return self.volumes[step]

    def set_step(self, step):
        """Shows a sequence's step (its file loaded with the window on first use)."""
        volume = self._load_step(step) if self.sequence else self.volumes[step]
        with self._cond:
            self.step = step
            self.state_model.set_volume(volume)
            if self.sequence:
                self.state_model.volume_options["volume"] = self.sequence[step]
                if self.window:
                    self.state_model.volume_options["range"] = list(self.window)

    @property
    def volume(self):
        return self.volumes[min(getattr(self, "step", 0), len(self.volumes) - 1)]

    # ---- devices
    def _device_items(self):
        items = []
        try:
            for d in volrender.devices():
                items.append({"title": f"{d['platform']}: {d['name']}",
                              "value": f"{d['platform_index']}:{d['device_index']}"})
        except volrender.Error:
            pass
        items.append({"title": "reference (scalar C++)", "value": "reference"})
        return items

    def _current_device_choice(self, backend, platform, device):
        if backend == "reference":
            return "reference"
        d = self.renderer.device
        return f"{d['platform_index']}:{d['device_index']}" if d else "reference"

    def set_device(self, choice):
        if choice == self._device_choice:
            return
        valid = {i["value"] for i in self._device_items()}
        if choice not in valid:
            raise vs.Refused(f"unknown device {choice!r}")
        if choice == "reference":
            r = volrender.Renderer(backend="reference")
        else:
            p, d = choice.split(":")
            r = volrender.Renderer(platform=p, device=d)
        with self._cond:
            self.renderer = r
            self._device_choice = choice
        self._changed()

    # ---- state changes
    def _changed(self, interactive=True):
        with self._cond:
            self.gen += 1
            self.last_event = time.monotonic()
            self._interactive = interactive
            self._cond.notify_all()
        self._ui(compare_stale=True, state_gen=self.gen)

    def _camera_text(self):
        o = self.state_model.options
        return " ".join(f"{k} {o[k]}" for k in ("azimuth", "elevation", "distance", "look-at") if k in o)

    def _camera_options(self):
        """The camera's scene keys the mouse drives, as the frame shown was rendered with them."""
        o = self.state_model.options
        return {k: o[k] for k in vs.CAMERA_KEYS if k in o}

    def resize(self, w, h):
        w, h = max(16, min(self.max_size, w)), max(16, min(self.max_size, h))
        if (w, h) != self.size:
            self.size = (w, h)
            self._changed()
        elif self.still_gen != self.gen:
            self._changed()
        else:
            self._changed(interactive=False)  # a new client: resend the still frame

    def mouse(self, e):
        t = e.get("type", "")
        try:
            x, y = float(e.get("x", 0)), float(e.get("y", 0))
        except (TypeError, ValueError):
            return
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        w, h = self.size
        if t.endswith("ButtonPress"):
            pan = t.startswith(("Middle", "Right")) or e.get("shiftKey")
            self._drag = ("pan" if pan else "orbit", x, y)
            return
        if t.endswith("ButtonRelease"):
            with self._cond:
                # The release ends the drag: the still frame follows it without the idle delay
                # (--still-ms is for changes with no end event: the wheel, sliders, fields).
                if self._drag is not None:
                    self.released_gen = self.gen
                self._drag = None
                self.last_event = time.monotonic()
                self._cond.notify_all()
            return
        if t == "MouseMove" and self._drag:
            mode, x0, y0 = self._drag
            self._drag = (mode, x, y)
            dx, dy = x - x0, y - y0
            if mode == "orbit":
                # A drag across the view turns the camera by 180 degrees.
                self.state_model.orbit(-180.0 * dx / w, -180.0 * dy / h)
            else:
                self.state_model.pan(dx, dy, w, h)
            self._changed()
        elif t in ("MouseWheel", "StartMouseWheel"):
            try:
                spin = float(e.get("spinY", 0))
            except (TypeError, ValueError):
                return
            if math.isfinite(spin) and spin:
                self.state_model.zoom(1.1 ** max(-5.0, min(5.0, spin)), w, h)
                self._changed()

    # ---- rendering (one thread: the newest state only)
    def _render_loop(self):
        while self._running:
            with self._cond:
                while self._running:
                    now = time.monotonic()
                    if (self.gen != self.done_gen and self.gen != self.still_gen and self._interactive
                            and self.released_gen != self.gen):  # (a released drag's next frame is the still one)
                        mode = "interactive"
                        break
                    if self.gen != self.still_gen:
                        wait = self.last_event + self.still_ms / 1000.0 - now
                        # No full-size frame while a button is held (a pause in a drag is not
                        # the end of it): it could not be interrupted, and the next move would
                        # wait for it. A lost release still gets one after 2 s.
                        if self._drag is not None:
                            wait = max(wait, self.last_event + 2.0 - now)
                        elif self.released_gen == self.gen:
                            wait = 0.0
                        if wait <= 0 or not self._interactive:
                            mode = "still"
                            break
                        self._cond.wait(wait)
                    elif self.compare_on and self.compare_gen != self.gen and self.last_still:
                        mode = "compare"
                        break
                    else:
                        self._cond.wait()
                if not self._running:
                    return
                gen = self.gen
                scene = self.state_model.render_scene(*self.size)
                camera = self._camera_options()
                volume, renderer = self.volume, self.renderer
                w, h = self.size
            try:
                if mode == "compare":
                    self._compare(gen, volume, scene)
                    continue
                if mode == "interactive":
                    scene["width"] = max(16, int(w * self.scale))
                    scene["height"] = max(16, int(h * self.scale))
                else:
                    self._ui(still_started=gen)  # (the tests' way to know a full-size frame is in flight)
                t0 = time.perf_counter()
                img = renderer.render(volume, scene)
                frame_ms = 1000.0 * (time.perf_counter() - t0)
                times = renderer.last_times
                if mode == "interactive":
                    # Next size: what holds the target frame time (time ~ pixels).
                    f = math.sqrt(self.target_ms / max(frame_ms, 1.0))
                    self.scale = max(0.1, min(1.0, self.scale * max(0.5, min(2.0, f))))
                    content = _jpeg((img.display() * 255.0 + 0.5).astype(np.uint8), 60)
                    meta_type = "image/jpeg"
                else:
                    content = _volrender._encode(np.asarray(img), img.encode, "png")
                    meta_type = "image/png"
                with self._cond:
                    if gen != self.gen:  # newer state exists: drop this frame
                        self.frames["dropped"] += 1
                        continue
                    if mode == "interactive":
                        self.done_gen = gen
                    else:
                        self.still_gen = gen
                        self.done_gen = gen
                        self.last_still = (gen, img, content, (w, h))
                    self.frames[mode] += 1
                meta = dict(type=meta_type, codec="", w=img.shape[1], h=img.shape[0], st=int(time.time() * 1000),
                            key="key", quality=100 if mode == "still" else 60)
                samples = times.get("primary_samples", 0) + times.get("shadow_samples", 0)
                kernel_ms = times.get("kernel_ms", 0.0)
                self._ui(push=(content, meta), frame_ms=round(frame_ms, 1), kernel_ms=round(kernel_ms, 1),
                         samples_per_s=f"{samples / (kernel_ms / 1000.0):.3g}" if kernel_ms > 0 else "-",
                         frame_kind=f"{mode} {img.shape[1]}x{img.shape[0]}", frame_gen=gen,
                         still=mode == "still", device_name=self._device_name(renderer), view_w=w, view_h=h,
                         camera=self._camera_text(), camera_options=camera)
            except volrender.Error as e:
                with self._cond:
                    # Shown once; the last good frame stays. Mark it done so it is not retried.
                    if mode == "interactive":
                        self.done_gen = gen
                    else:
                        self.still_gen = self.done_gen = gen
                self._ui(error=str(e))
            except Exception as e:  # noqa: BLE001 -- keep serving, show what happened
                with self._cond:
                    self.still_gen = self.done_gen = gen
                self._ui(error=f"{type(e).__name__}: {e}")

    def _device_name(self, r):
        d = r.device
        return d["name"] if d else "reference (scalar C++)"

    def _compare(self, gen, volume, scene):
        """compare's numbers and --diff heat map, and the reference frame, for the still view."""
        self.compare_gen = gen
        if self.renderer.device is None:
            self._ui(compare_error="compare needs a device: choose one (not the reference)")
            return
        d = self.renderer.device
        with tempfile.TemporaryDirectory() as tmp:
            diff = os.path.join(tmp, "diff.png")
            report = volrender.compare(volume, scene, platform=str(d["platform_index"]),
                                       device=str(d["device_index"]), diff=diff)
            with open(diff, "rb") as f:
                diff_png = f.read()
        ref = volrender.Renderer(backend="reference").render(volume, scene)
        ref_png = _volrender._encode(np.asarray(ref), ref.encode, "png")
        if gen != self.gen:
            return
        keys = ("max_abs_error", "mean_abs_error", "alpha_max_abs_error", "within_tolerance")
        numbers = {k: report[k] for k in report if k in keys or "error" in k or "tolerance" in k}
        self._ui(compare_ref=_data_url(ref_png), compare_diff=_data_url(diff_png),
                 compare_dev=_data_url(self.last_still[2]), compare_numbers=numbers, compare_stale=False,
                 compare_error="")

    # ---- the UI thread (asyncio loop): state changes and pushes
    def _ui(self, push=None, **values):
        loop = self._loop
        if loop is None:
            return

        def apply():
            if push is not None:
                self.area.push(*push)
            if values:
                with self.server.state:
                    for k, v in values.items():
                        self.server.state[k] = v

        try:
            loop.call_soon_threadsafe(apply)
        except RuntimeError:
            pass  # the loop is closed: the server is stopping

    _loop = None
    _player = None
    compare_on = False

    # ---- saving
    def _name(self, ext):
        stamp = time.strftime("%Y%m%d-%H%M%S")
        for i in range(1000):
            p = os.path.join(self.out_dir, f"volrender-{stamp}-{i:03d}.{ext}")
            if not os.path.exists(p):
                return p
        raise OSError("no free file name in the output folder")

    def save_scene(self):
        path = self._name("json")
        text = self.state_model.dump(*self.size)
        with open(path, "w") as f:
            f.write(text)
        return path

    def screenshot(self, fmt="png"):
        if fmt not in ("png", "exr"):
            raise vs.Refused(f"screenshot format {fmt!r}: png or exr")
        scene = self.state_model.render_scene(*self.size)
        with self._cond:
            last = self.last_still
            current = last is not None and last[0] == self.gen
        if current and fmt == "png":
            path = self._name("png")
            with open(path, "wb") as f:
                f.write(last[2])
            return path
        img = self.renderer.render(self.volume, scene, depth=fmt == "exr")
        path = self._name(fmt)
        volrender.save(img, path)
        return path

    # ---- the page: the state, its handlers, and the layout, one part per panel
    @staticmethod
    def _var(name):
        """The state variable of a client option: o_NAME (the viewer's namespace of scene state)."""
        return "o_" + name.replace("-", "_")

    def _build_ui(self):
        from trame.ui.vuetify3 import SinglePageWithDrawerLayout

        server = self.server
        opts = {o["name"]: o for o in vs.client_options()}
        self._init_state(opts)
        self._guard_namespace()
        self._bind_options()
        self._bind_tf()
        self._bind_clip()
        self._bind_device()
        self._bind_time()
        self._bind_compare()
        self._bind_actions()
        server.controller.on_server_ready.add(self._on_ready)
        with SinglePageWithDrawerLayout(server) as layout:
            layout.title.set_text("volrender")
            with layout.toolbar:
                self._toolbar()
            with layout.drawer as drawer:
                drawer.width = 340
                self._drawer(opts)
            with layout.content:
                self._content()

    def _on_ready(self, **_):
        self._loop = asyncio.get_event_loop()
        self.server.controller.rc_area_register(self.area)

    def _init_state(self, opts):
        """Every client option is a state variable o_NAME holding its scene value (None: the
        default); then the readout's, the TF editor's, the clip sliders' and the panels' variables."""
        state, sm, var = self.server.state, self.state_model, self._var
        self.controls = {}
        for name, o in opts.items():
            value = sm.options.get(name, sm.volume_options.get(name))
            if value is None and o["default"] != "":
                value = self._typed_default(o)  # shown, not set: the scene keeps the CLI's default
            if o["flag"]:
                value = bool(value)
            state[var(name)] = value
            self.controls[var(name)] = name
        tf_text = sm.options.get("opacity-points")
        state.tf_points = vs.parse_opacity_points(tf_text)
        state.tf_drag = -1
        state.histogram = vs.histogram(self.volume)
        state.error = ""
        state.message = ""
        state.frame_ms = state.kernel_ms = 0
        state.samples_per_s = "-"
        state.frame_kind = ""
        state.frame_gen = -1
        state.state_gen = 0
        state.view_w = state.view_h = 0
        state.camera = self._camera_text()
        state.camera_options = self._camera_options()
        state.still = False
        state.still_started = -1
        state.device_name = self._device_name(self.renderer)
        state.device_items = self._device_items()
        state.device_choice = self._device_choice
        state.time_step = 0
        state.time_steps = max(0, len(self.sequence or self.volumes) - 1)
        state.playing = False
        state.compare = False
        state.compare_stale = True
        state.compare_ref = state.compare_diff = state.compare_dev = ""
        state.compare_numbers = {}
        state.compare_error = ""
        state.clip_ranges = self._clip_ranges()
        state.trame__title = "volrender"
        self._last_good = {k: state[k] for k in self.controls}

    def _guard_namespace(self):
        """A client's key in the viewer's namespace of scene state (o_...) that names no option is
        refused with a message, not kept (trame would keep any key a client sends, and its own
        keys, trame__..., are not in that namespace). Client changes reach the state through
        State.update (trame's `trame.state.update` call); the check wraps that method on this
        state object only."""
        state = self.server.state
        update = state.update
        controls = self.controls

        def checked_update(_dict=None, **inline):
            changes = {**(_dict or {}), **inline}
            unknown = [k for k in changes if isinstance(k, str) and k.startswith("o_") and k not in controls]
            if unknown:
                for k in unknown:
                    del changes[k]
                changes["error"] = "refused: unknown option " + ", ".join(
                    repr(k[2:].replace("_", "-")) for k in sorted(unknown))
            return update(changes)

        state.__dict__["update"] = checked_update  # an instance attribute: trame's State.__setattr__ would make a key

    def _bind_options(self):
        """A change of an o_NAME variable goes through the state model's checks (the CLI's): kept,
        or refused with a message and the last good value put back."""
        state, sm = self.server.state, self.state_model

        @state.change(*self.controls.keys())
        def _on_option(**kw):
            changed = [k for k in self.controls if kw.get(k) != self._last_good.get(k)]
            for k in changed:
                name = self.controls[k]
                try:
                    reload = sm.set(name, kw[k])
                except vs.Refused as e:
                    state.error = f"refused: {e}"
                    state[k] = self._last_good[k]  # the last good value back in the browser
                    continue
                self._last_good[k] = kw[k]
                state.error = ""
                if reload:
                    self._load_volumes()
                    sm.set_volume(self.volume)
                    state.histogram = vs.histogram(self.volume)
                if name == "opacity-points":
                    state.tf_points = vs.parse_opacity_points(kw[k])
                self._changed()

    def _bind_tf(self):
        state, sm, var = self.server.state, self.state_model, self._var
        self._last_tf = state.tf_points

        @state.change("tf_points")
        def _on_tf(tf_points, **_):
            try:
                text = vs.format_opacity_points(tf_points)
            except vs.Refused as e:
                state.error = f"refused: {e}"
                state.tf_points = self._last_tf
                return
            self._last_tf = tf_points
            current = vs.format_opacity_points(vs.parse_opacity_points(sm.options.get("opacity-points")))
            if text != current:  # (not on a client's first sync of the initial points)
                if sm.options.get("classifier") != "tf" and not sm.options.get("colormap"):
                    state[var("classifier")] = "tf"  # the TF editor implies the tf classifier
                    sm.options["classifier"] = "tf"
                    self._last_good[var("classifier")] = "tf"
                state[var("opacity-points")] = text  # goes through _on_option's checks

    def _bind_clip(self):
        state, var = self.server.state, self._var

        @state.change("clip_ranges")
        def _on_clip(clip_ranges, **_):
            try:
                box_min, box_max = self.volume.box_min, self.volume.box_max
                clips = []
                for axis, r in zip("xyz", clip_ranges):
                    lo, hi = float(r[0]), float(r[1])
                    i = "xyz".index(axis)
                    if lo > box_min[i] + 1e-6 or hi < box_max[i] - 1e-6:
                        clips.append(f"{axis}:{lo:.5g}:{hi:.5g}")
            except (TypeError, ValueError, IndexError) as e:
                state.error = f"refused: clip: {e}"
                return
            state[var("clip")] = clips or None

    def _bind_device(self):
        state = self.server.state

        @state.change("device_choice")
        def _on_device(device_choice, **_):
            if device_choice == self._device_choice:
                return  # also the refused value put back
            try:
                self.set_device(device_choice)
                state.device_name = self._device_name(self.renderer)
                state.error = ""
            except (vs.Refused, volrender.Error) as e:
                state.error = f"refused: {e}"
                state.device_choice = self._device_choice

    def _bind_time(self):
        """The time slider (a sequence's step) and play (one step each 0.5 s, wrapping)."""
        state = self.server.state

        @state.change("time_step")
        def _on_time(time_step, **_):
            steps = len(self.sequence or self.volumes)
            if isinstance(time_step, bool) or not isinstance(time_step, (int, float)) or not (
                    0 <= time_step < steps):
                state.error = f"refused: time step {time_step!r}"
                state.time_step = self.step
                return
            if int(time_step) != self.step:
                try:
                    self.set_step(int(time_step))
                except volrender.Error as e:
                    state.error = str(e)
                    state.time_step = self.step
                    return
                state.histogram = vs.histogram(self.volume)
                self._changed()

        async def play():
            try:
                while state.playing and len(self.sequence or self.volumes) > 1:
                    await asyncio.sleep(0.5)
                    if not state.playing:
                        break
                    with state:
                        state.time_step = (self.step + 1) % len(self.sequence or self.volumes)
            finally:
                self._player = None

        @state.change("playing")
        def _on_play(playing, **_):
            if playing and self._player is None:  # one player however often play is toggled
                self._player = asyncio.ensure_future(play())

    def _bind_compare(self):
        @self.server.state.change("compare")
        def _on_compare(compare, **_):
            self.compare_on = bool(compare)
            with self._cond:
                self._cond.notify_all()

    def _bind_actions(self):
        """Reset view, Save scene, Screenshot (PNG or EXR)."""
        state, ctrl = self.server.state, self.server.controller

        def reset_view():
            self.state_model.reset_view()
            self._changed()

        def save_scene():
            try:
                state.message = "saved " + os.path.basename(self.save_scene())
            except (OSError, volrender.Error) as e:
                state.error = str(e)

        def screenshot(fmt="png"):
            try:
                state.message = "wrote " + os.path.basename(self.screenshot(fmt))
            except (OSError, volrender.Error, vs.Refused) as e:
                state.error = str(e)

        ctrl.reset_view = reset_view
        ctrl.save_scene = save_scene
        ctrl.screenshot = screenshot
        ctrl.trigger("screenshot")(screenshot)

    # ---- the layout's panels
    def _toolbar(self):
        """The readout and the buttons."""
        from trame.widgets import html, vuetify3 as v

        ctrl = self.server.controller
        v.VSpacer()
        html.Div("{{ frame_kind }} · {{ frame_ms }} ms frame · {{ kernel_ms }} ms kernel · "
                 "{{ samples_per_s }} samples/s · {{ device_name }} · {{ camera }}", id="readout",
                 classes="text-caption mx-2")
        v.VBtn("Reset view", click=ctrl.reset_view, id="reset", variant="text")
        v.VBtn("Save scene", click=ctrl.save_scene, id="save-scene", variant="text")
        v.VBtn("Screenshot", click="trigger('screenshot', ['png'])", id="screenshot", variant="text")
        v.VBtn("EXR", click="trigger('screenshot', ['exr'])", id="screenshot-exr", variant="text")

    def _drawer(self, opts):
        from trame.widgets import html, vuetify3 as v

        with v.VContainer(classes="pa-2", fluid=True):
            html.Div("{{ error }}", v_show="error", id="error", classes="text-error text-body-2 mb-2")
            html.Div("{{ message }}", v_show="message", id="message", classes="text-success text-body-2 mb-2")
            v.VSelect(label="device", items=("device_items",), v_model=("device_choice",), density="compact",
                      hide_details=True, id="device")
            self._tf_editor(html)
            self._main_options_panel(opts)
            self._clip_panel()
            self._time_panel()
            v.VCheckbox(label="compare with the reference", v_model=("compare",), density="compact",
                        hide_details=True, id="compare")
            self._all_options_panel(opts)

    def _main_options_panel(self, opts):
        """The common options: blend, classifier, colormap, ... selects; iso, gamma; headlight."""
        from trame.widgets import vuetify3 as v

        var = self._var
        for name in ("blend", "classifier", "colormap", "interp", "composite", "shadows"):
            if name in opts:
                v.VSelect(label=name, items=(repr(vs.choices(opts[name])),), v_model=(var(name),),
                          density="compact", hide_details=True, clearable=name == "colormap", id=f"opt-{name}")
        v.VSlider(label="iso", v_model_number=(var("iso"),), min=0, max=1, step=0.01, density="compact",
                  hide_details=True, thumb_label=True, id="opt-iso")
        v.VSlider(label="gamma", v_model_number=(var("gamma"),), min=0.5, max=3, step=0.05,
                  density="compact", hide_details=True, thumb_label=True, id="opt-gamma")
        v.VCheckbox(label="headlight", v_model=(var("headlight"),), density="compact", hide_details=True,
                    id="opt-headlight")

    def _clip_panel(self):
        """One range slider per axis, in world units."""
        from trame.widgets import html, vuetify3 as v

        html.Div("clip (world units)", classes="text-caption")
        box_min, box_max = self.volume.box_min, self.volume.box_max
        for i, axis in enumerate("xyz"):
            v.VRangeSlider(label=axis, v_model=(f"clip_ranges[{i}]",),
                           update_modelValue=f"clip_ranges[{i}] = $event; flushState('clip_ranges')",
                           min=box_min[i], max=box_max[i], step=(box_max[i] - box_min[i]) / 100.0,
                           density="compact", hide_details=True, id=f"clip-{axis}")

    def _time_panel(self):
        """A sequence's time slider and play (hidden for one volume)."""
        from trame.widgets import html, vuetify3 as v

        with html.Div(v_show="time_steps > 0"):
            v.VSlider(label="time", v_model_number=("time_step",), min=0, max=("time_steps",), step=1,
                      density="compact", hide_details=True, thumb_label=True, id="time")
            v.VCheckbox(label="play", v_model=("playing",), density="compact", hide_details=True, id="play")

    def _all_options_panel(self, opts):
        """Every client option in the CLI's spelling, its control from its type."""
        from trame.widgets import vuetify3 as v

        var = self._var
        with v.VExpansionPanels(variant="accordion"):
            with v.VExpansionPanel(title="all render options (the CLI's flags)"):
                with v.VExpansionPanelText():
                    for name, o in opts.items():
                        kind = vs.control_kind(o)
                        common = dict(label=f"--{name}", density="compact", hide_details=True, id=f"all-{name}")
                        if kind == "flag":
                            v.VCheckbox(v_model=(var(name),), **common)
                        elif kind == "choice":
                            v.VSelect(items=(repr(vs.choices(o)),), v_model=(var(name),), **common)
                        elif kind in ("int", "float"):
                            v.VTextField(v_model_number=(var(name),), type="number", hint=o["help"], **common)
                        else:
                            v.VTextField(v_model=(var(name),), hint=o["help"], **common)

    def _content(self):
        """The view (trame-rca's image) and, beside it, the compare panel."""
        from trame.widgets import html
        from trame_rca.widgets import rca

        with html.Div(style="display: flex; height: 100%; width: 100%;"):
            with html.Div(style="flex: 1; position: relative; min-width: 0;"):
                rca.RemoteControlledArea(name=AREA, display="image", send_mouse_move=True, id="view",
                                         image_style=("{ width: '100%', height: '100%' }",),
                                         style="width: 100%; height: 100%;")
            self._compare_panel()

    def _compare_panel(self):
        from trame.widgets import html

        with html.Div(v_show="compare", style="width: 30%; overflow: auto;", id="compare-view", classes="pa-2"):
            html.Div("stale: the view changed (recomputed when still)", v_show="compare_stale",
                     classes="text-warning text-caption", id="compare-stale")
            html.Div("{{ compare_error }}", v_show="compare_error", classes="text-error text-caption")
            html.Div("device", classes="text-caption")
            html.Img(src=("compare_dev",), style="width: 100%")
            html.Div("reference", classes="text-caption")
            html.Img(src=("compare_ref",), style="width: 100%")
            html.Div("difference (compare --diff)", classes="text-caption")
            html.Img(src=("compare_diff",), style="width: 100%")
            html.Pre("{{ JSON.stringify(compare_numbers, null, 1) }}", id="compare-numbers", classes="text-caption")

    @staticmethod
    def _typed_default(o):
        kind = vs.control_kind(o)
        try:
            if kind == "int":
                return int(o["default"])
            if kind == "float":
                return float(o["default"])
        except ValueError:
            pass
        return o["default"]

    def _clip_ranges(self):
        lo, hi = list(self.volume.box_min), list(self.volume.box_max)
        ranges = [[lo[i], hi[i]] for i in range(3)]
        for text in self.state_model.options.get("clip", []) or []:
            a, mn, mx = str(text).split(":")
            ranges["xyz".index(a.lower())] = [float(mn), float(mx)]
        return ranges

    def _tf_editor(self, html):
        """An SVG over the log histogram: drag a point, double-click empty space to add one,
        double-click a point to delete it (at least one stays). Coordinates are (density, opacity)
        in [0, 1], drawn inside a margin M so that points on the edges can be grabbed; the
        server checks every list it gets (format_opacity_points)."""
        W, H, M = 300, 110, 8
        box = "$event.currentTarget.getBoundingClientRect()"
        pos = (f"[Math.min(1, Math.max(0, ($event.clientX - {box}.left - {M}) / {W})),"
               f" Math.min(1, Math.max(0, 1 - ($event.clientY - {box}.top - {M}) / {H}))]")
        html.Div("opacity transfer function over log histogram", classes="text-caption mt-2")
        svg, rect, polyline, circle = _svg("svg"), _svg("rect"), _svg("polyline"), _svg("circle")
        with svg(width=W + 2 * M, height=H + 2 * M, id="tf-editor",
                 style="background: #222; cursor: crosshair; user-select: none",
                 mousemove=f"if (tf_drag >= 0) {{ const p = {pos}; "
                           f"tf_points = tf_points.map((q, i) => i === tf_drag ? p : q); }}",
                 mouseup="tf_drag = -1", mouseleave="tf_drag = -1",
                 dblclick=f"tf_points = [...tf_points, {pos}].sort((a, b) => a[0] - b[0])"):
            rect(v_for="(c, i) in histogram", key=("i",), x=(f"{M} + i * {W} / histogram.length",),
                 y=(f"{M} + {H} - c * {H}",), width=(f"{W} / histogram.length",), height=(f"c * {H}",),
                 fill="#555")
            polyline(points=(f"tf_points.map(p => ({M} + p[0] * {W}) + ',' + ({M} + (1 - p[1]) * {H})).join(' ')",),
                     fill="none", stroke="#fc0", stroke_width=2)
            circle(v_for="(p, i) in tf_points", key=("'p' + i",), cx=(f"{M} + p[0] * {W}",),
                   cy=(f"{M} + (1 - p[1]) * {H}",), r=6, fill="#fc0", classes="tf-point",
                   mousedown="tf_drag = i; $event.preventDefault()",
                   dblclick="if (tf_points.length > 1) { tf_points = tf_points.filter((q, j) => j !== i) }; "
                            "$event.stopPropagation()")

    # ---- serving
    def start(self, host="127.0.0.1", port=DEFAULT_PORT, open_browser=False, exec_mode="main", token=None,
              print_url=True):
        """Serves until Ctrl-C (exec_mode="main") or returns a task (exec_mode="task")."""
        import sys

        self.host = host
        self.port = free_port(host, int(port)) if port else 0
        need_token = not is_loopback(host)
        self.token = token or (secrets.token_urlsafe(24) if need_token else None)
        if self.token:
            self.server.controller.on_server_bind.add(self._require_token)
        query = f"?token={self.token}" if self.token else ""
        shown = host if ":" not in host else f"[{host}]"

        def ready(**_):
            self.url = f"http://{shown}:{self.server.port}/{query}"
            if print_url:
                print(self.url, flush=True)
            if open_browser:
                import webbrowser
                webbrowser.open(self.url)

        self.server.controller.on_server_ready.add(ready)
        # trame reads sys.argv for its own flags: the viewer's were parsed already.
        argv, sys.argv = sys.argv, sys.argv[:1]
        try:
            return self.server.start(host=host, port=self.port, open_browser=False, show_connection_info=False,
                                     exec_mode=exec_mode, timeout=0, disable_logging=True)
        finally:
            sys.argv = argv
            if exec_mode == "main":
                self.stop()

    def start_thread(self, host="127.0.0.1", port=DEFAULT_PORT, token=None):
        """Serves from a thread with its own event loop (volrender.view()); returns the URL."""
        ready = threading.Event()
        self.server.controller.on_server_ready.add(lambda **_: ready.set())

        def run():
            loop = asyncio.new_event_loop()
            asyncio.set_event_loop(loop)
            self._thread_loop = loop
            import sys

            self.host, self.port = host, free_port(host, int(port)) if port else 0
            if not is_loopback(host):
                self.token = token or secrets.token_urlsafe(24)
                self.server.controller.on_server_bind.add(self._require_token)
            else:
                self.token = None
            query = f"?token={self.token}" if self.token else ""
            shown = host if ":" not in host else f"[{host}]"
            self.server.controller.on_server_ready.add(
                lambda **_: setattr(self, "url", f"http://{shown}:{self.server.port}/{query}"))
            argv, sys.argv = sys.argv, sys.argv[:1]
            try:
                coro = self.server.start(host=host, port=self.port, open_browser=False, show_connection_info=False,
                                         exec_mode="coroutine", timeout=0, disable_logging=True, thread=True)
            finally:
                sys.argv = argv
            loop.run_until_complete(coro)

        self._server_thread = threading.Thread(target=run, name="volrender-view-server", daemon=True)
        self._server_thread.start()
        if not ready.wait(60):
            raise RuntimeError("volrender.view: the server did not start within 60 s")
        for _ in range(100):
            if getattr(self, "url", None):
                break
            time.sleep(0.01)
        return self.url

    def stop(self):
        """Ends the render thread after its frame in flight: a render still running in a thread
        when the interpreter exits aborts the process (std::terminate in the renderer's threads)."""
        with self._cond:
            self._running = False
            self._cond.notify_all()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=120)

    def _require_token(self, wslink_server):
        """Every request (page, assets, WebSocket) carries the token: in the URL, or in the
        cookie the page's first response sets (assets and the WebSocket come from the page)."""
        from aiohttp import web

        token = self.token

        @web.middleware
        async def check_token(request, handler):
            given = request.query.get("token")
            cookie = request.cookies.get("volrender_token")
            if not (secrets.compare_digest(given or "", token) or secrets.compare_digest(cookie or "", token)):
                return web.Response(status=403, text="volrender view: this server needs the token in its URL\n")
            response = await handler(request)
            if given and not response.prepared:
                response.set_cookie("volrender_token", token, httponly=True, samesite="Strict")
            return response

        wslink_server.app.middlewares.append(check_token)

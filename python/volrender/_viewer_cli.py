"""`volrender-view` and `scripts/view.sh`: the browser viewer's command line (docs/viewer.md).

The volume, device and render options are the CLI's own (its option table, checked by its own
parser before anything starts); the viewer adds --port, --host, --open, --out-dir, --target-ms,
--still-ms and --sequence FILE....
"""
import sys

VIEWER_HELP = """usage: volrender-view [volume options] [render options] [viewer options]

Serves volrender's interactive viewer and prints its URL on a line of its own.
Viewer options:
  --port N        port to listen on (default 8765; the next free one when taken)
  --host ADDR     address to bind (default 127.0.0.1; any other needs the printed token)
  --open          open the URL in the system's browser
  --out-dir DIR   where Save scene and Screenshot write (default: the current folder)
  --target-ms MS  frame time to hold while dragging, by lowering the resolution (default 35)
  --still-ms MS   idle time before the full-resolution lossless frame (default 300; a drag's
                  starts at its release)
  --sequence FILE...  a time series (a time slider), mapped by one value window as render's
Volume, device and render options: those of `volrender render --help` (not --out, --frames,
--orbit or video options), e.g. --procedural sphere:64 --blend mip --colormap magma.
"""


class UsageError(Exception):
    pass


def parse(argv):
    from volrender import _viewer_state as vs

    table = {o["name"]: o for o in vs.option_table()}
    viewer = {"port": 8765, "host": "127.0.0.1", "open": False, "out-dir": ".", "target-ms": 35.0,
              "still-ms": 300.0, "sequence": []}
    volume, render, device = {}, {}, {}
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in ("-h", "--help"):
            raise SystemExit(print(VIEWER_HELP) or 0)
        if not arg.startswith("--"):
            raise UsageError(f"unexpected argument '{arg}' (options are --NAME VALUE or --NAME=VALUE)")
        name, eq, value = arg[2:].partition("=")
        if name == "open":
            viewer["open"] = True
            i += 1
            continue
        if name == "sequence":
            files = [value] if eq else []
            i += 1
            while i < len(argv) and not argv[i].startswith("--"):
                files.append(argv[i])
                i += 1
            if not files:
                raise UsageError("--sequence needs at least one file")
            viewer["sequence"] = files
            continue
        option = table.get(name)
        if name not in viewer and (option is None or option["group"] in ("run", "scene") and name != "scene"):
            what = "an output or run option: the viewer saves from the browser" if option else "unknown option"
            raise UsageError(f"--{name}: {what} (see volrender-view --help)")
        is_flag = option is not None and option["flag"]
        if not eq and not is_flag:
            if i + 1 >= len(argv):
                raise UsageError(f"--{name} needs a value")
            value = argv[i + 1]
            i += 1
        i += 1
        if name in viewer:
            try:
                viewer[name] = type(viewer[name])(value) if name != "out-dir" else value
            except ValueError:
                raise UsageError(f"--{name}: '{value}' is not a number") from None
            continue
        target = {"volume": volume, "device": device}.get(option["group"], render)
        if name == "scene":
            target = render
        if is_flag:
            target[name] = True if not eq else value.lower() in ("1", "true", "yes")
        elif option["items"] > 1 and option["delimiter"] == "":
            target.setdefault(name, []).append(value)  # repeatable (--clip)
        else:
            target[name] = value
    if viewer["sequence"] and ("volume" in volume or "procedural" in volume):
        raise UsageError("--sequence excludes --volume and --procedural")
    if not 1 <= viewer["port"] <= 65535:
        raise UsageError(f"--port {viewer['port']}: expected 1..65535")
    if not viewer["target-ms"] > 0 or not viewer["still-ms"] >= 0:
        raise UsageError("--target-ms must be positive and --still-ms not negative")
    return viewer, volume, render, device


def _scene_file(render, volume):
    """--scene FILE: its volume and render keys (the command line wins, as render's)."""
    import json

    from volrender import _viewer_state as vs

    path = render.pop("scene", None)
    if not path:
        return
    try:
        with open(path) as f:
            scene = json.load(f)
    except (OSError, ValueError) as e:
        raise UsageError(f"{path}: cannot read scene file: {e}") from None
    groups = {o["name"]: o["group"] for o in vs.option_table()}
    for k, v in scene.items():
        g = groups.get(k)
        if g == "volume":
            if not any(n in volume for n in ("volume", "procedural")):
                volume.setdefault(k, v)
        elif g == "render":
            render.setdefault(k, v)
        elif g is None:
            raise UsageError(f"{path}: unknown key '{k}'")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    try:
        viewer, volume, render, device = parse(argv)
        _scene_file(render, volume)
        import os

        if not os.path.isdir(viewer["out-dir"]):
            raise UsageError(f"--out-dir {viewer['out-dir']}: not a folder")
        import volrender
        from volrender._viewer_app import Viewer

        app = Viewer(volume, render, sequence=viewer["sequence"], out_dir=viewer["out-dir"],
                     target_ms=viewer["target-ms"], still_ms=viewer["still-ms"], platform=device.get("platform"),
                     device=device.get("device"), backend=device.get("backend", "opencl"))
    except UsageError as e:
        print(f"volrender-view: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"volrender-view: {e} (pip install .[view], or scripts/view.sh)", file=sys.stderr)
        return 2
    except Exception as e:  # volrender.Error: the CLI's message and exit code
        code = getattr(e, "exit_code", None)
        if code is None:
            raise
        print(f"volrender-view: {e}", file=sys.stderr)
        return code
    try:
        app.start(host=viewer["host"], port=viewer["port"], open_browser=viewer["open"])
    except KeyboardInterrupt:
        pass
    except OSError as e:
        print(f"volrender-view: {e}", file=sys.stderr)
        return 1
    print("volrender-view: stopped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""scripts/bench_viewer.sh's measurement (docs/viewer.md): Debian's python3 + Selenium drive
headless Chromium against a viewer server in the viewer's venv, all on this machine (loopback).

Interaction: left-drags across the view (real pointer events through ChromeDriver); the page
records each pointer move and each frame's image load (performance.now()); a move's latency is
the time to the next frame loaded after it. Still: from the drag's last event (the release) to
the load of the full-size lossless frame (also from its last move), and that frame's render call
(the readout's frame ms). --soak MINUTES: two clients drag and edit the TF for that long; the
server's resident memory is sampled, every error and lost frame stream counted.
"""
import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python", "viewer_tests"))
from conftest import Server, free_port, make_browser, open_page, set_state, state, wait_for, wait_still  # noqa: E402

RECORD_JS = """
window.__vb = {moves: [], ups: [], loads: []};
const view = document.querySelector('#view');
view.addEventListener('pointermove', e => { if (e.buttons) window.__vb.moves.push(performance.now()); }, true);
view.addEventListener('pointerup', e => window.__vb.ups.push(performance.now()), true);
const watch = img => img.addEventListener('load', () => window.__vb.loads.push(
    [performance.now(), img.naturalWidth, img.naturalHeight]));
view.querySelectorAll('img').forEach(watch);
new MutationObserver(ms => ms.forEach(m => m.addedNodes.forEach(n => n.tagName === 'IMG' && watch(n))))
    .observe(view, {childList: true, subtree: true});
"""


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def drag(d, steps=40, dx=6, pause=0.033):
    from selenium.webdriver import ActionChains

    view = d.find_element("css selector", "#view img")
    a = ActionChains(d).move_to_element(view).move_by_offset(-steps * dx // 2, 0).click_and_hold()
    for _ in range(steps):
        a = a.move_by_offset(dx, 0).pause(pause)
    a.release().perform()


def percentile(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100.0 * (len(xs) - 1))))]


def measure(d, drags):
    lat, still, render, from_move, gaps = [], [], [], [], []
    for _ in range(drags):
        wait_still(d)
        d.execute_script("window.__vb.moves = []; window.__vb.ups = []; window.__vb.loads = [];")
        drag(d)
        w = state(d, "view_w")
        # the still frame: a load at the full view width after the last move
        # the still frame: a load at the full view width after the release (the drag's last
        # event; ChromeDriver sends it one action after the last move, which on a loaded machine
        # is a few hundred ms later: the time from the last move is kept as well)
        def done():
            vb = d.execute_script("return window.__vb")
            last = max(vb["moves"][-1:] + vb["ups"][-1:], default=None)
            full = [t for t, iw, _ in vb["loads"] if last is not None and t > last and iw == w]
            return (vb, last, full[0]) if full and state(d, "still") else None
        vb, last, t_still = wait_for("the still frame after the drag", done, timeout=30)
        loads = [t for t, _, _ in vb["loads"]]
        for m in vb["moves"]:
            nxt = [t for t in loads if t > m]
            if nxt:
                lat.append(nxt[0] - m)
        still.append(t_still - last)
        from_move.append(t_still - vb["moves"][-1])
        gaps.extend(b - a for a, b in zip(vb["moves"], vb["moves"][1:]))
        render.append(float(state(d, "frame_ms") or 0))  # the still frame's render call (the readout's)
    return lat, still, render, from_move, gaps


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--drags", type=int, default=5)
    ap.add_argument("--soak", type=float, default=0.0, help="minutes of two clients dragging and editing the TF")
    ap.add_argument("--size", type=int, default=768)
    ap.add_argument("--json", default="")
    ap.add_argument("--screenshot", default="", help="a PNG of the page after the measurement")
    ap.add_argument("viewer_args", nargs="*")
    a = ap.parse_args()
    if not 0 <= a.soak <= 120:
        sys.exit("bench_viewer: --soak MINUTES must be in [0, 120]")
    if not 1 <= a.drags <= 100:
        sys.exit("bench_viewer: --drags must be in [1, 100]")
    out = os.path.abspath("bench-viewer-out")
    os.makedirs(out, exist_ok=True)
    srv = Server(["--port", str(free_port()), "--out-dir", out, *a.viewer_args], cwd=out)
    result = {}
    try:
        # The drawer is 340 px and the toolbar 64: the view area is then about size x size.
        d = make_browser(a.size + 340, a.size + 100)
        open_page(d, srv.url)
        # Size the window so the view is size x size (the drawer, toolbar and footer around it).
        for _ in range(4):
            wait_still(d)
            vw, vh = state(d, "view_w"), state(d, "view_h")
            if (vw, vh) == (a.size, a.size):
                break
            ws = d.get_window_size()
            d.set_window_size(ws["width"] + a.size - vw, ws["height"] + a.size - vh)
            time.sleep(1.0)
        d.execute_script(RECORD_JS)
        wait_still(d)
        lat, still, render, from_move, gaps = measure(d, a.drags)
        result = {"view": [state(d, "view_w"), state(d, "view_h")], "device": state(d, "device_name"),
                  "moves": len(lat), "drag_to_frame_ms_p50": round(percentile(lat, 50), 1),
                  "drag_to_frame_ms_p95": round(percentile(lat, 95), 1),
                  "last_event_to_still_ms_p50": round(statistics.median(still), 1),
                  "last_event_to_still_ms_max": round(max(still), 1),
                  "still_render_ms_p50": round(statistics.median(render), 1),
                  "last_move_to_still_ms_p50": round(statistics.median(from_move), 1),
                  "move_interval_ms_p50": round(statistics.median(gaps), 1)}
        print(json.dumps(result), flush=True)
        if a.screenshot:
            wait_still(d)
            d.get_screenshot_as_file(a.screenshot)
        if a.soak:
            d2 = make_browser(900, 700)
            open_page(d2, srv.url)
            for b in (d, d2):
                b.execute_script(RECORD_JS)
            t0 = time.monotonic()
            samples, errors, rounds = [], [], 0
            end = t0 + 60 * a.soak
            while time.monotonic() < end and rounds < 100000:
                for i, b in enumerate((d, d2)):
                    drag(b, steps=10)
                    pts = [[0, 0], [0.5, 0.1 + 0.4 * ((rounds + i) % 2)], [1, 0.9]]
                    set_state(b, "tf_points", pts)
                    err = state(b, "error")
                    if err:
                        errors.append(err)
                rounds += 1
                samples.append((time.monotonic() - t0, rss_kib(srv.proc.pid)))
                if srv.proc.poll() is not None:
                    errors.append("server exited")
                    break
            for b in (d, d2):
                n = b.execute_script("return window.__vb.loads.length")
                if not n:
                    errors.append("a client got no frames")
            after_1 = [r for t, r in samples if t >= 60] or [samples[-1][1]]
            base = after_1[0]
            result.update({"soak_minutes": a.soak, "soak_rounds": rounds, "soak_errors": errors[:10],
                           "rss_kib_at_1min": base, "rss_kib_max_after_1min": max(after_1),
                           "rss_growth_after_1min_pct": round(100.0 * (max(after_1) - base) / base, 1)})
            print(json.dumps(result), flush=True)
            d2.quit()
        d.quit()
    finally:
        code = srv.stop()
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=2)
    ok = code == 0 and not result.get("soak_errors")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

"""The viewer in a real browser (headless Chromium through Selenium): see conftest.py."""
import base64
import json
import os
import socket
import subprocess
import time
import urllib.error
import urllib.request

import pytest

from conftest import (EXE, ensure_page, SCENE_ARGS, VIEW_PYTHON, Server, differs, frame, free_port, make_browser, open_page,
                      set_state, state, wait_for, wait_still)

pytestmark = pytest.mark.skipif(not os.path.exists("/usr/bin/chromedriver"),
                                reason="needs Debian's chromium-driver (scripts/setup.sh --test)")


def test_page_shows_a_frame(server, browser):
    f = open_page(browser, server.url)
    assert f["w"] > 16 and f["h"] > 16
    # Not a blank image: the default transfer function shows the sphere over the black background.
    assert max(f["px"]) > 20, "the frame is black"
    # The launch's scene, untouched by the page's first sync (the TF editor's initial points).
    time.sleep(1.0)
    assert state(browser, "o_classifier") == "report" and state(browser, "o_opacity_points") is None
    readout = browser.find_element("id", "readout").text
    assert "ms frame" in readout and "samples/s" in readout


def test_drag_orbits(server, browser):
    ensure_page(browser, server.url)
    from selenium.webdriver import ActionChains

    before = wait_still(browser)
    camera = state(browser, "camera")
    view = browser.find_element("css selector", "#view img")
    ActionChains(browser).move_to_element(view).click_and_hold().move_by_offset(120, 40).pause(0.2) \
        .move_by_offset(60, 20).release().perform()
    after = wait_for("a new still frame", lambda: (lambda f: f if f and differs(f, before) and state(
        browser, "still") else None)(frame(browser)))
    assert state(browser, "camera") != camera
    assert differs(after, before)
    browser.find_element("id", "reset").click()  # Reset view: the launch's camera again
    wait_for("the launch's camera", lambda: state(browser, "camera") == camera)


def test_tf_edit_changes_the_frame(server, browser):
    ensure_page(browser, server.url)
    from selenium.webdriver import ActionChains

    before = wait_still(browser)
    points = state(browser, "o_opacity_points")
    dot = browser.find_elements("css selector", "#tf-editor circle.tf-point")[-1]  # the (1, 1) end
    ActionChains(browser).move_to_element(dot).click_and_hold().move_by_offset(0, 80).release().perform()
    wait_for("the TF change", lambda: state(browser, "o_opacity_points") != points)
    wait_for("a changed frame", lambda: (lambda f: f and differs(f, before))(frame(browser)))
    assert state(browser, "o_classifier") == "tf"


def _shown_png(d):
    """The bytes of the image the page shows (the blob the stream delivered)."""
    b64 = d.execute_async_script("""
        const done = arguments[arguments.length - 1];
        const img = document.querySelector('#view img');
        fetch(img.src).then(r => r.arrayBuffer()).then(buf => {
          let s = ''; const a = new Uint8Array(buf);
          for (let i = 0; i < a.length; i++) s += String.fromCharCode(a[i]);
          done(btoa(s)); }).catch(e => done(null));""")
    return base64.b64decode(b64) if b64 else b""


def _decoded(png):
    """RGB(A) pixels of a PNG, decoded by Pillow in the viewer's venv (Debian's python3 may lack it)."""
    code = ("import sys, io, hashlib; from PIL import Image; im = Image.open(io.BytesIO(sys.stdin.buffer.read()));"
            "print(im.size, im.mode, hashlib.sha256(im.tobytes()).hexdigest())")
    return subprocess.run([VIEW_PYTHON, "-c", code], input=png, capture_output=True, check=True).stdout.decode()


def test_saved_scene_rendered_by_the_cli_equals_the_still_frame(server, browser, out_dir, tmp_path):
    ensure_page(browser, server.url)
    wait_still(browser)
    set_state(browser, "o_blend", "composite")
    set_state(browser, "o_gamma", 1.8)  # something other than the launch's state
    wait_for("the message", lambda: True)
    browser.find_element("id", "save-scene").click()
    msg = wait_for("saved", lambda: (state(browser, "message") or "").startswith("saved ") and state(browser, "message"))
    scene = out_dir / msg.split(" ", 1)[1]
    data = json.loads(scene.read_text())
    assert data["gamma"] == pytest.approx(1.8)
    out = tmp_path / "x.png"
    subprocess.run([EXE, "render", "--scene", str(scene), "--out", str(out), "--quiet"], check=True, timeout=300)
    cli = out.read_bytes()
    # The page's image once still: equal decoded pixels (in practice, the same bytes).
    shown = wait_for("the still frame equal to the CLI's", lambda: (lambda p: p if p[:8] == b"\x89PNG\r\n\x1a\n"
                     and _decoded(p) == _decoded(cli) else None)(_shown_png(browser)), timeout=90, interval=0.5)
    assert _decoded(shown) == _decoded(cli)


@pytest.mark.parametrize("key,value", [("o_dt", -1), ("o_blend", "nonsense"), ("o_dt", "NaN"),
                                       ("o_iso", [1, 2]), ("o_colormap", "no-such-map"),
                                       ("device_choice", "9:9"), ("tf_points", [[0, 0], [0.5, 7]])])
def test_bad_value_refused_and_server_stays_up(server, browser, key, value):
    ensure_page(browser, server.url)
    wait_still(browser)
    good = state(browser, key)
    set_state(browser, "error", "")
    set_state(browser, key, value)
    wait_for("the refusal", lambda: (state(browser, "error") or "").startswith("refused"))
    assert browser.find_element("id", "error").is_displayed()
    wait_for("the last good value back", lambda: state(browser, key) == good)
    # Still serving: a good change renders.
    before = wait_still(browser)
    g = state(browser, "o_gamma") or 2.2
    set_state(browser, "o_gamma", 1.0 if g != 1.0 else 2.2)
    wait_for("a new frame", lambda: (lambda f: f and differs(f, before))(frame(browser)))
    assert server.proc.poll() is None


def test_unknown_option_key_refused(server, browser):
    """A key in the viewer's namespace of scene state (o_...) that names no option is refused with
    a visible message and not kept: a page loaded after it does not have it; trame's own keys
    (trame__...) and the viewer's other keys are not refused."""
    ensure_page(browser, server.url)
    before = wait_still(browser)
    set_state(browser, "error", "")
    set_state(browser, "o_no_such_option", 3)
    wait_for("the refusal", lambda: state(browser, "error") == "refused: unknown option 'no-such-option'")
    assert browser.find_element("id", "error").is_displayed()
    set_state(browser, "o_gamma", 1.6 if state(browser, "o_gamma") != 1.6 else 2.4)  # a good change renders
    _new_frame(browser, before)
    wait_for("the message cleared by the good change", lambda: state(browser, "error") == "")
    open_page(browser, server.url)  # the server's state, as a new page gets it
    assert state(browser, "o_no_such_option") is None
    assert state(browser, "trame__title") == "volrender"


def test_second_client_shares_the_view(server, browser):
    ensure_page(browser, server.url)
    other = make_browser(900, 700)
    try:
        open_page(other, server.url)
        before = wait_still(other)
        set_state(browser, "o_blend", "mip" if state(browser, "o_blend") != "mip" else "composite")
        wait_for("the change in the other client", lambda: (lambda f: f and differs(f, before))(frame(other)))
        assert state(other, "o_blend") == state(browser, "o_blend")
    finally:
        other.quit()
    # The first client still gets frames after the second one left.
    before = wait_still(browser)
    set_state(browser, "o_gamma", 1.4 if state(browser, "o_gamma") != 1.4 else 2.0)
    wait_for("a frame after the other client left", lambda: (lambda f: f and differs(f, before))(frame(browser)))


def test_garbage_and_reload(server, browser):
    host, port = server.url.split("//")[1].split("/")[0].split(":")
    for junk in (b"\x00\xff" * 500, b"GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n\r\n\x81\x05hello",
                 os.urandom(4096)):
        with socket.create_connection((host, int(port)), timeout=10) as s:
            s.sendall(junk)
            try:
                s.recv(100)
            except OSError:
                pass
    assert urllib.request.urlopen(server.url, timeout=30).status == 200
    open_page(browser, server.url)  # a reload gets the current frame
    wait_still(browser)


def test_no_file_outside_the_web_assets(server):
    base = server.url.rstrip("/")
    for path in ("/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/etc/passwd"):
        try:
            body = urllib.request.urlopen(base + path, timeout=30).read()
            assert b"root:" not in body
        except urllib.error.HTTPError as e:
            assert e.code in (403, 404)


def test_screenshot_writes_the_clis_png(server, browser, out_dir):
    ensure_page(browser, server.url)
    still = wait_still(browser)
    browser.find_element("id", "screenshot").click()
    msg = wait_for("wrote", lambda: (state(browser, "message") or "").startswith("wrote ") and state(browser, "message"))
    png = (out_dir / msg.split(" ", 1)[1]).read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    # Clients share one view size (docs/viewer.md): a resize that lands between the still and the
    # click (a client of an earlier test leaving) renders the screenshot at the new size, and the
    # page shows that still frame once it has caught up. Either way it equals a still it shows.
    want = _decoded(png)
    wait_for("the page's still frame equal to the screenshot",
             lambda: wait_still(browser) and _decoded(_shown_png(browser)) == want, 60)
    shot = os.environ.get("VOLRENDER_VIEW_SCREENSHOT")
    if shot:  # the README's picture: scripts/test.sh leaves it where it says
        browser.get_screenshot_as_file(shot)
    assert still


def test_token_required_off_loopback(tmp_path):
    # 127.0.0.2 is still this machine (127/8 is loopback on Linux) but not the viewer's loopback
    # default, so the viewer asks for its token: nothing leaves the machine in this test.
    s = Server([*SCENE_ARGS, "--host", "127.0.0.2", "--port", str(free_port()), "--out-dir", str(tmp_path)],
               cwd=str(tmp_path))
    try:
        assert "?token=" in s.url
        bare = s.url.split("?")[0]
        for url in (bare, bare + "index.html", bare + "ws"):
            with pytest.raises(urllib.error.HTTPError) as e:
                urllib.request.urlopen(url, timeout=30)
            assert e.value.code == 403
        assert urllib.request.urlopen(s.url, timeout=30).status == 200
        d = make_browser(800, 600)
        try:
            assert open_page(d, s.url)["w"] > 0  # assets and WebSocket through the cookie
        finally:
            d.quit()
    finally:
        s.stop()


def test_ctrl_c_stops_cleanly(tmp_path):
    port = free_port()
    s = Server([*SCENE_ARGS, "--port", str(port), "--out-dir", str(tmp_path)], cwd=str(tmp_path))
    assert s.url == f"http://127.0.0.1:{port}/"
    assert urllib.request.urlopen(s.url, timeout=30).status == 200
    t0 = time.monotonic()
    assert s.stop() == 0, s.log
    assert time.monotonic() - t0 < 20
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", port), timeout=2).close()


def test_port_taken_falls_back_to_the_next(tmp_path):
    port = free_port()
    with socket.socket() as blocker:
        blocker.bind(("127.0.0.1", port))
        blocker.listen()
        s = Server([*SCENE_ARGS, "--port", str(port), "--out-dir", str(tmp_path)], cwd=str(tmp_path))
        try:
            assert s.url != f"http://127.0.0.1:{port}/"
            assert int(s.url.rsplit(":", 1)[1].strip("/")) > port
        finally:
            s.stop()


def test_bad_launch_option_is_a_one_line_error(tmp_path):
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    for args, code in ((["--dt", "-1"], 2), (["--blend", "nope"], 2), (["--out", "x.png"], 2), (["--bogus"], 2)):
        r = subprocess.run([VIEW_PYTHON, "-m", "volrender._viewer_cli", *SCENE_ARGS, *args], cwd=str(tmp_path),
                           env=env, capture_output=True, text=True, timeout=120)
        assert r.returncode == code, (args, r.stdout, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and r.stderr.startswith("volrender-view: "), r.stderr


def test_python_view_html_and_url(tmp_path):
    code = ("import volrender, urllib.request, sys\n"
            "h = volrender.view(volrender.load(procedural='sphere:32'), port=%d, blend='mip')\n"
            "html = h._repr_html_()\n"
            "assert h.url in html and html.startswith('<iframe'), html\n"
            "print(urllib.request.urlopen(h.url, timeout=30).status, h.url)\n"
            "h.stop()\n") % free_port()
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    r = subprocess.run([VIEW_PYTHON, "-c", code], cwd=str(tmp_path), env=env, capture_output=True, text=True,
                       timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("200 http://127.0.0.1:")


def test_compare_view_shows_compares_numbers(server, browser):
    ensure_page(browser, server.url)
    wait_still(browser)
    set_state(browser, "compare_numbers", {})
    set_state(browser, "compare", True)
    numbers = wait_for("compare's numbers", lambda: state(browser, "compare_numbers") or None, timeout=120)
    assert numbers.get("within_tolerance") is True, numbers
    assert "max_abs_error" in numbers or any("error" in k for k in numbers), numbers
    wait_for("fresh numbers", lambda: not state(browser, "compare_stale"), timeout=120)
    for key in ("compare_ref", "compare_diff", "compare_dev"):
        assert (state(browser, key) or "").startswith("data:image/png;base64,")
    # A change marks the numbers stale until the next still frame's compare.
    set_state(browser, "o_gamma", 1.3 if state(browser, "o_gamma") != 1.3 else 2.1)
    wait_for("stale", lambda: state(browser, "compare_stale"))
    wait_for("fresh again", lambda: not state(browser, "compare_stale"), timeout=120)
    set_state(browser, "compare", False)


def _nrrd(path, array):
    import numpy as np

    a = np.ascontiguousarray(array, dtype=np.float32)
    z, y, x = a.shape
    header = (f"NRRD0004\ntype: float\ndimension: 3\nsizes: {x} {y} {z}\nendian: little\nencoding: raw\n\n")
    path.write_bytes(header.encode() + a.tobytes())


def test_sequence_time_slider_and_play(tmp_path):
    import numpy as np

    zz, yy, xx = np.mgrid[0:24, 0:24, 0:24].astype(np.float32)
    files = []
    for i, cx in enumerate((5.0, 12.0, 19.0)):  # a blob that moves along x; each file's own peak
        f = tmp_path / f"step_{i}.nrrd"
        _nrrd(f, (1.0 + i) * np.exp(-((xx - cx) ** 2 + (yy - 12) ** 2 + (zz - 12) ** 2) / 20.0))
        files.append(str(f))
    s = Server(["--sequence", *files, "--port", str(free_port()), "--out-dir", str(tmp_path)], cwd=str(tmp_path))
    d = make_browser(1000, 700)
    try:
        open_page(d, s.url)
        assert state(d, "time_steps") == 2
        before = wait_still(d)
        set_state(d, "time_step", 1)
        wait_for("the second file's frame", lambda: (lambda f: f and differs(f, before))(frame(d)))
        set_state(d, "time_step", 5)  # out of range: refused, the step stays
        wait_for("the refusal", lambda: (state(d, "error") or "").startswith("refused"))
        assert state(d, "time_step") == 1
        # Play: the steps advance (1 -> 2 -> 0 ...), each painting its frame, until play is off.
        seen, shown = set(), frame(d)
        play = d.find_element("id", "play")  # the checkbox's input
        play.click()

        def advanced():
            nonlocal shown
            f = frame(d)
            if f and differs(f, shown):
                seen.add(state(d, "time_step"))
                shown = f
            return len(seen) >= 2
        wait_for("two steps played", advanced, timeout=60)
        play.click()
        wait_for("play off", lambda: state(d, "playing") is False)
        step = state(d, "time_step")
        time.sleep(1.5)  # three periods of the player
        assert state(d, "time_step") == step
        # One window for all files (the union of their ranges, as `render --sequence`), in the saved scene.
        d.find_element("id", "save-scene").click()
        msg = wait_for("saved", lambda: (state(d, "message") or "").startswith("saved ") and state(d, "message"))
        saved = json.loads((tmp_path / msg.split(" ", 1)[1]).read_text())
        assert saved["volume"] == files[step] and saved["range"][1] == pytest.approx(3.0, rel=1e-3)
    finally:
        d.quit()
        s.stop()


# ---- the mouse's other gestures, Reset view, play
def _new_frame(d, before, still=False):
    """The next frame the page paints that differs from `before` (with still=True: the still one)."""
    return wait_for("a new frame", lambda: (lambda f: f if f and differs(f, before) and (
        not still or (state(d, "still") and f["w"] == state(d, "view_w"))) else None)(frame(d)))


def _camera(d):
    return state(d, "camera_options") or {}


def test_pan_zoom_and_reset_view(server, browser):
    """Right drag and shift+left drag pan (the look-at point moves in the view plane), the wheel
    zooms (the distance grows scrolling down, shrinks scrolling up), Reset view puts the launch's
    camera back; each paints a new frame."""
    ensure_page(browser, server.url)
    from selenium.webdriver import ActionChains
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.actions.mouse_button import MouseButton
    from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
    from selenium.webdriver.common.keys import Keys

    browser.find_element("id", "reset").click()
    launch = wait_for("the launch's camera", lambda: (lambda c: c if "look-at" not in c and "distance" not in c
                                                       else None)(_camera(browser)))
    start = wait_still(browser)
    view = browser.find_element("css selector", "#view img")

    ab = ActionBuilder(browser)  # right-button drag
    ab.pointer_action.move_to(view).pointer_down(MouseButton.RIGHT).move_by(60, 30).pause(0.1) \
        .move_by(40, 0).pointer_up(MouseButton.RIGHT)
    ab.perform()
    panned = _new_frame(browser, start, still=True)
    look = wait_for("the look-at point", lambda: _camera(browser).get("look-at"))
    assert {k: v for k, v in _camera(browser).items() if k != "look-at"} == launch  # only the look-at moved

    ActionChains(browser).key_down(Keys.SHIFT).move_to_element(view).click_and_hold().move_by_offset(-50, -40) \
        .release().key_up(Keys.SHIFT).perform()  # shift+left drag: a pan too, not an orbit
    panned2 = _new_frame(browser, panned, still=True)
    wait_for("a second pan", lambda: _camera(browser).get("look-at") not in (None, look))
    assert _camera(browser)["azimuth"] == launch["azimuth"] and "elevation" not in _camera(browser)

    ActionChains(browser).scroll_from_origin(ScrollOrigin.from_element(view), 0, 200).perform()
    farther = wait_for("a zoom out", lambda: _camera(browser).get("distance"))
    zoomed = _new_frame(browser, panned2, still=True)
    ActionChains(browser).scroll_from_origin(ScrollOrigin.from_element(view), 0, -400).perform()
    wait_for("a zoom in", lambda: _camera(browser).get("distance", farther) < farther * 0.95)
    zoomed_in = _new_frame(browser, zoomed, still=True)

    browser.find_element("id", "reset").click()
    wait_for("the launch's camera again", lambda: _camera(browser) == launch)
    back = _new_frame(browser, zoomed_in, still=True)
    assert not differs(back, start, min_pixels=1, min_step=0)  # the launch's still frame, pixel for pixel
    assert state(browser, "frame_gen") == state(browser, "state_gen")


def test_sequence_files_read_once_at_start(tmp_path):
    """A --sequence's files are each loaded once at start-up (for the shared window); only a file
    whose own range is not the window is loaded again, with the window, when its step is shown
    (step 0 at start).
    The window is `render --sequence`'s: the union of the stored ranges (none when every file
    holds densities as stored)."""
    import numpy as np

    files = []
    for i, peak in enumerate((1.0, 3.0, 2.0)):
        f = tmp_path / f"s_{i}.nrrd"
        _nrrd(f, np.linspace(0.0, peak, 8 * 8 * 8, dtype=np.float32).reshape(8, 8, 8))
        files.append(str(f))
    code = ("import sys, volrender\n"
            "from volrender import _viewer_app\n"
            "loads = []\n"
            "real = volrender.load\n"
            "def load(path=None, **kw):\n"
            "    loads.append((path, kw.get('range')))\n"
            "    return real(path, **kw)\n"
            "volrender.load = load\n"
            "v = _viewer_app.Viewer({}, {}, sequence=sys.argv[1:], out_dir='.')\n"
            "print(len(loads), v.window, [x is None for x in v.volumes])\n"
            "v.set_step(2); v.set_step(1); v.set_step(2)\n"
            "print(loads[4:], v.state_model.volume_options['range'])\n"
            "v.stop()\n")
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    r = subprocess.run([VIEW_PYTHON, "-c", code, *files], cwd=str(tmp_path), env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    first, then = r.stdout.strip().splitlines()[-2:]
    # Three reads for the window, then step 0 again (its range is not the window); step 1's is.
    assert first == "4 (0.0, 3.0) [False, False, True]", first
    assert then == f"[({files[2]!r}, (0.0, 3.0))] [0.0, 3.0]", then  # step 2 once, on first show; step 1 kept

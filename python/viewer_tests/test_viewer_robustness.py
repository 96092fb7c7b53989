"""The server against clients that go away mid-frame and against device errors (headless Chromium
through Selenium; see conftest.py). Garbage on the port, a reload and a second client are in
test_viewer_browser.py."""
import os
import subprocess

import pytest

from conftest import (EXE, Server, differs, frame, free_port, make_browser, open_page, set_state,
                      state, wait_for, wait_still)

pytestmark = pytest.mark.skipif(not os.path.exists("/usr/bin/chromedriver"),
                                reason="needs Debian's chromium-driver (scripts/setup.sh --test)")


def test_client_closes_its_window_while_a_still_frame_renders(server, browser):
    """A client in a large window makes the full-size frame slow (a fine ray step over a large
    view) and quits while the server renders it; the server keeps serving: a client that
    connects next gets frames and renders its changes."""
    big = make_browser(1700, 1300)
    try:
        open_page(big, server.url)
        wait_still(big)
        dt = state(big, "o_dt")
        set_state(big, "o_dt", 0.003)  # the full-size frame takes seconds at this step
        gen = wait_for("the still frame's render started",
                       lambda: (lambda g: g if state(big, "still_started") == g and not (
                           state(big, "still") and state(big, "frame_gen") == g) else None)(state(big, "state_gen")),
                       timeout=60, interval=0.02)
        assert gen
    finally:
        big.quit()  # the render is in flight
    open_page(browser, server.url)
    try:
        before = wait_still(browser, timeout=120)
        set_state(browser, "o_gamma", 1.7 if state(browser, "o_gamma") != 1.7 else 2.3)
        wait_for("a new frame", lambda: (lambda f: f and differs(f, before))(frame(browser)), timeout=120)
    finally:
        set_state(browser, "o_dt", dt)  # the step the other tests expect
    wait_still(browser, timeout=120)
    assert server.proc.poll() is None
    assert "Traceback" not in server.log, server.log


def _wide_volume(path, width=2049):
    """More voxels along x than PoCL's (and most devices') 3-D image limit of 2048, 4 along y and
    z, spaced so that the box is 1 x 0.75 x 0.75: a ramp along x that fills the view."""
    import numpy as np

    x = np.linspace(0.0, 1.0, width, dtype=np.float32)
    a = np.broadcast_to(x, (4, 4, width)).copy()
    header = f"NRRD0004\ntype: float\ndimension: 3\nsizes: {width} 4 4\nspacings: 1 512 512\nendian: little\nencoding: raw\n\n"
    path.write_bytes(header.encode() + a.tobytes())


def test_device_error_shows_the_clis_message(tmp_path):
    """--density-fetch image on a volume wider than the device's 3-D image limit: the device
    refuses; the page shows the CLI's one-line message for the same scene, keeps the last good
    frame, and the next valid change renders."""
    vol = tmp_path / "rod.nrrd"
    _wide_volume(vol)
    r = subprocess.run([EXE, "render", "--volume", str(vol), "--density-fetch", "image", "--out",
                        str(tmp_path / "x.png"), "--quiet"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 5, (r.returncode, r.stderr)  # the device's limit (docs/usage.md's exit codes)
    cli = r.stderr.strip().splitlines()
    assert len(cli) == 1, r.stderr
    s = Server(["--volume", str(vol), "--port", str(free_port()), "--out-dir", str(tmp_path)], cwd=str(tmp_path))
    d = make_browser(900, 600)
    try:
        open_page(d, s.url)
        good = wait_still(d)
        set_state(d, "o_density_fetch", "image")
        msg = wait_for("the device's refusal", lambda: state(d, "error"), timeout=60)
        assert msg in cli[0] and len(msg) > 20, (msg, cli)
        assert d.find_element("id", "error").is_displayed()
        assert not differs(frame(d), good, min_pixels=1, min_step=0)  # the last good frame stays
        set_state(d, "o_density_fetch", "buffer")
        set_state(d, "o_gamma", 1.5)
        wait_for("a frame after the error", lambda: (lambda f: f and differs(f, good))(frame(d)), timeout=60)
        wait_for("the message cleared", lambda: state(d, "error") == "")
        assert s.proc.poll() is None
    finally:
        d.quit()
        s.stop()

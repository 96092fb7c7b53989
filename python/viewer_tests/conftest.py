"""The viewer's tests: Debian's python3 with Debian's Selenium drives Debian's headless Chromium
against a viewer server that runs in the viewer's venv (scripts/view.sh builds it), as a user's
browser would. Environment (scripts/test.sh's `viewer` pass sets them):
  VOLRENDER_VIEW_PYTHON  the venv's python (default build/viewer-venv/bin/python)
  VOLRENDER_EXE          the CLI, for the saved-scene replay (default build/volrender)
  PYTHONPATH             build/python, for the unit tests of the state (no browser, no trame)
"""
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
VIEW_PYTHON = os.environ.get("VOLRENDER_VIEW_PYTHON", os.path.join(ROOT, "build", "viewer-venv", "bin", "python"))
EXE = os.environ.get("VOLRENDER_EXE", os.path.join(ROOT, "build", "volrender"))
# A small volume keeps each frame cheap on a busy 2-core machine.
SCENE_ARGS = ["--procedural", "plume:32"]  # not symmetric: an orbit changes the picture


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """volrender-view in the venv: its URL (read from its stdout) and its log."""

    def __init__(self, args, cwd):
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)  # the venv's own module, not build/python's
        env.setdefault("POCL_CACHE_DIR", os.path.join(ROOT, "build", "pocl-cache"))
        self.proc = subprocess.Popen([VIEW_PYTHON, "-u", "-m", "volrender._viewer_cli", *args], cwd=cwd, env=env,
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines = []
        self.url = None
        got = threading.Event()

        def read():
            for line in self.proc.stdout:
                self.lines.append(line)
                if self.url is None and re.match(r"^http://\S+/\S*$", line.strip()):
                    self.url = line.strip()
                    got.set()
            got.set()

        threading.Thread(target=read, daemon=True).start()
        if not got.wait(120) or self.url is None:
            self.proc.kill()
            raise AssertionError("viewer did not print its URL:\n" + "".join(self.lines))

    @property
    def log(self):
        return "".join(self.lines)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


@pytest.fixture(scope="session")
def out_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("view-out")


@pytest.fixture(scope="session")
def server(out_dir):
    s = Server([*SCENE_ARGS, "--port", str(free_port()), "--out-dir", str(out_dir)], cwd=str(out_dir))
    yield s
    s.stop()


def make_browser(width=1100, height=800):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              f"--window-size={width},{height}"):
        opts.add_argument(a)
    d = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    d.set_script_timeout(30)
    return d


@pytest.fixture(scope="session")
def browser():
    d = make_browser()
    yield d
    d.quit()


# ---- page helpers (JavaScript run in the page)
FRAME_JS = """
const img = document.querySelector('#view img') || document.querySelector('.display-area img');
if (!img || !img.complete || !img.naturalWidth) return null;
const c = document.createElement('canvas'); c.width = 32; c.height = 32;
const g = c.getContext('2d'); g.drawImage(img, 0, 0, 32, 32);
return {src: img.src, w: img.naturalWidth, h: img.naturalHeight,
        px: Array.from(g.getImageData(0, 0, 32, 32).data)};
"""


def frame(d):
    return d.execute_script(FRAME_JS)


def state(d, key):
    return d.execute_script("return window.trame && window.trame.state.get(arguments[0]);", key)


def set_state(d, key, value):
    d.execute_script("window.trame.state.set(arguments[0], arguments[1]);", key, value)


def wait_for(what, fn, timeout=60, interval=0.1):
    end = time.monotonic() + timeout
    last = None
    while time.monotonic() < end:
        last = fn()
        if last:
            return last
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what} (last: {last!r})")


def open_page(d, url):
    d.get(url)
    wait_for("window.trame", lambda: d.execute_script("return !!(window.trame && window.trame.state)"))
    return wait_for("a frame", lambda: frame(d))


def ensure_page(d, url):
    if not (d.current_url or "").startswith(url.split("?")[0]):
        open_page(d, url)


def wait_still(d, timeout=60):
    """The still frame of the current state: the newest generation rendered full-size."""
    def ok():
        f = frame(d)
        return f if state(d, "still") and f and f["w"] == state(d, "view_w") else None
    return wait_for("the still frame", ok, timeout)


def differs(a, b, min_pixels=8, min_step=6):
    """At least min_pixels of the two 32x32 signatures differ by more than min_step in R+G+B
    (of 765): a changed picture, not encoder noise."""
    pa, pb = a["px"], b["px"]
    changed = sum(1 for i in range(0, len(pa), 4)
                  if abs(sum(pa[i:i + 3]) - sum(pb[i:i + 3])) > min_step)
    return changed >= min_pixels

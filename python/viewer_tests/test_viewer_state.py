"""The viewer's state -> scene mapping, without a browser or trame (volrender._viewer_state)."""
import json
import math
import os
import subprocess

import pytest

import volrender  # build/python's (scripts/test.sh sets PYTHONPATH)
from volrender import _viewer_state as vs

EXE = os.environ.get("VOLRENDER_EXE", os.path.join(os.path.dirname(__file__), "..", "..", "build", "volrender"))


@pytest.fixture()
def st():
    s = vs.ViewerState({"procedural": "sphere:16"}, {"blend": "composite"})
    s.set_volume(volrender.load(procedural="sphere:16"))
    return s


def test_controls_come_from_the_cli_table():
    names = {o["name"] for o in vs.client_options()}
    for n in ("blend", "classifier", "colormap", "opacity-points", "iso", "interp", "composite", "dt", "shadows",
              "light-offset", "headlight", "clip", "background", "gamma", "range"):
        assert n in names
    for n in ("tf", "out", "volume", "width", "height", "backend"):
        assert n not in names  # paths, outputs, the source, and what the viewer sets itself
    table = {o["name"]: o for o in vs.option_table()}
    assert vs.choices(table["blend"]) == ["composite", "mip", "minip", "average", "isosurface"] or \
        "isosurface" in vs.choices(table["blend"])
    assert "viridis" in vs.choices(table["colormap"])
    assert vs.control_kind(table["headlight"]) == "flag"
    assert vs.control_kind(table["light-offset"]) == "vec3"
    assert vs.control_kind(table["dt"]) == "float"


def test_refusals_keep_the_last_good_state(st):
    before = dict(st.options)
    for name, value in (("dt", -1.0), ("dt", float("nan")), ("dt", float("inf")), ("blend", "nope"),
                        ("no-such", 1), ("tf", "/etc/passwd"), ("width", 9), ("iso", {"a": 1}),
                        ("clip", ["q:0:1"])):
        with pytest.raises(vs.Refused):
            st.set(name, value)
        assert st.options == before, name
    st.set("blend", "mip")
    assert st.options["blend"] == "mip"


def test_orbit_zoom_pan_are_scene_keys(st):
    assert st.options["azimuth"] == 180.0  # the default view, as an orbit
    st.orbit(30, 100)
    assert st.options["azimuth"] == 210.0 and st.options["elevation"] == 89.0  # clamped
    st.zoom(2.0, 100, 100)
    fitted = vs.fitted_distance(st._volume, 30.0, 100, 100)
    assert st.options["distance"] == pytest.approx(2 * fitted, rel=1e-5)
    st.pan(10, 0, 100, 100)
    assert len(st.options["look-at"]) == 3
    st.reset_view()
    assert "distance" not in st.options and "look-at" not in st.options and st.options["azimuth"] == 180.0


def test_opacity_points_round_trip():
    assert vs.format_opacity_points([[1, 1], [0, 0], [0.5, 0.25]]) == "0:0,0.5:0.25,1:1"
    assert vs.parse_opacity_points("0:0,0.5:0.25,1:1") == [[0, 0], [0.5, 0.25], [1, 1]]
    for bad in ([], [[0, 2]], [[0, float("nan")]], [["a", 0]], [[0, 0, 0]], "0:0", [[True, 0]]):
        with pytest.raises(vs.Refused):
            vs.format_opacity_points(bad)


def test_dump_is_the_clis_scene_and_the_cli_replays_it(st, tmp_path):
    st.set("classifier", "tf")
    st.set("opacity-points", "0:0,0.4:0.1,1:0.9")
    st.set("clip", ["x:-0.3:0.4"])
    st.orbit(25, 15)
    text = st.dump(40, 30)
    scene = json.loads(text)
    assert scene["width"] == 40 and scene["height"] == 30 and scene["procedural"] == "sphere:16"
    assert scene["opacity-points"] == "0:0,0.4:0.1,1:0.9" and scene["clip"] == ["x:-0.3:0.4"]
    assert math.isclose(scene["azimuth"], 205.0)
    path = tmp_path / "s.json"
    path.write_text(text)
    if not os.path.exists(EXE):
        pytest.skip("no CLI build to replay with")
    # The CLI's --dump-scene of the replay is the same scene: the viewer writes the CLI's format.
    again = tmp_path / "again.json"
    subprocess.run([EXE, "render", "--scene", str(path), "--out", str(tmp_path / "x.png"), "--dump-scene",
                    str(again), "--quiet"], check=True, timeout=300)
    replay = json.loads(again.read_text())
    replay.pop("out", None)
    assert replay == scene
    # The module renders the same pixels from the dict the viewer keeps.
    img = volrender.Renderer().render(st._volume, st.render_scene(40, 30))
    png = volrender._volrender._encode(img.__array__(), img.encode, "png")
    assert png == (tmp_path / "x.png").read_bytes()


def test_media_is_a_client_choice_with_the_clis_refusals(st, tmp_path):
    """The media classifier's options come from the CLI table like every other; its bad values are
    refused with the last good state kept, and the state renders as the CLI renders its dump."""
    names = {o["name"] for o in vs.client_options()}
    for n in ("absorb", "scatter", "phase-g", "light-dir", "emission", "emission-scale"):
        assert n in names
    st.set("classifier", "media")
    st.set("absorb", [0.5, 1.0, 2.0])
    st.set("phase-g", 0.4)
    st.set("light-dir", [0.3, 1.0, 0.2])
    st.set("shadows", "rays")
    good = dict(st.options)
    for name, value in (("phase-g", 1.0), ("phase-g", float("nan")), ("absorb", [-1, 0, 0]),
                        ("scatter", [0, float("inf"), 0]), ("emission", "temperature"),  # sphere:16 has none
                        ("emission-range", [1, 1]), ("blend", "mip")):
        with pytest.raises(vs.Refused):
            st.set(name, value)
        assert st.options == good, name
    if not os.path.exists(EXE):
        pytest.skip("no CLI build to replay with")
    path = tmp_path / "m.json"
    path.write_text(st.dump(24, 20))
    subprocess.run([EXE, "render", "--scene", str(path), "--out", str(tmp_path / "m.png"), "--quiet"], check=True,
                   timeout=300)
    img = volrender.Renderer().render(st._volume, st.render_scene(24, 20))
    png = volrender._volrender._encode(img.__array__(), img.encode, "png")
    assert png == (tmp_path / "m.png").read_bytes()


def test_range_is_the_one_volume_option_a_client_changes(tmp_path):
    import numpy as np

    raw = tmp_path / "v.raw"
    np.linspace(0, 10, 8 * 8 * 8, dtype=np.float32).tofile(raw)
    vo = {"volume": str(raw), "dims": "8,8,8", "dtype": "float32"}
    s = vs.ViewerState(vo, {})
    s.set_volume(volrender.load(str(raw), dims="8,8,8", dtype="float32"))
    assert s.set("range", [1, 9]) is True
    assert s.volume_options["range"] == [1, 9]
    assert json.loads(s.dump())["range"] == [1, 9]
    with pytest.raises(vs.Refused):
        s.set("range", [float("nan"), 1])

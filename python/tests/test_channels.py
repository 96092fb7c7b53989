"""Channels (docs/media.md): Volume(density, channels={...}) keeps their values as stored, on the
density's shape; volrender.load(..., channel=[...]) reads them like the CLI's --channel."""
import numpy as np
import pytest

import volrender


def test_channels_from_arrays_are_stored_unmapped():
    density = np.arange(24, dtype=np.float32).reshape(2, 3, 4)
    temperature = (300 + np.arange(24)).reshape(2, 3, 4).astype(np.uint16)  # converted to float32
    v = volrender.Volume(density, channels={"temperature": temperature, "fuel": np.ones((2, 3, 4))})
    assert v.channel_names == ["temperature", "fuel"]
    got = v.channels()
    assert set(got) == {"temperature", "fuel"}
    assert got["temperature"].dtype == np.float32 and got["temperature"].shape == (2, 3, 4)
    np.testing.assert_array_equal(got["temperature"], temperature.astype(np.float32))
    np.testing.assert_array_equal(v.channel("fuel"), np.ones((2, 3, 4), np.float32))
    assert v.densities().max() == 1.0  # the density mapped as ever
    assert volrender.Volume(density).channels() == {}
    assert v.color() is None  # only a .vdb's `color` grid gives one


@pytest.mark.parametrize("channels, message", [
    ({"t": np.zeros((2, 3, 5), np.float32)}, "channel 't' has shape (2, 3, 5), the density (2, 3, 4)"),
    ({"density": np.zeros((2, 3, 4), np.float32)}, "'density' is the volume itself"),
    ({"a b": np.zeros((2, 3, 4), np.float32)}, "a channel name is letters, digits"),
    ({"t": np.zeros((2, 3), np.float32)}, "expected a 3-D array"),
    ({"t": np.full((2, 3, 4), np.nan, np.float32)}, "24 NaN or Inf values"),
    ([np.zeros((2, 3, 4))], "channels must be a dict"),
])
def test_bad_channels(channels, message):
    with pytest.raises(volrender.InputError) as e:
        volrender.Volume(np.zeros((2, 3, 4), np.float32), channels=channels)
    assert message in str(e.value) and e.value.exit_code == 2


def test_unknown_channel_names_the_channels():
    v = volrender.Volume(np.zeros((2, 2, 2), np.float32), channels={"temperature": np.zeros((2, 2, 2))})
    with pytest.raises(volrender.InputError, match=r"no channel named 'heat' \(channels: temperature\)"):
        v.channel("heat")


def test_load_with_channel_files(tmp_path, cli):
    # simulate writes both channels; load reads the temperature beside the density.
    out = tmp_path / "s.nrrd"
    cli("simulate", "--backend", "reference", "--dims", "8,12,8", "--steps", "2", "--pressure-iterations", "4", "--out", out)
    density, temperature = tmp_path / "s_0000.nrrd", tmp_path / "s_temperature_0000.nrrd"
    v = volrender.load(density, channel=[f"temperature={temperature}"])
    assert v.channel_names == ["temperature"]
    t = v.channel("temperature")
    assert t.shape == (8, 12, 8) and t.max() > 0.1
    with pytest.raises(volrender.InputError, match="only a .vdb or .nvdb volume has grids of its own"):
        volrender.load(density, channel=["temperature"])
    vdb = tmp_path / "s.vdb"
    cli("simulate", "--backend", "reference", "--dims", "8,12,8", "--steps", "2", "--pressure-iterations", "4", "--out", vdb)
    w = volrender.load(tmp_path / "s_0000.vdb", channel=["temperature"], vdb_box=(0, 0, 0, 7, 11, 7))
    np.testing.assert_array_equal(w.channel("temperature"), t)
    assert w.color() is None

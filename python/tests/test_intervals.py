# Intervals: sampling equals the tool's `sample`, round trips, tracks as lists and columns,
# charts equal the tool's `render` bytes, and located errors.
import json

import numpy as np
import pytest

import maherp


def test_sample_equals_the_tool(tmp_path, cli, coffee):
    coffee.save(tmp_path / "c.json")
    cli("sample", tmp_path / "c.json", "--seed", 3, "--duration", "20s", "-o", tmp_path / "s.json")
    ours = coffee.sample(3, 20.0)
    assert ours == maherp.Intervals.read(tmp_path / "s.json")
    assert ours.to_json() == (tmp_path / "s.json").read_text()
    assert coffee.sample(3, samples=2000) == ours  # 20 s at 100 Hz
    assert coffee.sample(4, 20.0) != ours


def test_sample_with_evidence_equals_the_tool(tmp_path, cli, coffee):
    coffee.save(tmp_path / "c.json")
    cli("sample", tmp_path / "c.json", "--seed", 5, "--duration", "3s", "-o", tmp_path / "s.json",
        "--evidence", tmp_path / "e.csv", "--evidence-noise", "margin=1.5,sd=0.5", "-q")
    truth, ev = coffee.sample_with_evidence(5, 3.0, margin=1.5, sd=0.5)
    assert truth == maherp.Intervals.read(tmp_path / "s.json")
    L = len(coffee.labels)
    assert ev.shape == (300, L) and ev.dtype == np.float64
    # The CSV read independently: header t then the level-0 labels in index order.
    lines = (tmp_path / "e.csv").read_text().splitlines()
    header = lines[0].split(",")
    level0 = [l for l, h in zip(coffee.labels, coffee.label_levels) if h == 0]
    assert header == ["t"] + level0
    csv = np.array([[float(x) for x in line.split(",")[1:]] for line in lines[1:]])
    np.testing.assert_array_equal(ev[:, : len(level0)], csv)
    assert (ev[:, len(level0):] == 0).all()
    np.testing.assert_array_equal(coffee.read_evidence(tmp_path / "e.csv"), ev)
    coffee.write_evidence(tmp_path / "e2.csv", ev)
    assert (tmp_path / "e2.csv").read_text() == (tmp_path / "e.csv").read_text()


def test_tracks_as_lists_and_columns(coffee):
    iv = coffee.sample(1, 10.0)
    j = json.loads(iv.to_json())
    assert iv.track_names == [t["name"] for t in j["tracks"]] == ["sampled"]
    items = iv.track("sampled")
    assert [(i.label, i.level, i.stream, i.start, i.end) for i in items] == [
        (x["label"], x["level"], x.get("stream"), x["start"], x["end"]) for x in j["tracks"][0]["intervals"]
    ]
    cols = iv.columns()
    assert list(cols["label"]) == [i.label for i in items]
    assert list(cols["stream"]) == [i.stream or "" for i in items]
    assert cols["start"].dtype == np.int64 and (cols["end"] > cols["start"]).all()
    np.testing.assert_array_equal(cols["level"], [i.level for i in items])
    np.testing.assert_array_equal(cols["confidence"], 1.0)
    with pytest.raises(KeyError, match="no track 'x'"):
        iv.track("x")


def test_built_from_python_and_round_trip(tmp_path):
    iv = maherp.Intervals("demo", 0.01, labels=["a", "b"])
    iv.add_track("truth", [maherp.Interval("a", 0, 10, stream="s"), maherp.Interval("b", 10, 30, stream="s")])
    iv.add_track("guess", [maherp.Interval("b", 0, 30, stream="s", confidence=0.5)], index=0)
    assert iv.track_names == ["guess", "truth"]
    iv.write(tmp_path / "i.json")
    back = maherp.Intervals.read(tmp_path / "i.json")
    assert back == iv
    assert maherp.Intervals.from_json(iv.to_json()) == iv
    assert back.track("guess")[0].confidence == 0.5
    iv.remove_track("guess")
    assert iv.track_names == ["truth"]
    with pytest.raises(ValueError, match="already"):
        iv.add_track("truth", [])


def test_invalid_intervals_raise_format_error():
    iv = maherp.Intervals("demo", 0.01)
    iv.add_track("t", [maherp.Interval("a", 10, 5)])
    with pytest.raises(maherp.FormatError) as e:
        iv.to_json()
    assert e.value.location.startswith("/tracks/0/intervals/0")
    with pytest.raises(maherp.FormatError) as e:
        maherp.Intervals.from_json('{"format": "maherp.intervals", "version": 1, "task": "x", "dt": -1, "tracks": []}')
    assert e.value.location == "/dt"
    with pytest.raises(ValueError):
        maherp.Intervals("x", 0.0)


def test_render_equals_the_tool(tmp_path, cli, coffee):
    iv = coffee.sample(2, 10.0)
    iv.write(tmp_path / "s.json")
    cli("render", tmp_path / "s.json", "-o", tmp_path / "tool.png", "--width", 800, "--title", "t")
    png = iv.render(width=800, title="t")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert png == (tmp_path / "tool.png").read_bytes()
    assert iv.render(tmp_path / "ours.png", width=800, title="t") is None
    assert (tmp_path / "ours.png").read_bytes() == png
    assert iv._repr_png_() == iv.render()
    with pytest.raises(ValueError):
        iv.render(width=10)

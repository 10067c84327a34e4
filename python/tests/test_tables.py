# Tables: loading JSON and binary, round trips, and the contents as lists and arrays checked
# against the JSON file read with the json module and against closed forms.
import json

import numpy as np
import pytest

import maherp
from conftest import TASKS

# Allen converse: before <-> after, meets <-> met_by, ..., equals itself (bits 0..12).
CONVERSE = [7, 8, 9, 10, 11, 12, 6, 0, 1, 2, 3, 4, 5]


def converse(mask):
    return sum(1 << CONVERSE[k] for k in range(13) if mask & (1 << k))


def test_the_tool_files_load_and_equal_compile(tmp_path, cli, coffee):
    cli("compile", TASKS / "coffee.task", "-o", tmp_path / "c.json", "-q")
    cli("compile", TASKS / "coffee.task", "-o", tmp_path / "c.bin", "--format", "binary", "-q")
    a = maherp.Tables.load(tmp_path / "c.json")
    b = maherp.Tables.load(str(tmp_path / "c.bin"))
    assert a == b
    assert a.to_json() == (tmp_path / "c.json").read_text()
    assert a.to_bytes() == (tmp_path / "c.bin").read_bytes()
    assert maherp.compile(TASKS / "coffee.task", name=a.source_file) == a


def test_round_trips(tmp_path, coffee):
    assert maherp.Tables.from_json(coffee.to_json()) == coffee
    assert maherp.Tables.from_bytes(coffee.to_bytes()) == coffee
    assert maherp.Tables.from_bytes(coffee.to_json().encode()) == coffee
    coffee.save(tmp_path / "t.bin", format="binary")
    coffee.save(tmp_path / "t.json")
    assert maherp.Tables.load(tmp_path / "t.bin") == coffee
    assert maherp.Tables.load(tmp_path / "t.json") == coffee
    with pytest.raises(ValueError, match="json or binary"):
        coffee.save(tmp_path / "t.x", format="yaml")


def test_contents_match_the_json(coffee):
    j = json.loads(coffee.to_json())
    assert coffee.task == j["task"] == "coffee"
    assert coffee.dt == j["dt"]
    assert coffee.labels == [l["name"] for l in j["labels"]]
    assert list(coffee.label_levels) == [l["level"] for l in j["labels"]]
    assert [s["name"] for s in coffee.streams] == [s["name"] for s in j["streams"]]
    assert len(coffee.composites) == len(j["composites"])
    assert coffee.find_label("pour") == coffee.labels.index("pour")
    assert coffee.find_label("nothing") is None


def test_streams_are_distributions(coffee):
    for s in coffee.streams:
        n = len(s["labels"])
        assert s["transitions"].shape == (n, n + 1)
        np.testing.assert_allclose(s["transitions"].sum(axis=1), 1.0, atol=1e-9)
        np.testing.assert_allclose(s["initial"].sum(), 1.0, atol=1e-9)


def test_durations_closed_forms(coffee):
    for d in coffee.durations:
        pmf, surv, haz = d["pmf"], d["survival"], d["hazard"]
        assert len(pmf) == d["max"] - d["min"] + 1
        np.testing.assert_allclose(pmf.sum(), 1.0, atol=1e-9)
        # S(d) = sum_{k >= d} p(k); h(d) = p(d) / S(d)
        np.testing.assert_allclose(surv, np.cumsum(pmf[::-1])[::-1], atol=1e-12)
        np.testing.assert_allclose(haz, np.where(surv > 0, pmf / np.where(surv > 0, surv, 1), 1), atol=1e-12)
    first = coffee.duration(coffee.labels[0])
    np.testing.assert_array_equal(first["pmf"], coffee.durations[0]["pmf"])
    with pytest.raises(KeyError):
        coffee.duration("nothing")
    with pytest.raises(IndexError):
        coffee.duration(10_000)


def test_admissible_masks_are_converse_symmetric(coffee):
    a = coffee.admissible
    L = len(coffee.labels)
    assert a.shape == (L, L) and a.dtype == np.uint16
    for i in range(L):
        for j in range(L):
            assert a[j, i] == converse(int(a[i, j]))
    assert (a != 0).any()
    for c in coffee.composites:
        S = len(c["slots"])
        assert c["relations"].shape == (S, S)
        for i in range(S):
            assert c["relations"][i, i] == 1 << 6  # the diagonal is equals
            for j in range(S):
                assert c["relations"][j, i] == converse(int(c["relations"][i, j]))


def test_bad_tables_raise_format_error_with_the_location(coffee):
    j = json.loads(coffee.to_json())
    j["labels"][1]["duration"]["pmf"][0] = -0.5
    with pytest.raises(maherp.FormatError) as e:
        maherp.Tables.from_json(json.dumps(j))
    assert e.value.location.startswith("/labels/1/duration")
    assert "/labels/1/duration" in str(e.value)
    with pytest.raises(maherp.FormatError):
        maherp.Tables.from_bytes(b"MAHERPTB" + b"\0" * 40)
    with pytest.raises(FileNotFoundError):
        maherp.Tables.load("/nonexistent/tables.json")

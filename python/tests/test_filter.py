# The filter from Python: equal to `maherp filter` on the same evidence file (beliefs to 1e-12,
# the same segmentation), step equal to run, prediction, shape and dtype errors, and the GIL
# released while it runs.
import json
import threading
import time

import numpy as np
import pytest

import maherp


def normalise(rows):
    # What the tool does to every belief row before writing it (docs/filter.md): clip to [0, 1],
    # divide by the sum.
    rows = np.clip(np.nan_to_num(rows, nan=0.0), 0.0, 1.0)
    return rows / rows.sum(axis=1, keepdims=True)


@pytest.fixture(scope="module")
def tool_run(tmp_path_factory, cli, coffee):
    d = tmp_path_factory.mktemp("filter")
    coffee.save(d / "c.json")
    cli("sample", d / "c.json", "--seed", 1, "--duration", "8s", "-o", d / "truth.json",
        "--evidence", d / "e.csv", "--evidence-noise", "margin=1,sd=1", "-q")
    cli("filter", d / "c.json", "--evidence", d / "e.csv", "-o", d / "f.json", "--horizon", "50samples",
        "--composite-samples", 0, "-q")
    return d, coffee.read_evidence(d / "e.csv"), json.loads((d / "f.json").read_text())


def test_beliefs_equal_the_tool(tool_run, coffee):
    d, ev, out = tool_run
    f = maherp.Filter(coffee, composite_samples=0)
    r = f.run(ev)
    assert f.samples_seen == len(ev)
    blocks = {b["stream"]: b for b in out["beliefs"] if b.get("stream")}
    assert len(r["streams"]) == len(coffee.streams) == len(blocks)
    for s, ours in zip(coffee.streams, r["streams"]):
        block = blocks[s["name"]]
        assert block["labels"] == [coffee.labels[l] for l in s["labels"]] + ["(ended)"]
        theirs = np.array(block["values"])
        assert ours.shape == theirs.shape == (len(ev), len(s["labels"]) + 1)
        np.testing.assert_allclose(normalise(ours), theirs, rtol=0, atol=1e-12)
    # The same MAP segmentation as the tool's `inferred` track.
    inferred = f.map_segmentation()
    tool = [t for t in out["tracks"] if t["name"] == "inferred"][0]["intervals"]
    assert [(i.label, i.level, i.stream, i.start, i.end) for i in inferred.track()] == [
        (x["label"], x["level"], x.get("stream"), x["start"], x["end"]) for x in tool
    ]
    for i, x in zip(inferred.track(), tool):
        assert abs(i.confidence - x["confidence"]) <= 1e-12


def test_recognise_equals_the_tool_file(tool_run, coffee):
    d, ev, out = tool_run
    file, info = maherp.recognise(coffee, ev, horizon=50, composite_samples=0)
    assert json.loads(file.to_json()) == out
    assert info["mode"] in ("exact", "factorised")
    assert np.isfinite(info["log_evidence"])


def test_step_equals_run(coffee):
    _, ev = coffee.sample_with_evidence(2, 2.0, margin=1, sd=1)
    a = maherp.Filter(coffee, composite_samples=0)
    r = a.run(ev)
    b = maherp.Filter(coffee, composite_samples=0)
    for t in range(len(ev)):
        ok = b.step(ev[t])
        assert ok == (not r["contradicted"][t])
        assert b.log_evidence == r["log_evidence"][t]
        for s in range(len(coffee.streams)):
            np.testing.assert_array_equal(b.label_posterior(s), r["streams"][s][t, :-1])
            assert b.stream_ended_probability(s) == r["streams"][s][t, -1]
        for level, arr in r["levels"].items():
            np.testing.assert_array_equal(b.composite_active(level), arr[t])
    assert a.log_evidence == b.log_evidence
    # Row sums: the labels and `ended` of a stream are a distribution.
    for arr in r["streams"]:
        np.testing.assert_allclose(arr.sum(axis=1), 1.0, atol=1e-9)
    # Reset starts over: the same run gives the same numbers.
    a.reset()
    assert a.samples_seen == 0
    np.testing.assert_array_equal(a.run(ev)["log_evidence"], r["log_evidence"])


def test_accessors_and_prediction(coffee):
    _, ev = coffee.sample_with_evidence(3, 3.0)
    f = maherp.Filter(coffee, composite_samples=0)
    f.run(ev)
    name = coffee.streams[0]["name"]
    np.testing.assert_array_equal(f.label_posterior(name), f.label_posterior(0))
    rl = f.run_length_posterior(0)
    assert rl.ndim == 1 and abs(rl.sum() - (1 - f.stream_ended_probability(0))) < 1e-9
    assert 0 <= f.end_now_probability(0) <= 1
    p = f.predict(100)
    assert len(p["streams"]) == len(coffee.streams)
    for s, ps in zip(coffee.streams, p["streams"]):
        assert len(ps["next_label"]) == len(s["labels"]) + 1
        assert abs(ps["next_label"].sum() - 1) < 1e-9 or ps["next_label"].sum() == 0
    for i in p["intervals"].track("predicted"):
        assert len(ev) <= i.start < i.end <= len(ev) + 100 + 1
    sm = f.smooth()
    assert sm[0].shape == (len(ev), len(coffee.streams[0]["labels"]) + 1)
    np.testing.assert_allclose(sm[0].sum(axis=1), 1.0, atol=1e-9)
    assert len(f.fixed_lag_labels()) == len(coffee.streams)
    with pytest.raises(KeyError):
        f.label_posterior("nothing")
    with pytest.raises(IndexError):
        f.label_posterior(99)
    with pytest.raises(IndexError):
        f.composite_active(0)
    with pytest.raises(ValueError):
        f.predict(-1)


def test_shape_and_dtype_errors_name_the_expected_shape(coffee):
    L = len(coffee.labels)
    f = maherp.Filter(coffee, composite_samples=0)
    with pytest.raises(ValueError, match=rf"shape \(T, {L}\), not \(5, 3\)"):
        f.run(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=rf"shape \(T, {L}\), not \({L},\)"):
        f.run(np.zeros(L))
    with pytest.raises(ValueError, match=rf"floating-point array of shape \(T, {L}\), not dtype int64"):
        f.run(np.zeros((5, L), dtype=np.int64))
    with pytest.raises(ValueError, match=rf"shape \({L},\)"):
        f.step(np.zeros(L + 1))
    with pytest.raises(ValueError):
        f.step("not numbers")
    with pytest.raises(ValueError, match="mode"):
        maherp.Filter(coffee, mode="fast")
    assert f.samples_seen == 0  # nothing was stepped
    # Accepted: float32, non-contiguous views and lists.
    ev = np.zeros((4, 2 * L))[:, ::2].astype(np.float32)
    assert f.run(ev)["log_evidence"].shape == (4,)
    assert f.step([0.0] * L) in (True, False)


def test_the_gil_is_released_while_running(reaching):
    _, ev = reaching.sample_with_evidence(1, samples=20000, margin=1, sd=1)
    f = maherp.Filter(reaching, composite_samples=0, history=len(ev))
    count = 0
    stop = False

    def spin():
        nonlocal count
        while not stop:
            count += 1

    worker = threading.Thread(target=spin)
    worker.start()
    try:
        time.sleep(0.05)
        before = count
        t0 = time.perf_counter()
        f.run(ev)
        elapsed = time.perf_counter() - t0
        during = count - before
    finally:
        stop = True
        worker.join()
    # Holding the GIL for the whole run would let the other thread add at most a handful.
    assert elapsed > 0.01
    assert during > 1000, (during, elapsed)


def test_a_second_thread_cannot_step_a_running_filter(reaching):
    # While `run` works with the GIL released, a `step` from another thread is refused with
    # RuntimeError and steps nothing; the run goes on undisturbed. Steps that get in are those
    # before the run takes the filter (none can after the first refusal: the loop stops there).
    # On a fast machine the run may end before the first step meets it: then again, on evidence
    # twice as long.
    samples = 20000
    for attempt in range(5):
        _, ev = reaching.sample_with_evidence(1, samples=samples, margin=1, sd=1)
        f = maherp.Filter(reaching, composite_samples=0, history=len(ev))
        results, errors, accepted = [], [], 0
        t = threading.Thread(target=lambda: results.append(f.run(ev)))
        t.start()
        time.sleep(0.01)
        while t.is_alive():
            try:
                f.step(ev[0])
            except RuntimeError as e:
                errors.append(str(e))
                break
            accepted += 1
        t.join()
        if errors:
            break
        samples *= 2
    assert errors, f"no step met the running filter in {attempt + 1} runs (last {len(ev)} samples)"
    assert "in use by another thread" in errors[0]
    assert len(results) == 1
    # The refused step stepped nothing: the filter saw the accepted steps and the run's samples.
    assert f.samples_seen == accepted + len(ev)
    # The run's beliefs are those of a filter stepped as often first and then run alone.
    ref = maherp.Filter(reaching, composite_samples=0, history=len(ev))
    for _ in range(accepted):
        ref.step(ev[0])
    expected = ref.run(ev)
    np.testing.assert_array_equal(results[0]["log_evidence"], expected["log_evidence"])
    for ours, theirs in zip(results[0]["streams"], expected["streams"]):
        np.testing.assert_array_equal(ours, theirs)

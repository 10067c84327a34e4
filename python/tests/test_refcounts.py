# No leaks: 10,000 calls of the hot entry points (and of their error paths) leave the reference
# counts of their arguments as they were and Python's traced memory flat.
import gc
import sys
import tracemalloc

import numpy as np
import pytest

import maherp

CALLS = 10_000

# A task small enough that 10,000 filter steps take a fraction of a second.
TINY = """task tiny {
  sampling 100 Hz;
  streams arm;
  level 0 moves {
    label a, b on arm duration uniform(2 samples, 5 samples);
  }
}
"""


@pytest.fixture(scope="module")
def tiny():
    return maherp.compile(TINY)


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def growth(fn, calls=CALLS):
    """Bytes of Python memory still allocated after `calls` calls (after a warm-up), and the growth
    of the resident set over `calls` more calls without tracing (which also sees C++ leaks)."""
    for _ in range(100):
        fn()
    gc.collect()
    tracemalloc.start()
    before, _ = tracemalloc.get_traced_memory()
    for _ in range(calls):
        fn()
    gc.collect()
    after, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resident_bytes()
    for _ in range(calls):
        fn()
    gc.collect()
    assert resident_bytes() - rss < 2 * 1024 * 1024
    return after - before


def test_step_and_beliefs_do_not_leak(tiny):
    f = maherp.Filter(tiny, history=16)
    row = np.array([-1.0, -2.0])
    refs = sys.getrefcount(row)

    def call():
        f.step(row)
        f.label_posterior(0)
        f.run_length_posterior("arm")

    assert growth(call) < 16 * 1024
    assert sys.getrefcount(row) == refs


def test_run_does_not_leak(tiny):
    f = maherp.Filter(tiny, history=16)
    ev = np.full((4, 2), -1.0)
    refs = sys.getrefcount(ev)
    assert growth(lambda: f.run(ev)) < 16 * 1024
    assert sys.getrefcount(ev) == refs


def test_error_paths_do_not_leak(tiny):
    f = maherp.Filter(tiny, history=16)
    bad = np.zeros((3, 5))
    refs = sys.getrefcount(bad)

    def call():
        with pytest.raises(ValueError):
            f.run(bad)
        with pytest.raises(ValueError):
            f.step(bad)

    assert growth(call) < 16 * 1024
    assert sys.getrefcount(bad) == refs


def test_tables_and_intervals_accessors_do_not_leak(coffee):
    iv = coffee.sample(1, 0.3)
    refs = sys.getrefcount(coffee), sys.getrefcount(iv)

    def call():
        coffee.labels
        coffee.admissible
        iv.track()
        iv.columns()

    assert growth(call) < 16 * 1024
    assert (sys.getrefcount(coffee), sys.getrefcount(iv)) == refs


def test_filters_release_their_tables(tiny):
    refs = sys.getrefcount(tiny)
    for _ in range(CALLS):
        maherp.Filter(tiny, history=16).step(np.zeros(2))
    gc.collect()
    assert sys.getrefcount(tiny) == refs


def test_format_errors_do_not_leak():
    def call():
        with pytest.raises(maherp.FormatError):
            maherp.Tables.from_json("{}")

    assert growth(call, calls=CALLS) < 16 * 1024

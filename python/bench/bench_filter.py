#!/usr/bin/env python3
"""The filter over 10 minutes of 250 Hz synthetic evidence of the bundled reaching task from
Python (Filter.run: one call, the GIL released, beliefs returned as arrays), the figure to set
against the C++ benchmark bench_filter_recording on the same evidence (same seed, length and
noise). Prints the median, minimum and maximum CPU time of --repetitions runs.

    PYTHONPATH=build/release/python python3 python/bench/bench_filter.py [--repetitions 5]"""
import argparse
import os
import statistics
import sys
import time

import maherp

SEED, SAMPLES, MARGIN, SD = 1, 150_000, 1.0, 1.0  # as in bench/bench_filter_recording.cpp


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--step", action="store_true", help="also time Filter.step called per sample")
    a = p.parse_args()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    tables = maherp.compile(os.path.join(root, "tasks", "reaching.task"))
    _, evidence = tables.sample_with_evidence(SEED, samples=SAMPLES, margin=MARGIN, sd=SD)

    def run_once():
        f = maherp.Filter(tables, composite_samples=0, history=SAMPLES)
        f.run(evidence)
        return f

    def step_once():
        f = maherp.Filter(tables, composite_samples=0, history=SAMPLES)
        for row in evidence:
            f.step(row)
        return f

    runs = [("Filter.run", run_once)] + ([("Filter.step per sample", step_once)] if a.step else [])
    for name, fn in runs:
        cpu = []
        for _ in range(a.repetitions):
            t0 = time.process_time()
            fn()
            cpu.append(time.process_time() - t0)
        ms = [1000 * x for x in cpu]
        print(f"{name}: {SAMPLES} samples, CPU median {statistics.median(ms):.1f} ms "
              f"(min {min(ms):.1f}, max {max(ms):.1f}, {a.repetitions} runs; "
              f"{1e6 * statistics.median(cpu) / SAMPLES:.2f} us per sample)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

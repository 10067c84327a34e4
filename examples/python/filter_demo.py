#!/usr/bin/env python3
"""Checks a task, samples a timeline with synthetic evidence, runs the recursive filter over that
evidence from Python and draws truth against inferred in one timeline chart.

    python3 examples/python/filter_demo.py [TASK] [--seconds 30] [--seed 1] [--margin 1 --sd 1]
                                           [--numpy-noise] [--out out/python]

With --numpy-noise the evidence is built here with NumPy (0 for the true label of each stream,
-margin for the others, plus Gaussian noise) instead of by the library's noise model."""
import argparse
import os
import sys

import numpy as np

import maherp


def numpy_evidence(tables, truth, samples, margin, sd, seed):
    """Evidence [T, L]: per sample, 0 for each stream's true label and -margin for its other
    labels, plus sd times a standard normal draw (composite columns stay 0)."""
    rng = np.random.default_rng(seed)
    L = len(tables.labels)
    ev = np.zeros((samples, L))
    level0 = tables.label_levels == 0
    ev[:, level0] = -margin
    cols = truth.columns()
    for label, level, start, end in zip(cols["label"], cols["level"], cols["start"], cols["end"]):
        if level == 0:
            ev[start:min(end, samples), tables.labels.index(label)] = 0.0
    ev[:, level0] += sd * rng.standard_normal((samples, int(level0.sum())))
    return ev


def frame_labels(intervals, track, tables, samples):
    """Per stream, the label index at every sample (-1 where no segment covers it)."""
    out = np.full((len(tables.streams), samples), -1)
    names = [s["name"] for s in tables.streams]
    for i in intervals.track(track):
        if i.level == 0 and i.stream in names:
            out[names.index(i.stream), i.start:min(i.end, samples)] = tables.labels.index(i.label)
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("task", nargs="?", default=os.path.join(here, "..", "..", "tasks", "coffee.task"))
    p.add_argument("--seconds", type=float, default=30.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--margin", type=float, default=1.0)
    p.add_argument("--sd", type=float, default=1.0)
    p.add_argument("--numpy-noise", action="store_true")
    p.add_argument("--out", default="out/python")
    a = p.parse_args()

    # 1. Check: every diagnostic with its position; stop on errors.
    diagnostics = maherp.check(a.task)
    for d in diagnostics:
        print(d.text, end="", file=sys.stderr)
    if any(d.severity == "error" for d in diagnostics):
        return 1
    tables = maherp.compile(a.task)
    name = tables.task
    print(f"{a.task}: {len(tables.labels) - len(tables.composites)} labels, "
          f"{len(tables.composites)} composites, {len(tables.streams)} streams")

    # 2. Sample a timeline and evidence for it.
    truth, evidence = tables.sample_with_evidence(a.seed, a.seconds, margin=a.margin, sd=a.sd)
    samples = evidence.shape[0]
    if a.numpy_noise:
        evidence = numpy_evidence(tables, truth, samples, a.margin, a.sd, a.seed)
    print(f"sampled {samples} samples (seed {a.seed}), evidence {evidence.shape}, "
          f"{'NumPy' if a.numpy_noise else 'library'} noise margin={a.margin} sd={a.sd}")

    # 3. Filter: beliefs per sample as arrays, then the MAP segmentation.
    f = maherp.Filter(tables, composite_samples=0, history=samples)
    beliefs = f.run(evidence)
    inferred = f.map_segmentation()
    print(f"filter: {f.mode} mode, log p(X) = {f.log_evidence:.6g}, "
          f"{len(f.contradictions)} contradictions")
    true_frames = frame_labels(truth, "sampled", tables, samples)
    map_frames = frame_labels(inferred, "inferred", tables, samples)
    for s, stream in enumerate(tables.streams):
        # The filtered (not smoothed) most probable label, from the belief arrays.
        b = beliefs["streams"][s]
        filtered = np.where(b[:, :-1].max(axis=1) >= b[:, -1],
                            np.asarray(stream["labels"])[b[:, :-1].argmax(axis=1)], -1)
        print(f"  {stream['name']}: frame accuracy MAP {np.mean(map_frames[s] == true_frames[s]):.1%}, "
              f"filtered {np.mean(filtered == true_frames[s]):.1%}")

    # 4. Truth against inferred in one chart (the library's PNG renderer).
    chart = maherp.Intervals(name, tables.dt, labels=tables.labels)
    chart.add_track("truth", truth.track("sampled"))
    chart.add_track("inferred", inferred.track("inferred"))
    os.makedirs(a.out, exist_ok=True)
    png = os.path.join(a.out, f"{name}.truth-inferred.png")
    chart.render(png, title=f"{name}: truth against inferred (Python)")
    np.save(os.path.join(a.out, f"{name}.beliefs-{tables.streams[0]['name']}.npy"), beliefs["streams"][0])
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

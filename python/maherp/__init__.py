"""maherp: MA-HERP task checking, runtime tables, sampling, the recursive filter, predictors and
timeline charts from Python, with NumPy arrays (docs/python.md)."""

from ._maherp import (
    Classifier,
    Diagnostic,
    Error,
    FormatError,
    Filter,
    Forecaster,
    Interval,
    Intervals,
    Note,
    Position,
    TaskError,
    Tables,
    check,
    compile,
    load_dataset,
    recognise,
)

__all__ = [
    "Classifier",
    "Diagnostic",
    "Error",
    "FormatError",
    "Filter",
    "Forecaster",
    "Interval",
    "Intervals",
    "Note",
    "Position",
    "TaskError",
    "Tables",
    "check",
    "compile",
    "load_dataset",
    "recognise",
]

"""Input checks shared by the chaos indicators."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...errors import InputError

Flow = Callable[[np.ndarray, float, float], np.ndarray]
"""A flow map ``flow(y0, t0, T) -> y(t0 + T)`` (states and times in SI units)."""


# input checks (series: vibroacoustic._validate.series_1d, which, unlike analysis._checks.check_signal, accepts
# a constant series, as the 0-1 test must)
def _check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise InputError("rng must be a numpy.random.Generator, e.g. numpy.random.default_rng(0)")
    return rng

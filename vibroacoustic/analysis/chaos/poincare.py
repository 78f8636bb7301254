"""Poincaré sections at a forcing period: stroboscopic sampling, distinct points, period detection."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..._validate import positive as _positive
from ..._validate import series_1d
from ...errors import InputError


# ---------------------------------------------------------------------------------------------------------------
# Poincaré sections
# ---------------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PoincareSection:
    """A stroboscopic Poincaré section of a trajectory and its point count.

    Attributes
    ----------
    times : ndarray, shape (n,)
        Strobe times t0 + k·T (s).
    points : ndarray, shape (n, 2)
        Section points (x, ẋ) in the units of the input (e.g. m and m/s).
    period : float
        Strobe period T (s), the shaft period for a rotor.
    scale : ndarray, shape (2,)
        Attractor size per coordinate: peak-to-peak of x and ẋ over the whole input trajectory (input units).
        Distances between section points are measured after dividing by it.
    tolerance : float
        Two section points are the same point when their normalised distance is at most this (fraction of the
        attractor size).
    n_distinct : int
        Number of distinct section points (leader clustering with radius ``tolerance``, :func:`distinct_points`).
    periodicity : int
        Smallest p ≤ ``max_period`` with ‖P_{k+p} − P_k‖ ≤ tolerance for every k (:func:`detect_period`);
        0 when no such p exists (quasi-periodic, chaotic, or a transient not yet decayed).
    """

    times: np.ndarray
    points: np.ndarray
    period: float
    scale: np.ndarray
    tolerance: float
    n_distinct: int
    periodicity: int

    @property
    def n_points(self) -> int:
        """Number of section points (strobe instants)."""
        return int(self.points.shape[0])

    @property
    def kind(self) -> str:
        """``"period-p"`` when a period was detected, else ``"aperiodic"``."""
        return f"period-{self.periodicity}" if self.periodicity > 0 else "aperiodic"

    @property
    def normalised(self) -> np.ndarray:
        """Section points divided by :attr:`scale` (dimensionless), shape (n, 2)."""
        return self.points / self.scale


def _normalise(points: np.ndarray, scale) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    if scale is None:
        scale = np.ptp(p, axis=0)
    s = np.array(scale, dtype=float).reshape(-1)
    if s.size == 1:
        s = np.full(p.shape[1], s[0])
    if s.size != p.shape[1]:
        raise InputError(f"scale has {s.size} entries for points of dimension {p.shape[1]}")
    s = np.where(s > 0, s, 1.0)
    return p / s


def distinct_points(points, tolerance: float = 1e-2, scale=None) -> int:
    """Number of distinct points of a set, by leader clustering.

    Points are visited in order; a point farther than ``tolerance`` from every leader found so far becomes a
    new leader. For a period-p orbit this gives p; for a quasi-periodic or chaotic section it grows with the
    number of points.

    Parameters
    ----------
    points : array_like, shape (n, d) or (n,)
        The points (any units).
    tolerance : float
        Radius of a cluster, as a fraction of ``scale`` (dimensionless).
    scale : array_like, shape (d,) or float, optional
        Size of the attractor per coordinate (units of ``points``); default: the peak-to-peak of ``points``
        (a zero range counts as 1).

    Returns
    -------
    int
        Number of leaders.
    """
    tol = _positive("tolerance", tolerance)
    p = _normalise(points, scale)
    leaders: list[np.ndarray] = []
    lead = np.empty((0, p.shape[1]))
    for row in p:
        if lead.shape[0] == 0 or np.min(np.linalg.norm(lead - row, axis=1)) > tol:
            leaders.append(row)
            lead = np.asarray(leaders)
    return len(leaders)


def detect_period(points, tolerance: float = 1e-2, max_period: int = 16, scale=None) -> int:
    """Smallest period p of a sequence of section points, 0 if none up to ``max_period``.

    p is a period when max_k ‖P_{k+p} − P_k‖ ≤ ``tolerance`` (normalised by ``scale``) and the sequence holds
    at least two full periods (2p + 1 points).

    Parameters
    ----------
    points : array_like, shape (n, d) or (n,)
        Successive section points (any units), e.g. (x, ẋ) at t0 + kT, or the iterates of a map.
    tolerance : float
        Allowed recurrence distance, as a fraction of ``scale`` (dimensionless).
    max_period : int
        Largest period tried.
    scale : array_like, optional
        Attractor size per coordinate (units of ``points``); default: peak-to-peak of ``points``.

    Returns
    -------
    int
        The period (number of strobe intervals), or 0.
    """
    tol = _positive("tolerance", tolerance)
    if int(max_period) < 1:
        raise InputError(f"max_period must be at least 1, got {max_period!r}")
    p = _normalise(points, scale)
    n = p.shape[0]
    for per in range(1, int(max_period) + 1):
        if n < 2 * per + 1:
            break
        if np.max(np.linalg.norm(p[per:] - p[:-per], axis=1)) <= tol:
            return per
    return 0


def _interp_uniform(y: np.ndarray, sample_rate: float, start_time: float, t: np.ndarray) -> np.ndarray:
    """Four-point (cubic) Lagrange interpolation of uniformly sampled ``y`` at times ``t`` (error O(Δt⁴))."""
    u = (t - start_time) * sample_rate
    i = np.clip(np.floor(u).astype(int), 1, y.size - 3)
    s = u - i  # in [0, 1) away from the ends
    ym, y0, y1, y2 = y[i - 1], y[i], y[i + 1], y[i + 2]
    return (
        -s * (s - 1.0) * (s - 2.0) / 6.0 * ym
        + (s + 1.0) * (s - 1.0) * (s - 2.0) / 2.0 * y0
        - (s + 1.0) * s * (s - 2.0) / 2.0 * y1
        + (s + 1.0) * s * (s - 1.0) / 6.0 * y2
    )


def strobe(signal, sample_rate: float, period: float, t0: float = 0.0, start_time: float = 0.0):
    """Sample a uniformly sampled signal at t0 + k·period by cubic interpolation.

    Parameters
    ----------
    signal : array_like, shape (n,)
        Samples at ``start_time + i / sample_rate`` (any unit).
    sample_rate : float
        Sample rate (Hz).
    period : float
        Strobe period (s).
    t0 : float
        Phase of the strobe: first candidate time (s, same clock as ``start_time``). Instants before the
        second sample or after the third-last are dropped so that every value is interpolated, not extrapolated.
    start_time : float
        Time of the first sample (s).

    Returns
    -------
    times, values : ndarray
        Strobe times (s) and interpolated values (unit of ``signal``).
    """
    y = series_1d(signal, "signal", 4)
    fs = _positive("sample rate", sample_rate)
    T = _positive("period", period)
    t_first = start_time + 1.0 / fs
    t_last = start_time + (y.size - 3) / fs
    k0 = int(np.ceil((t_first - t0) / T - 1e-9))
    k1 = int(np.floor((t_last - t0) / T + 1e-9))
    times = t0 + T * np.arange(k0, k1 + 1)
    times = times[(times >= t_first - 1e-12 / fs) & (times <= t_last + 1e-12 / fs)]
    return times, _interp_uniform(y, fs, start_time, times)


def poincare_section(
    x,
    v,
    sample_rate: float,
    period: float,
    *,
    t0: float = 0.0,
    start_time: float = 0.0,
    tolerance: float = 1e-2,
    max_period: int = 16,
) -> PoincareSection:
    """Stroboscopic Poincaré section of a trajectory (x, ẋ) at the forcing (shaft) period.

    For a system forced with period T the map (x(t), ẋ(t)) → (x(t + T), ẋ(t + T)) is the Poincaré map of the
    extended phase space on the section θ = ωt mod 2π = const. A period-p response shows p points, a
    quasi-periodic one a closed curve, a chaotic one a cloud with fractal structure.

    Parameters
    ----------
    x, v : array_like, shape (n,)
        Displacement (e.g. m) and velocity (e.g. m/s) sampled uniformly from ``start_time``.
    sample_rate : float
        Sample rate of ``x`` and ``v`` (Hz).
    period : float
        Strobe period T (s), 1 / shaft speed for a rotor.
    t0 : float
        Strobe phase: section times are t0 + k·T (s).
    start_time : float
        Time of the first sample (s); e.g. ``resp.time[0]`` of a ``Response.steady()``.
    tolerance : float
        Same-point radius as a fraction of the attractor size (dimensionless). The attractor size is the
        peak-to-peak of x and of ẋ over the whole input, so the tolerance does not shrink with the section.
    max_period : int
        Largest period sought by :func:`detect_period`.

    Returns
    -------
    PoincareSection
    """
    xs = series_1d(x, "x", 4)
    vs = series_1d(v, "v", 4)
    if xs.size != vs.size:
        raise InputError(f"x and v must have the same length, got {xs.size} and {vs.size}")
    t, px = strobe(xs, sample_rate, period, t0=t0, start_time=start_time)
    _, pv = strobe(vs, sample_rate, period, t0=t0, start_time=start_time)
    if t.size < 1:
        raise InputError("the signal is shorter than one strobe period: no Poincaré point")
    pts = np.column_stack([px, pv])
    scale = np.array([np.ptp(xs), np.ptp(vs)])
    scale = np.where(scale > 0, scale, 1.0)
    return PoincareSection(
        times=t,
        points=pts,
        period=float(period),
        scale=scale,
        tolerance=float(tolerance),
        n_distinct=distinct_points(pts, tolerance, scale),
        periodicity=detect_period(pts, tolerance, max_period, scale),
    )

"""Events inside a step: where a ball gains or loses contact, and when the right-hand side next has a kink.

The stepper retakes a step that changes the set of balls in contact so that it ends at the first change
(:func:`first_contact_change`, on the step's continuous extension), and lands its steps on the defect-window edges
and slip-table knots (:func:`next_kink`).
"""

from __future__ import annotations

import math

from numba import njit

from ._contact import (
    approach,
    ball_alpha,
    defect_beta,
    rot_small,
    rotate,
    slip_jitter,
    slip_row,
    wrap_angle,
)
from ._layout import (
    KERNEL_FLAGS,
    N_STATE,
    P_CLEAR,
    P_FDEPTH,
    P_FEPS,
    P_FGAMMA,
    P_FKIND,
    P_FWIN,
    P_NB,
    P_SLIP_DT,
    P_SLIP_ON,
    P_WBS,
    P_WC,
    P_WS,
    TWO_PI,
)

__all__ = ["first_contact_change", "next_kink", "_alpha_dense", "_next_crossing"]


@njit(cache=True, _nrt=False, **KERNEL_FLAGS)
def _alpha_dense(j, th, t, h, y, d, o, p, slip, cc0, sc0, coff, soff):
    """α_j (m) on the step's continuous extension at t + θh; ``coff, soff`` = cos, sin of 2π j/M.

    Without slip, for a healthy bearing or a race defect, the formulas of :func:`race_force` (with libm sine and
    ``math.floor``); otherwise :func:`ball_alpha`.
    """
    th1 = 1.0 - th
    n = N_STATE
    xo = y[2] + th * (d[o + 2] + th1 * (d[o + n + 2] + th * (d[o + 2 * n + 2] + th1 * d[o + 3 * n + 2])))
    yo = y[3] + th * (d[o + 3] + th1 * (d[o + n + 3] + th * (d[o + 2 * n + 3] + th1 * d[o + 3 * n + 3])))
    xi = y[4] + th * (d[o + 4] + th1 * (d[o + n + 4] + th * (d[o + 2 * n + 4] + th1 * d[o + 3 * n + 4])))
    yi = y[5] + th * (d[o + 5] + th1 * (d[o + n + 5] + th * (d[o + 2 * n + 5] + th1 * d[o + 3 * n + 5])))
    c, s = rot_small(cc0, sc0, p[P_WC] * th * h)
    tt = t + th * h
    kind = int(p[P_FKIND])
    if p[P_SLIP_ON] > 0.0 or kind == 3:
        return ball_alpha(j, tt, xi - xo, yi - yo, p, slip, c, s)
    cj, sj = rotate(c, s, coff, soff)
    alpha = approach(xi - xo, yi - yo, cj, sj, p[P_CLEAR])
    if kind != 0:
        x = p[P_WC] * tt - (p[P_WS] * tt if kind == 2 else 0.0) - p[P_FEPS]
        u = wrap_angle(x - TWO_PI * math.floor(x * (1.0 / TWO_PI)))
        u = wrap_angle(u + j * (TWO_PI / int(p[P_NB])))
        alpha -= defect_beta(u, p[P_FDEPTH], p[P_FGAMMA], p[P_FWIN])
    return alpha


@njit(cache=True, _nrt=False, **KERNEL_FLAGS)
def first_contact_change(changed, t, h, y, d, o, p, slip, cc0, sc0):
    """Earliest θ in [0, 1] at which a ball of bitmask ``changed`` gains or loses contact inside a step.

    Solves α_j(t + θh) = 0 (Eq. 4 on the 4th-order continuous extension ``y + θ(d1 + (1−θ)(d2 + θ(d3 +
    (1−θ)d4)))``) by the Illinois variant of regula falsi to |Δθ| < 1e-7; returns 1.0 if no sign change is found.
    The coefficient vectors d1..d4 (12 each) sit one after the other in ``d`` from offset ``o`` (the stepper's work
    array: no slices, whose reference counts would cost atomic operations at every call).
    """
    nb = int(p[P_NB])
    th_min = 1.0
    for j in range(min(nb, 63)):
        if not (changed >> j) & 1:
            continue
        a = 0.0
        b = 1.0
        coff = math.cos(TWO_PI * j / nb)
        soff = math.sin(TWO_PI * j / nb)
        fa = _alpha_dense(j, a, t, h, y, d, o, p, slip, cc0, sc0, coff, soff)
        fb = _alpha_dense(j, b, t, h, y, d, o, p, slip, cc0, sc0, coff, soff)
        if fa == 0.0:
            return 0.0
        if fa * fb > 0.0:
            continue
        c = fa / (fa - fb)
        if c < 1e-4 or c > 1.0 - 1e-4:
            # the change sits at an end of the step (typically the one just landed on): the secant through
            # the end values is accurate enough to tell the caller not to retake the step
            th_min = min(th_min, c)
            continue
        side = 0
        c = b
        for _ in range(60):
            c = (a * fb - b * fa) / (fb - fa)
            fc = _alpha_dense(j, c, t, h, y, d, o, p, slip, cc0, sc0, coff, soff)
            if fc * fb > 0.0:
                b = c
                fb = fc
                if side == -1:
                    fa *= 0.5
                side = -1
            elif fc * fa > 0.0:
                a = c
                fa = fc
                if side == 1:
                    fb *= 0.5
                side = 1
            else:
                break
            if b - a < 1e-7:
                break
        th_min = min(th_min, c)
    return th_min


@njit(cache=True, _nrt=False, **KERNEL_FLAGS)
def _next_crossing(u, rate, edge):
    """Time (s) until an angle u moving at ``rate`` (rad/s) next passes ``edge`` modulo 2π; inf if it stands still."""
    if rate > 0.0:
        return ((edge - u) % TWO_PI) / rate
    if rate < 0.0:
        return ((u - edge) % TWO_PI) / (-rate)
    return math.inf


@njit(cache=True, _nrt=False, **KERNEL_FLAGS)
def next_kink(t, p, slip):
    """First time after ``t`` (s) at which the right-hand side is not smooth in time; ``inf`` if never.

    These are the instants where a ball crosses an edge of the defect window of Eq. (5) (β has a kink there for
    the full window, a jump for the printed half window) and, with slip, the knots of the piecewise-linear jitter
    table (every ball direction has a kink there).  The stepper lands its steps on them so that no step straddles
    a kink.  Without slip every ball angle is linear in t; with slip it is linear between knots.  Crossings closer
    than 0.1 ns after ``t`` are skipped (the one just landed on).
    """
    ts = t + 1e-10
    kind = int(p[P_FKIND])
    slip_on = p[P_SLIP_ON] > 0.0
    t_next = math.inf
    k0 = 0
    dts = 1.0
    frac = 0.0
    if slip_on:
        dts = p[P_SLIP_DT]
        k0, frac = slip_row(ts, p, slip)
        t_next = (k0 + 1) * dts
        if t_next <= ts:  # beyond the table: the jitter is extrapolated linearly, no more knots
            t_next = math.inf
    if kind == 0:
        return t_next
    width = p[P_FWIN]
    eps = p[P_FEPS]
    if kind == 3:
        u = p[P_WBS] * ts - eps
        rate = p[P_WBS]
        for edge in (0.0, width, math.pi, math.pi + width):
            t_next = min(t_next, ts + _next_crossing(u, rate, edge))
        return t_next
    nb = int(p[P_NB])
    spacing = TWO_PI / nb
    r = p[P_WC] if kind == 1 else p[P_WC] - p[P_WS]
    for j in range(nb):
        u = r * ts + j * spacing - eps
        rate = r
        if slip_on:
            u += slip_jitter(slip, k0, frac, j)
            rate += (slip[k0 + 1, j] - slip[k0, j]) / dts
        t_next = min(t_next, ts + _next_crossing(u, rate, 0.0))
        t_next = min(t_next, ts + _next_crossing(u, rate, width))
    return t_next

"""Numba-compiled kernels of the 6-DOF model: right-hand side of Eq. (1) and a Tsitouras 5(4) stepper.

Every function here is plain Python decorated with ``numba.njit(cache=True)``; with ``NUMBA_DISABLE_JIT=1`` the
same source runs as ordinary CPython — the plain-Python twin that the tests compare against
(``tests/test_kernels.py``).  An independent, vectorised NumPy implementation of the same equations lives in
:mod:`vibroacoustic.model._reference` and drives the ``solve_ivp`` reference path.

State vector (SI): ``y = [x_p, y_p, x_o, y_o, x_i, y_i, ẋ_p, ẏ_p, ẋ_o, ẏ_o, ẋ_i, ẏ_i]`` (m, m/s).
Parameters are packed into one float64 vector; indices are the ``P_*`` constants below (built by
:func:`vibroacoustic.model.simulate.pack_parameters`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# ---- parameter vector layout --------------------------------------------------------------------------------
P_MP, P_MO, P_MI = 0, 1, 2
P_KPX, P_KPY, P_KOX, P_KOY = 3, 4, 5, 6
P_CPX, P_CPY, P_COX, P_COY, P_CB = 7, 8, 9, 10, 11
P_KB, P_CLEAR, P_NB, P_EXP = 12, 13, 14, 15
P_WS, P_WC = 16, 17  # shaft and cage angular speed (rad/s)
P_FUNB, P_UNBMODE, P_G = 18, 19, 20  # unbalance m_i e w^2 (N); 0 = paper y-only, 1 = rotating; gravity
P_FKIND, P_FDEPTH, P_FGAMMA, P_FEPS, P_FWIN, P_WBS = 21, 22, 23, 24, 25, 26
P_SLIP_ON, P_SLIP_DT = 27, 28
P_XLIM = 29
P_COSSP, P_SINSP = 30, 31  # cos and sin of the ball spacing 2π/M
N_PAR = 32

FAULT_CODES = {"none": 0, "outer": 1, "inner": 2, "ball": 3}
N_STATE = 12
STATUS_OK, STATUS_NONFINITE, STATUS_DIVERGED, STATUS_STEP_UNDERFLOW, STATUS_MAX_STEPS = 0, 1, 2, 3, 4

TWO_PI = 2.0 * math.pi
LOG_1EM4 = math.log(1e-4)

# ``_nrt=False`` (numba's switch for its reference-counting runtime) on the kernels that the stepper calls without
# inlining and that allocate nothing (defect_beta, contact_force, contact_force_mask, rhs, rhs_trig, ball_alpha,
# _alpha_dense, first_contact_change, _next_crossing, next_kink, _eval_rhs, fill_times): with it on, every such call
# (e.g. the continuous-extension α in the root finder of a contact change) increments and decrements the reference
# count of each array argument atomically; on the Table 1 bench those atomic operations took 6 % of the whole run
# (interleaved A/B, results bit-identical).  These kernels therefore take arrays, tuples and floats, not Python
# lists (a list needs the runtime).


@njit(cache=True, _nrt=False)
def defect_beta(u, depth, gamma, width):
    """Eq. (5): extra clearance β of a ball at angle u = mod(φ − ε, 2π) past the defect's leading edge (m).

    β = depth · sin(π u/γ) for 0 ≤ u ≤ width (width = γ for the full window, γ/2 for the paper's printed one),
    else 0.
    """
    if u <= width:
        return depth * math.sin(math.pi * u / gamma)
    return 0.0


@njit(cache=True, _nrt=False)
def contact_force(t, dx, dy, p, slip, c0, s0):
    """Sum of the Hertz ball forces of Eq. (2) on the inner ring (N), returned as (F_x, F_y).

    See :func:`contact_force_mask`, which also returns which balls are in contact.
    """
    fx, fy, _ = contact_force_mask(t, dx, dy, p, slip, c0, s0)
    return fx, fy


@njit(cache=True, _nrt=False)
def contact_force_mask(t, dx, dy, p, slip, c0, s0):
    """Sum of the Hertz ball forces of Eq. (2) on the inner ring (N) and the contact bitmask: (F_x, F_y, mask).

    α_j = dx cos τ_j + dy sin τ_j − c_r·clearance_factor − β_j (Eq. 4), force k_b α_j^{3/2} H(α_j) along τ_j
    (Eqs. 2, 6); τ_j = ω_c t + 2π(j−1)/M (Eq. 3), plus the slip jitter when enabled.  Without slip the ball
    directions are advanced by a rotation recurrence (one sin/cos per call instead of one per ball).
    ``c0, s0`` are cos and sin of the cage angle ω_c t, computed by the caller.  Bit j−1 of ``mask`` is set when
    ball j is in contact (α_j > 0; balls beyond the 63rd are not recorded).
    """
    nb = int(p[P_NB])
    kb = p[P_KB]
    clear = p[P_CLEAR]
    expo = p[P_EXP]
    kind = int(p[P_FKIND])
    depth = p[P_FDEPTH]
    gamma = p[P_FGAMMA]
    width = p[P_FWIN]
    spacing = TWO_PI / nb
    theta0 = p[P_WC] * t
    slip_on = p[P_SLIP_ON] > 0.0
    c = c0
    s = s0
    dc = p[P_COSSP]
    ds = p[P_SINSP]
    # slip table: row k holds the jitter of every ball at t = k * dt (linear interpolation between rows)
    k0 = 0
    frac = 0.0
    if slip_on:
        pos = t / p[P_SLIP_DT]
        k0 = int(pos)
        if k0 >= slip.shape[0] - 1:
            k0 = slip.shape[0] - 2
        frac = pos - k0
    # u0: angle of ball 1 past the defect's leading edge, mod 2π (outer race: ball angle; inner race: ball angle
    # relative to the rotating inner ring; ball defect: spin angle of ball 1)
    u0 = 0.0
    if kind == 1:
        u0 = (theta0 - p[P_FEPS]) % TWO_PI
    elif kind == 2:
        u0 = (theta0 - p[P_WS] * t - p[P_FEPS]) % TWO_PI
    elif kind == 3:
        u0 = (p[P_WBS] * t - p[P_FEPS]) % TWO_PI
    fx = 0.0
    fy = 0.0
    mask = 0
    u = u0
    for j in range(nb):
        if slip_on:
            jit = (1.0 - frac) * slip[k0, j] + frac * slip[k0 + 1, j]
            ang = theta0 + j * spacing + jit
            cj = math.cos(ang)
            sj = math.sin(ang)
        else:
            jit = 0.0
            cj = c
            sj = s
        alpha = dx * cj + dy * sj - clear
        if kind == 1 or kind == 2:
            uj = u + jit
            if uj < 0.0:
                uj += TWO_PI
            elif uj >= TWO_PI:
                uj -= TWO_PI
            if uj <= width:
                alpha -= defect_beta(uj, depth, gamma, width)
            u += spacing
            if u >= TWO_PI:
                u -= TWO_PI
        elif kind == 3 and j == 0:
            if u <= width:  # defect facing the outer race
                alpha -= defect_beta(u, depth, gamma, width)
            ui = u - math.pi  # defect facing the inner race
            if ui < 0.0:
                ui += TWO_PI
            if ui <= width:
                alpha -= defect_beta(ui, depth, gamma, width)
        if alpha > 0.0:
            if expo == 1.5:
                f = kb * alpha * math.sqrt(alpha)
            else:
                f = kb * alpha**expo
            fx += f * cj
            fy += f * sj
            if j < 63:
                mask |= 1 << j
        if not slip_on:
            c, s = c * dc - s * ds, s * dc + c * ds
    return fx, fy, mask


@njit(cache=True, _nrt=False)
def rhs(t, y, p, slip, out):
    """Right-hand side of Eq. (1) as a first-order system; writes dy/dt into ``out`` (m/s, m/s²).

    Unbalance per Eq. (7), F_y = −m_i e ω² sin ωt (``P_UNBMODE`` 0), or rotating −m_i e ω² (cos ωt, sin ωt) (1),
    whose y-part is Eq. (7) (heavy spot at ring angle π);
    gravity g acts in −y on every body.
    """
    wc = p[P_WC] * t
    ws = p[P_WS] * t
    rhs_trig(t, y, p, slip, out, math.cos(wc), math.sin(wc), math.cos(ws), math.sin(ws))


@njit(cache=True, inline="always")
def rot_small(c, s, delta):
    """Rotate (cos a, sin a) by a small angle δ (rad): (cos(a+δ), sin(a+δ)), by Taylor series for |δ| ≤ 0.2.

    The series are cut after the δ⁹ and δ¹⁰ terms, whose remainder is below 3×10⁻¹⁷ at |δ| = 0.2; below
    |δ| = 0.03 (the usual stage angles) after δ⁶ and δ⁷ (remainder below 2×10⁻¹⁷); larger angles fall back to
    math.cos/sin.
    """
    ad = abs(delta)
    if ad < 0.03:
        d2 = delta * delta
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0))
        sd = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)))
    elif ad > 0.2:
        cd = math.cos(delta)
        sd = math.sin(delta)
    else:
        d2 = delta * delta
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))))
        sd = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))))
    return c * cd - s * sd, s * cd + c * sd


@njit(cache=True, _nrt=False)
def rhs_trig(t, y, p, slip, out, cc, sc, cw, sw):
    """:func:`rhs` with cos/sin of the cage angle (cc, sc) and of the shaft angle (cw, sw) given.

    The contact force by the general loop :func:`contact_force`, the rest of Eq. (1) by :func:`lin_accels` (the
    expressions the stepper uses).
    """
    fx, fy = contact_force(t, y[4] - y[2], y[5] - y[3], p, slip, cc, sc)
    _derivative_into(y, fx, fy, cw, sw, param_tuple(p), out)


# ---- fast-path kernels: scalar contact loop, fused stepping and output ----------------------------------------
# numba reference-counts every array handed to a function call, which costs more than the contact loop itself.
# The stepper therefore passes the parameters as one tuple (:func:`param_tuple`) and the state as scalars to the
# hot kernels below, which evaluate the same Eqs. (1)-(7) as :func:`contact_force_mask` / :func:`rhs_trig`;
# ``tests/test_fast_path.py`` checks them against the public kernels to round-off.

# LLVM may fuse a*b + c into FMAs and use reciprocals in the hot kernels (round-off-level changes only; no
# assumptions about NaN or infinity, so the non-finite checks stay exact).
_FM = {"contract", "arcp"}
# the stepper and its contact loop may also reassociate sums (and ignore the sign of zero), which lets LLVM
# vectorise the sum of the ball forces; again round-off-level changes only
_FMV = {"contract", "arcp", "reassoc", "nsz"}
T_IMP, T_IMO, T_IMI = N_PAR, N_PAR + 1, N_PAR + 2  # reciprocal masses (1/kg)
T_WSU, T_UWIDTH = N_PAR + 3, N_PAR + 4  # ω_s for an inner-race defect, else 0 (rad/s); window width (-1: none)
T_SPACING = N_PAR + 5  # ball spacing 2π/M (rad)
T_ISPACING = N_PAR + 6  # its reciprocal (1/rad)
N_TUPLE = N_PAR + 7


@njit(cache=True)
def param_tuple(p):
    """The packed parameters ``p`` plus derived constants as one tuple of ``N_TUPLE`` floats (SI).

    Appended: 1/m_p, 1/m_o, 1/m_i (1/kg); ω_s for an inner-race defect, else 0 (rad/s), so that the defect angle
    of a race defect is u = ω_c t − (that) t − ε; the window width (rad), −1 when there is no race defect; the
    ball spacing 2π/M (rad) and its reciprocal (1/rad).
    """
    a = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14], p[15])
    b = (p[16], p[17], p[18], p[19], p[20], p[21], p[22], p[23], p[24], p[25], p[26], p[27], p[28], p[29], p[30],
         p[31])
    kind = int(p[P_FKIND])
    c = (1.0 / p[P_MP], 1.0 / p[P_MO], 1.0 / p[P_MI], p[P_WS] if kind == 2 else 0.0,
         p[P_FWIN] if kind == 1 or kind == 2 else -1.0, TWO_PI / int(p[P_NB]), int(p[P_NB]) / TWO_PI)
    return a + b + c


@njit(cache=True)
def specialised_contact(p):
    """True when :func:`race_force` covers the parameters: no slip, Hertz exponent 3/2, healthy or race defect.

    Also at most 12 balls (N_LANES), and a defect window shorter than the ball spacing (one ball in it at a time).
    Slip, other exponents, ball defects and the rest use the general loop :func:`contact_force_mask`.  The stepper is
    compiled once per case: it receives ``gen = None`` for the specialised loop (the other branch is dropped at
    compile time) and the slip table otherwise.
    """
    nb = int(p[P_NB])
    return (p[P_SLIP_ON] <= 0.0 and p[P_EXP] == 1.5 and int(p[P_FKIND]) in (0, 1, 2) and nb <= N_LANES
            and (int(p[P_FKIND]) == 0 or p[P_FWIN] < TWO_PI / nb))


# ball slots of the vectorised contact loop (balls beyond the bearing's M are padded with zeros): three 4-wide
# vectors; measured 7 % faster over the whole run than 16 slots for the 9-ball 6205 (9 slots, with a scalar
# remainder, were slower still)
N_LANES = 12
W_DIRS = 2 * N_LANES  # length of the ball-direction table: cos then sin of 2π j/M for j < N_LANES


@njit(cache=True)
def fill_ball_directions(tab, o, nb):
    """Write cos(2πj/M) for j < N_LANES, then sin(2πj/M), into ``tab[o:o + 2 N_LANES]`` (zeros for j ≥ M = ``nb``).

    These are the fixed ball offsets of Eq. (3) that :func:`race_force` rotates by the cage angle.
    """
    for j in range(N_LANES):
        tab[o + j] = math.cos(TWO_PI * j / nb) if j < nb else 0.0
        tab[o + N_LANES + j] = math.sin(TWO_PI * j / nb) if j < nb else 0.0


def ball_direction_table(n_balls: int) -> np.ndarray:
    """The table of :func:`fill_ball_directions` for ``n_balls`` ≤ N_LANES balls, as a new array of 2 N_LANES."""
    if not 0 < n_balls <= N_LANES:
        raise ValueError(f"the vectorised contact loop holds at most {N_LANES} balls, got {n_balls}")
    tab = np.zeros(W_DIRS)
    fill_ball_directions(tab, 0, n_balls)
    return tab


@njit(cache=True, inline="always", fastmath=_FMV)
def race_force(t, dx, dy, c0, s0, pt, tab, o):
    """Hertz forces (N) and contact bitmask, Eqs. (2)–(6), without slip, exponent 3/2, healthy or race defect.

    :func:`race_force_at` with the defect-window ball of time t (:func:`window_position`, :func:`window_beta`).
    """
    jw, um = window_position(t, pt)
    return race_force_at(dx, dy, c0, s0, pt, tab, o, jw, window_beta(um, pt))


@njit(cache=True, inline="always", fastmath=_FMV)
def window_position(t, pt):
    """The ball inside the defect window at time t and its angle past the leading edge: (j, u) in (−, rad).

    With the defect angle u = (ω_c t − ω_s t − ε) mod 2π of ball 0 (inner race) or (ω_c t − ε) mod 2π (outer
    race), ball j sits at u + 2πj/M, so the nearest ball past the edge is j = (M − ⌊u/spacing⌋) mod M, at
    u − ⌊u/spacing⌋·spacing.  Only this ball can be inside the window, since :func:`specialised_contact`
    requires the window to be shorter than the ball spacing.  j = −1 when that ball is outside the window (u is
    still its angle), (−1, 0) without a race defect.
    """
    if pt[T_UWIDTH] < 0.0:
        return -1, 0.0
    nb = int(pt[P_NB])
    spacing = pt[T_SPACING]
    # np.floor stays in floating point (math.floor returns an int: two conversions per call)
    x = pt[P_WC] * t - pt[T_WSU] * t - pt[P_FEPS]
    u = x - TWO_PI * np.floor(x * (1.0 / TWO_PI))
    q = np.floor(u * pt[T_ISPACING])
    um = u - q * spacing
    if um < 0.0:
        um += spacing
        q -= 1.0
    elif um >= spacing:
        um -= spacing
        q += 1.0
    if um > pt[T_UWIDTH]:
        return -1, um
    jw = nb - int(q)  # q in [0, M-1]: the ball (M - q) mod M, without an integer division
    if jw >= nb:
        jw -= nb
    return jw, um


@njit(cache=True, inline="always", fastmath=_FMV)
def window_beta(um, pt):
    """Eq. (5): extra clearance β (m) of a ball ``um`` rad past the defect's leading edge (0 outside the window).

    Also 0 without a race defect, where :func:`window_position` gives ``um`` = 0 and the width is −1.
    """
    if um > pt[T_UWIDTH]:
        return 0.0
    return pt[P_FDEPTH] * sin_0_pi(math.pi * max(um, 0.0) / pt[P_FGAMMA])


@njit(cache=True, inline="always", fastmath=_FMV)
def sin_0_pi(x):
    """The sine of 0 ≤ x ≤ π (the argument of Eq. 5), by its Taylor series after folding x onto [0, π/2].

    Terms up to y¹⁷; the remainder is below (π/2)¹⁹/19! = 4.4×10⁻¹⁴ (``tests/test_fast_path.py``).  Cheaper
    than the libm call: 2-3 % of a whole run in an interleaved A/B.
    """
    y = min(x, math.pi - x)
    y2 = y * y
    return y * (1.0 - y2 / 6.0 * (1.0 - y2 / 20.0 * (1.0 - y2 / 42.0 * (1.0 - y2 / 72.0 * (1.0 - y2 / 110.0 * (
        1.0 - y2 / 156.0 * (1.0 - y2 / 210.0 * (1.0 - y2 / 272.0))))))))


@njit(cache=True, inline="always", fastmath=_FMV)
def race_force_at(dx, dy, c0, s0, pt, tab, o, jw, beta):
    """Hertz forces (N) and contact bitmask, Eqs. (2)–(6), given ball ``jw``'s extra clearance ``beta`` (m).

    The same sums as :func:`contact_force_mask`, written without branches so that LLVM vectorises them over
    the balls: ball j's direction is (cos, sin)(ω_c t + 2πj/M) = rotation of (c0, s0) by the fixed offsets in
    ``tab[o:o + 2 N_LANES]`` (:func:`ball_direction_table`; the padded slots j ≥ M have zero direction, hence
    α = −clearance and no force), and the force is k_b·max(α, 0)^{3/2}.
    """
    kb = pt[P_KB]
    clear = pt[P_CLEAR]
    fx = 0.0
    fy = 0.0
    mask = 0
    for j in range(N_LANES):
        cj = c0 * tab[o + j] - s0 * tab[o + N_LANES + j]
        sj = s0 * tab[o + j] + c0 * tab[o + N_LANES + j]
        alpha = dx * cj + dy * sj - clear - (beta if j == jw else 0.0)
        ap = max(alpha, 0.0)
        f = kb * ap * math.sqrt(ap)
        fx += f * cj
        fy += f * sj
        mask |= (1 if alpha > 0.0 else 0) << j
    return fx, fy, mask


@njit(cache=True, inline="always", fastmath=_FM)
def lin_accels(xp, yp, xo, yo, xi, yi, vxp, vyp, vxo, vyo, vxi, vyi, fx, fy, cw, sw, pt):
    """Accelerations of Eq. (1) (m/s²) given the contact force (F_x, F_y) (N) and cos/sin of the shaft angle.

    Unbalance per Eq. (7) (y only, ``P_UNBMODE`` 0) or rotating (1); gravity in −y.  Returns (ẍ_p, ÿ_p, ẍ_o,
    ÿ_o, ẍ_i, ÿ_i) with the reciprocal masses of :func:`param_tuple`; pedestal: ground spring/damper k_p, c_p and
    outer-ring spring/damper k_o, c_o; ball-bearing damping c_b between the rings.
    """
    if pt[P_UNBMODE] == 0.0:
        fux = 0.0
        fuy = -pt[P_FUNB] * sw
    else:
        fux = -pt[P_FUNB] * cw
        fuy = -pt[P_FUNB] * sw
    g = pt[P_G]
    cb = pt[P_CB]
    sx = pt[P_KOX] * (xo - xp) + pt[P_COX] * (vxo - vxp)
    sy = pt[P_KOY] * (yo - yp) + pt[P_COY] * (vyo - vyp)
    bx = cb * (vxi - vxo)
    by = cb * (vyi - vyo)
    return ((sx - pt[P_CPX] * vxp - pt[P_KPX] * xp) * pt[T_IMP],
            (sy - pt[P_CPY] * vyp - pt[P_KPY] * yp) * pt[T_IMP] - g,
            (-sx + fx + bx) * pt[T_IMO],
            (-sy + fy + by) * pt[T_IMO] - g,
            (-fx - bx + fux) * pt[T_IMI],
            (-fy - by + fuy) * pt[T_IMI] - g)


@njit(cache=True, inline="always", fastmath=_FM)
def _derivative_into(y, fx, fy, cw, sw, pt, out):
    """dy/dt of the state ``y`` into ``out`` (m/s, m/s²), given the contact force and the shaft angle.

    Its velocities, then :func:`lin_accels` with the contact force (F_x, F_y) (N) and cos/sin of the shaft angle.
    """
    a0, a1, a2, a3, a4, a5 = lin_accels(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], y[10], y[11],
                                        fx, fy, cw, sw, pt)
    for m in range(6):
        out[m] = y[6 + m]
    out[6] = a0
    out[7] = a1
    out[8] = a2
    out[9] = a3
    out[10] = a4
    out[11] = a5


@njit(cache=True, _nrt=False)
def ball_alpha(j, t, dx, dy, p, slip, c0, s0):
    """Approach α_j of ball ``j`` (0-based) of Eq. (4) (m), positive in contact; same formulas as the force loops."""
    nb = int(p[P_NB])
    kind = int(p[P_FKIND])
    spacing = TWO_PI / nb
    jit = 0.0
    if p[P_SLIP_ON] > 0.0:
        pos = t / p[P_SLIP_DT]
        k0 = int(pos)
        if k0 >= slip.shape[0] - 1:
            k0 = slip.shape[0] - 2
        frac = pos - k0
        jit = (1.0 - frac) * slip[k0, j] + frac * slip[k0 + 1, j]
        ang = p[P_WC] * t + j * spacing + jit
        cj = math.cos(ang)
        sj = math.sin(ang)
    else:
        cj = c0 * math.cos(j * spacing) - s0 * math.sin(j * spacing)
        sj = s0 * math.cos(j * spacing) + c0 * math.sin(j * spacing)
    alpha = dx * cj + dy * sj - p[P_CLEAR]
    depth = p[P_FDEPTH]
    gamma = p[P_FGAMMA]
    width = p[P_FWIN]
    if kind == 1 or kind == 2:
        if kind == 1:
            u0 = (p[P_WC] * t - p[P_FEPS]) % TWO_PI
        else:
            u0 = (p[P_WC] * t - p[P_WS] * t - p[P_FEPS]) % TWO_PI
        uj = (u0 + j * spacing) % TWO_PI + jit
        if uj < 0.0:
            uj += TWO_PI
        elif uj >= TWO_PI:
            uj -= TWO_PI
        alpha -= defect_beta(uj, depth, gamma, width)
    elif kind == 3 and j == 0:
        u0 = (p[P_WBS] * t - p[P_FEPS]) % TWO_PI
        alpha -= defect_beta(u0, depth, gamma, width)
        ui = u0 - math.pi
        if ui < 0.0:
            ui += TWO_PI
        alpha -= defect_beta(ui, depth, gamma, width)
    return alpha


@njit(cache=True, _nrt=False)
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
    cj = c * coff - s * soff
    sj = s * coff + c * soff
    alpha = (xi - xo) * cj + (yi - yo) * sj - p[P_CLEAR]
    if kind != 0:
        x = p[P_WC] * tt - (p[P_WS] * tt if kind == 2 else 0.0) - p[P_FEPS]
        u = x - TWO_PI * math.floor(x * (1.0 / TWO_PI))
        if u >= TWO_PI:
            u -= TWO_PI
        elif u < 0.0:
            u += TWO_PI
        u += j * (TWO_PI / int(p[P_NB]))
        if u >= TWO_PI:
            u -= TWO_PI
        alpha -= defect_beta(u, p[P_FDEPTH], p[P_FGAMMA], p[P_FWIN])
    return alpha


@njit(cache=True, _nrt=False)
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


@njit(cache=True, _nrt=False)
def _next_crossing(u, rate, edge):
    """Time (s) until an angle u moving at ``rate`` (rad/s) next passes ``edge`` modulo 2π; inf if it stands still."""
    if rate > 0.0:
        return ((edge - u) % TWO_PI) / rate
    if rate < 0.0:
        return ((u - edge) % TWO_PI) / (-rate)
    return math.inf


@njit(cache=True, _nrt=False)
def fill_times(out, rate, t0):
    """Output times (s) in place: out[i] = i / rate + t0, the same rounding as ``np.arange(n) / rate + t0``.

    One pass over fresh memory instead of NumPy's three (and no temporary array).
    """
    for i in range(out.shape[0]):
        out[i] = i / rate + t0


@njit(cache=True, _nrt=False)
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
    if slip_on:
        dts = p[P_SLIP_DT]
        k0 = int(ts / dts)
        if k0 >= slip.shape[0] - 1:
            k0 = slip.shape[0] - 2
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
    frac = ts / dts - k0
    for j in range(nb):
        u = r * ts + j * spacing - eps
        rate = r
        if slip_on:
            u += (1.0 - frac) * slip[k0, j] + frac * slip[k0 + 1, j]
            rate += (slip[k0 + 1, j] - slip[k0, j]) / dts
        t_next = min(t_next, ts + _next_crossing(u, rate, 0.0))
        t_next = min(t_next, ts + _next_crossing(u, rate, width))
    return t_next


# ---- Tsitouras 5(4) with its 4th-order continuous extension (Ch. Tsitouras, Comput. Math. Appl. 62 (2011) 770,
# Table 1 and the interpolant's b_i(θ) of its appendix). Row s of _A holds the coefficients of stage s+1 (row 6: the
# 5th-order weights b, so stage 7 is f(t+h, y1): FSAL); _E = b − b̂ (embedded 4th-order error).  The pair was
# derived with simplifying assumptions that minimise the 5th-order error constants; at equal accuracy it takes ~7 %
# fewer steps than Dormand–Prince 5(4) on the Table 1 scenario with a 3 mm outer-race defect (measured).
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.161, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-0.008480655492356989, 0.335480655492357, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.897153057105493, -6.359448489975075, 4.3622954328695815, 0.0, 0.0, 0.0, 0.0],
    [5.325864828439257, -11.748883564062828, 7.4955393428898365, -0.09249506636175525, 0.0, 0.0, 0.0],
    [5.86145544294642, -12.92096931784711, 8.159367898576159, -0.071584973281401, -0.028269050394068383, 0.0,
     0.0],
    [0.09646076681806523, 0.01, 0.4798896504144996, 1.379008574103742, -3.290069515436081, 2.324710524099774,
     0.0],
])
_C = np.array([0.0, 0.161, 0.327, 0.9, 0.9800255409045097, 1.0, 1.0])
_E = np.array([-0.00178001105222577714, -0.0008164344596567469, 0.007880878010261995, -0.1447110071732629,
               0.5823571654525552, -0.45808210592918697, 1.0 / 66.0])


def tsit5_dense_weights(th):
    """Tsitouras' continuous-extension weights b_i(θ), i = 1..7, at θ ∈ [0, 1]: y(t+θh) = y + h Σ b_i(θ) k_i."""
    return np.array([
        -1.0530884977290216 * th * (th - 1.3299890189751412) * (th**2 - 1.4364028541716351 * th
                                                                 + 0.7139816917074209),
        0.1017 * th**2 * (th**2 - 2.1966568338249754 * th + 1.2949852507374631),
        2.490627285651252793 * th**2 * (th**2 - 2.38535645472061657 * th + 1.57803468208092486),
        -16.54810288924490272 * (th - 1.21712927295533244) * (th - 0.61620406037800089) * th**2,
        47.37952196281928122 * (th - 1.203071208372362603) * (th - 0.658047292653547382) * th**2,
        -34.87065786149660974 * (th - 1.2) * (th - 0.666666666666666667) * th**2,
        2.5 * (th - 1.0) * (th - 0.6) * th**2,
    ])


def _nested_dense_coefficients():
    """Rows r = 0..3 of D with b_i(θ) = θ(D_0i + (1−θ)(D_1i + θ(D_2i + (1−θ)D_3i))) (the stepper's nested form).

    b_i(θ)/θ is a cubic; {1, 1−θ, θ(1−θ), θ(1−θ)²} is a basis of the cubics, so D follows from a 4×4 solve at four
    sample points (exact up to round-off; ``tests/test_fast_path.py`` checks the identity).
    """
    th = np.array([0.2, 0.4, 0.6, 0.8])
    basis = np.stack([np.ones(4), 1 - th, th * (1 - th), th * (1 - th) ** 2], axis=1)
    q = np.stack([tsit5_dense_weights(x) / x for x in th])  # (4 points, 7 stages)
    return np.linalg.solve(basis, q)


_D = _nested_dense_coefficients()


@njit(cache=True, _nrt=False)
def _eval_rhs(gen, t, y, p, slip, pt, w, out):
    """dy/dt at (t, y) into ``out`` with exact trig (start of a chunk, after a jump); returns the contact mask.

    ``w`` is the stepper's work array (ball-direction table at ``W_TAB``).
    """
    cc = math.cos(p[P_WC] * t)
    sc = math.sin(p[P_WC] * t)
    cw = math.cos(p[P_WS] * t)
    sw = math.sin(p[P_WS] * t)
    if gen is None:
        fx, fy, mask = race_force(t, y[4] - y[2], y[5] - y[3], cc, sc, pt, w, W_TAB)
    else:
        fx, fy, mask = contact_force_mask(t, y[4] - y[2], y[5] - y[3], p, slip, cc, sc)
    _derivative_into(y, fx, fy, cw, sw, pt, out)
    return mask


# offsets in the stepper's work array: state, trial state, 5th-order result, 7 stage values, 4 dense coefficients,
# the ball directions
W_Y, W_T, W_1, W_K = 0, N_STATE, 2 * N_STATE, 3 * N_STATE
W_D = W_K + 7 * N_STATE
W_TAB = W_D + 4 * N_STATE  # ball-direction table of race_force (ball_direction_table)
W_B = W_TAB + W_DIRS  # β of the defect-window ball at stages 1-6 (index W_B + stage)
W_SIZE = W_B + 7


@njit(cache=True, inline="always", fastmath=_FMV)
def _accels_at(ts, w, o, cc, sc, cw, sw, p, slip, gen, pt, jw, beta):
    """Accelerations of Eq. (1) (m/s²) and the contact mask at time ``ts`` for the state stored in ``w[o:o+12]``.

    ``gen is None`` selects :func:`race_force_at` with ball ``jw`` inside the defect window at extra clearance
    ``beta`` (m), else :func:`contact_force_mask` (see :func:`integrate_chunk`).
    """
    if gen is None:
        fx, fy, mask = race_force_at(w[o + 4] - w[o + 2], w[o + 5] - w[o + 3], cc, sc, pt, w, W_TAB, jw, beta)
    else:
        fx, fy, mask = contact_force_mask(ts, w[o + 4] - w[o + 2], w[o + 5] - w[o + 3], p, slip, cc, sc)
    a0, a1, a2, a3, a4, a5 = lin_accels(w[o], w[o + 1], w[o + 2], w[o + 3], w[o + 4], w[o + 5], w[o + 6], w[o + 7],
                                        w[o + 8], w[o + 9], w[o + 10], w[o + 11], fx, fy, cw, sw, pt)
    return a0, a1, a2, a3, a4, a5, mask


@njit(cache=True, inline="always", fastmath=_FMV)
def _output_sample(i, tk, dt, w, cc0, sc0, cw0, sw0, p, slip, gen, pt, jw, beta, disp, vel, acc):
    """Row ``i`` of the outputs at time ``tk``, ``dt`` s after the step start, from the state in ``w[W_T:]``.

    Displacement (m) and velocity (m/s) as stored; acceleration (m/s²) by Eq. (1) there (:func:`_accels_at`, ball
    ``jw`` in the defect window at extra clearance ``beta`` m), with the cage and shaft angles rotated by ``dt``
    from their step-start cos/sin.
    """
    cc, sc = rot_small(cc0, sc0, pt[P_WC] * dt)
    cw, sw = rot_small(cw0, sw0, pt[P_WS] * dt)
    a0, a1, a2, a3, a4, a5, _ = _accels_at(tk, w, W_T, cc, sc, cw, sw, p, slip, gen, pt, jw, beta)
    for m in range(6):
        disp[i, m] = w[W_T + m]
        vel[i, m] = w[W_T + 6 + m]
    acc[i, 0], acc[i, 1], acc[i, 2] = a0, a1, a2
    acc[i, 3], acc[i, 4], acc[i, 5] = a3, a4, a5


@njit(cache=True, inline="always", fastmath=_FMV)
def _stage(st, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm):
    """Stage ``st`` (1-6) of a Tsitouras 5(4) step; returns the contact mask there.

    The trial state from the stage values before it, Eq. (1) at it (:func:`_accels_at`) and its stage value, all
    in ``w``.  The stepper calls it six times with a literal ``st`` (numba inlines it), so that each copy keeps
    only its own branch: a straight-line step, 4-7 % faster than a loop over the stages (interleaved A/B).  The
    arithmetic is the loop's; the compiled results differ from it at round-off level only (the fast-math flags let
    LLVM order and fuse the sums differently), which on the bench scenario left every step count unchanged.
    """
    n = N_STATE
    if st == 1:
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[1, 0] * w[km])
    elif st == 2:
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[2, 0] * w[km] + _A[2, 1] * w[km + n])
    elif st == 3:
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[3, 0] * w[km] + _A[3, 1] * w[km + n] + _A[3, 2] * w[km + 2 * n])
    elif st == 4:
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[4, 0] * w[km] + _A[4, 1] * w[km + n] + _A[4, 2] * w[km + 2 * n]
                                           + _A[4, 3] * w[km + 3 * n])
    elif st == 5:
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[5, 0] * w[km] + _A[5, 1] * w[km + n] + _A[5, 2] * w[km + 2 * n]
                                           + _A[5, 3] * w[km + 3 * n] + _A[5, 4] * w[km + 4 * n])
    else:  # y1: the 5th-order weights
        for m in range(n):
            km = W_K + m
            w[W_T + m] = w[W_Y + m] + h * (_A[6, 0] * w[km] + _A[6, 1] * w[km + n] + _A[6, 2] * w[km + 2 * n]
                                           + _A[6, 3] * w[km + 3 * n] + _A[6, 4] * w[km + 4 * n]
                                           + _A[6, 5] * w[km + 5 * n])
    if st >= 5:
        ts = t_new
        cc, sc, cw, sw = cc1, sc1, cw1, sw1
    else:
        ts = t + _C[st] * h
        cc, sc, cw, sw = rot[st - 1, 0], rot[st - 1, 1], rot[st - 1, 2], rot[st - 1, 3]
    a0, a1, a2, a3, a4, a5, mask1 = _accels_at(ts, w, W_T, cc, sc, cw, sw, p, slip, gen, pt, jwm,
                                               w[W_B + st])
    for m in range(6):
        w[W_K + st * n + m] = w[W_T + 6 + m]
    w[W_K + st * n + 6] = a0
    w[W_K + st * n + 7] = a1
    w[W_K + st * n + 8] = a2
    w[W_K + st * n + 9] = a3
    w[W_K + st * n + 10] = a4
    w[W_K + st * n + 11] = a5
    return mask1


# error_model="numpy": IEEE results instead of a zero-divisor test before every division (no divisor here can be
# zero: tolerances and steps are positive); non-finite states are still caught by the explicit checks
@njit(cache=True, fastmath=_FMV, error_model="numpy")
def integrate_chunk(y, t, h, t_out, i0, i1, p, slip, gen, rtol, atol, h_max, max_steps, disp, vel, acc, stats,
                    yscale, tau):
    """Advance the state ``y`` (in place) from ``t`` past ``t_out[i1-1]``, filling the outputs from row ``i0`` on.

    Adaptive Tsitouras 5(4) pair with FSAL and Hairer's dopri5 step-size control (safety 0.9, factors in [0.1,
    10], Lund stabilisation β = 0.04); the error norm is the RMS of (local error)/(atol_i + rtol_i·max(|y_i|,
    |y_new_i|, s_i)) with per-state tolerances ``rtol`` and ``atol`` (arrays of 12) and s_i the recent peak of
    |y_i| (``yscale``, decaying with time constant ``tau``): the error per step is held relative to the size of
    each state's oscillation rather than to its instantaneous value, which tightens the control needlessly at
    every zero crossing (the acceptance measure, a relative L2 error over the record, is relative to the
    signal's size too).
    Steps land exactly on the kinks in time reported by :func:`next_kink` (defect-window edges, slip knots), so
    that no step straddles one.  When a trial step changes the set of balls in contact, the instant of the first
    change is located on its continuous extension (:func:`first_contact_change`) and the step is retaken to end
    there (also when the trial failed the error test, whose failure the change usually caused): the α^{3/2}
    contact law is not smooth at α = 0, and a step across that point makes the embedded error estimate
    unreliable.  After repeated rejections at the same time the step is cut with the
    order of accuracy estimated from the last two trials (a kink makes the error fall slower than h⁵).
    Output at ``t_out`` uses Tsitouras' 4th-order continuous extension, and the acceleration of each sample is
    Eq. (1) evaluated at the interpolated state (as :func:`rhs` would give).  cos/sin of the cage and shaft angles
    are advanced by small-angle rotations from the step start and recomputed exactly at every landing.

    Parameters
    ----------
    gen : None or ndarray
        ``None`` selects the specialised contact loop :func:`race_force` (valid when :func:`specialised_contact`
        is true; the stepper is then compiled without the general loop), the slip table the general one.
    disp, vel, acc : ndarray, shape (n_out, 6)
        Output arrays: displacement (m), velocity (m/s), acceleration (m/s²) of each DOF.
    stats : ndarray of int64, shape (5,)
        Accumulates accepted steps, rejected steps, right-hand-side calls, landings on kinks and on contact changes.
    yscale : ndarray, shape (12,)
        Recent peak magnitude of each state (m, m/s), updated in place; start with |y0|.
    tau : float
        Its forgetting time (s).

    Returns
    -------
    (status, t, h, dof, i_out) : tuple
        ``status`` is one of the ``STATUS_*`` codes, ``t`` the time reached (s), ``h`` the next step (s), ``dof``
        the offending state index on failure (−1 otherwise), ``i_out`` the first output row not yet written (the
        last step's dense output also fills the rows in (t_out[i1-1], t], so a chunk never leaves a sample to be
        filled from a later state).
    """
    n = N_STATE
    n_out = t_out.shape[0]
    pt = param_tuple(p)
    # one work array holds the state, the trial state, the stage values and the dense-output coefficients at
    # fixed offsets (W_*): LLVM can then prove the 12-wide stage loops free of aliasing and vectorise them
    w = np.empty(W_SIZE)
    for m in range(n):
        w[W_Y + m] = y[m]
    if gen is None:
        fill_ball_directions(w, W_TAB, int(p[P_NB]))
    rot = np.empty((4, 4))  # cos/sin of the cage and shaft angles at stages 2-5 of the current step
    ru = pt[P_WC] - pt[T_WSU]  # rate of the defect angle u (rad/s; see window_position)
    xlim = p[P_XLIM]
    wc = p[P_WC]
    ws = p[P_WS]
    jump = p[P_FKIND] != 0.0 and p[P_FWIN] < p[P_FGAMMA] * (1.0 - 1e-12)  # printed half window: β jumps
    cc0 = math.cos(wc * t)
    sc0 = math.sin(wc * t)
    cw0 = math.cos(ws * t)
    sw0 = math.sin(ws * t)
    mask0 = _eval_rhs(gen, t + 1e-13 if jump else t, y, p, slip, pt, w, w[W_K:W_K + n])
    stats[2] += 1
    track = int(p[P_NB]) <= 63
    forced = False
    t_ev = next_kink(t, p, slip)
    lfacold = LOG_1EM4  # log of Hairer's facold
    i_out = i0
    steps = 0
    n_rej = 0
    err_prev = 0.0
    h_prev = 0.0
    # outputs at or before the current time (e.g. t_out[0] == t0)
    while i_out < n_out and t_out[i_out] <= t:
        for m in range(n):
            w[W_T + m] = w[W_Y + m]
        tk = t_out[i_out]
        jwk, umk = window_position(tk, pt)
        _output_sample(i_out, tk, tk - t, w, cc0, sc0, cw0, sw0, p, slip, gen, pt, jwk, window_beta(umk, pt),
                       disp, vel, acc)
        i_out += 1
    while i_out < i1:
        if steps >= max_steps:
            return STATUS_MAX_STEPS, t, h, -1, i_out
        if h > h_max:
            h = h_max
        if h < 1e-15:
            return STATUS_STEP_UNDERFLOW, t, h, -1, i_out
        land = False
        dt_ev = t_ev - t
        if h >= dt_ev:
            h = dt_ev
            land = True
        elif 2.0 * h > dt_ev and not forced:
            h = 0.5 * dt_ev
        forced = False
        t_new = t_ev if land else t + h
        # the ball inside the defect window, found once per step at its midpoint: steps land on the window's
        # edges, so that ball and whether it is inside stay the same over the step while its angle past the
        # leading edge grows linearly (rate ω_c − ω_s for an inner-race defect, ω_c for an outer-race one)
        t_mid = t + 0.5 * h
        jwm, umm = window_position(t_mid, pt)
        # β of that ball at every stage, up front (a sine each, off the chain of force evaluations); the angle is
        # held inside the window, so that a stage on an edge the step lands on takes the step's own side of it
        # (the printed half window's β jumps at its trailing edge; rounding must not pick the far side)
        for st in range(1, 7):
            w[W_B + st] = window_beta(min(umm + ru * ((t_new if st >= 5 else t + _C[st] * h) - t_mid),
                                          pt[T_UWIDTH]), pt) if jwm >= 0 else 0.0
        cc1, sc1 = rot_small(cc0, sc0, wc * h)
        cw1, sw1 = rot_small(cw0, sw0, ws * h)
        # every stage's angles up front: independent of the stage values, so they overlap instead of each sitting
        # on the critical path between two force evaluations
        for st in range(1, 5):
            rot[st - 1, 0], rot[st - 1, 1] = rot_small(cc0, sc0, wc * _C[st] * h)
            rot[st - 1, 2], rot[st - 1, 3] = rot_small(cw0, sw0, ws * _C[st] * h)
        # the six stages, written out (see _stage)
        _stage(1, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        _stage(2, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        _stage(3, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        _stage(4, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        _stage(5, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        mask1 = _stage(6, w, h, t, t_new, rot, cc1, sc1, cw1, sw1, p, slip, gen, pt, jwm)
        # the last stage was evaluated at y1 = y + h Σ b_i k_i (row 6 of _A)
        for m in range(n):
            w[W_1 + m] = w[W_T + m]
        stats[2] += 6
        err = 0.0
        for m in range(n):
            km = W_K + m
            e = (_E[0] * w[km] + _E[1] * w[km + n] + _E[2] * w[km + 2 * n] + _E[3] * w[km + 3 * n]
                 + _E[4] * w[km + 4 * n] + _E[5] * w[km + 5 * n] + _E[6] * w[km + 6 * n])
            e *= h / (atol[m] + rtol[m] * max(max(abs(w[W_Y + m]), abs(w[W_1 + m])), yscale[m]))
            err += e * e
        err = math.sqrt(err / n)
        steps += 1
        if not math.isfinite(err):
            # a non-finite trial: shrink hard and retry; report only if the step collapses
            stats[1] += 1
            h *= 0.1
            n_rej = 0
            continue
        changed = track and mask1 != mask0 and err < 100.0  # (a trial 100x off: shrink normally first)
        if changed or (err <= 1.0 and i_out < n_out and t_out[i_out] <= t_new):
            # coefficients of the continuous extension y + θ(d0 + (1−θ)(d1 + θ(d2 + (1−θ)d3))); Tsitouras' b_i(θ)
            # match y and f at both ends, so d0..d2 are the cubic Hermite terms and only d3 needs every stage
            for m in range(n):
                ydiff = w[W_1 + m] - w[W_Y + m]
                bspl = h * w[W_K + m] - ydiff
                w[W_D + m] = ydiff
                w[W_D + n + m] = bspl
                w[W_D + 2 * n + m] = ydiff - h * w[W_K + 6 * n + m] - bspl
                w[W_D + 3 * n + m] = h * (_D[3, 0] * w[W_K + m] + _D[3, 1] * w[W_K + n + m]
                                          + _D[3, 2] * w[W_K + 2 * n + m] + _D[3, 3] * w[W_K + 3 * n + m]
                                          + _D[3, 4] * w[W_K + 4 * n + m] + _D[3, 5] * w[W_K + 5 * n + m]
                                          + _D[3, 6] * w[W_K + 6 * n + m])
        if changed:
            # a ball gains or loses contact inside the step: retake the step up to the first such instant
            th = first_contact_change(mask0 ^ mask1, t, h, y, w, W_D, p, slip, cc0, sc0)
            if 1e-3 < th < 0.999:
                h *= th
                forced = True
                stats[4] += 1
                continue
        if err <= 1.0:
            # Hairer's dopri5 PI control with beta = 0.04: fac = err^0.17 / facold^0.04 (0.17 = 0.2 - 0.75 beta)
            lerr = math.log(err) if err > 1e-300 else -690.0
            fac = max(0.1, min(5.0, math.exp(0.17 * lerr - 0.04 * lfacold) / 0.9))
            h_new = h / fac
            lfacold = max(lerr, LOG_1EM4)
            n_rej = 0
            stats[0] += 1
            # dense output for every requested time inside (t, t_new]
            if i_out < n_out and t_out[i_out] <= t_new:
                while i_out < n_out and t_out[i_out] <= t_new:
                    tk = t_out[i_out]
                    th = (tk - t) / h
                    th1 = 1.0 - th
                    for m in range(n):
                        dm = W_D + m
                        w[W_T + m] = w[W_Y + m] + th * (w[dm] + th1 * (w[dm + n] + th * (w[dm + 2 * n]
                                                                                       + th1 * w[dm + 3 * n])))
                    bk = window_beta(min(umm + ru * (tk - t_mid), pt[T_UWIDTH]), pt) if jwm >= 0 else 0.0
                    _output_sample(i_out, tk, tk - t, w, cc0, sc0, cw0, sw0, p, slip, gen, pt, jwm, bk, disp, vel,
                                   acc)
                    i_out += 1
            decay = max(0.0, 1.0 - h / tau)  # first order in h/tau, steps are far shorter than tau
            for m in range(n):
                w[W_Y + m] = w[W_1 + m]
                w[W_K + m] = w[W_K + 6 * n + m]
                yscale[m] = max(abs(w[W_1 + m]), yscale[m] * decay)
            for m in range(n):
                y[m] = w[W_Y + m]
            t = t_new
            mask0 = mask1
            for m in range(n):
                if not math.isfinite(w[W_Y + m]):
                    return STATUS_NONFINITE, t, h, m, i_out
            for m in range(6):
                if abs(w[W_Y + m]) > xlim:
                    return STATUS_DIVERGED, t, h, m, i_out
            if land:
                stats[3] += 1
                cc0 = math.cos(wc * t)
                sc0 = math.sin(wc * t)
                cw0 = math.cos(ws * t)
                sw0 = math.sin(ws * t)
                if jump:  # β jumps here: take the slope on the far side of the edge
                    mask0 = _eval_rhs(gen, t + 1e-13, y, p, slip, pt, w, w[W_K:W_K + n])
                    stats[2] += 1
                t_ev = next_kink(t, p, slip)
            else:
                cc0, sc0, cw0, sw0 = cc1, sc1, cw1, sw1
        else:
            stats[1] += 1
            order = 5.0
            if n_rej > 0 and err < err_prev and h < h_prev:
                # repeated rejection: the error falls like h^order, estimated from the last two trials
                order = max(1.0, min(5.0, math.log(err_prev / err) / math.log(h_prev / h)))
            err_prev = err
            h_prev = h
            n_rej += 1
            h_new = h * max(0.1, 0.9 * err ** (-1.0 / order))
        h = h_new
    return STATUS_OK, t, h, -1, i_out


"""Layout of the kernels' packed arrays: the parameter vector, its derived tuple, the stepper's work array.

State vector (SI): ``y = [x_p, y_p, x_o, y_o, x_i, y_i, ẋ_p, ẏ_p, ẋ_o, ẏ_o, ẋ_i, ẏ_i]`` (m, m/s).  The parameters
are packed into one float64 vector of ``N_PAR`` entries at the ``P_*`` indices (built by
:func:`vibroacoustic.model.simulation.pack_parameters`); :func:`param_tuple` appends the derived constants at the
``T_*`` indices; the stepper keeps its state, stages and dense-output coefficients in one work array at the
``W_*`` offsets.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "P_MP", "P_MO", "P_MI", "P_KPX", "P_KPY", "P_KOX", "P_KOY", "P_CPX", "P_CPY", "P_COX", "P_COY", "P_CB",
    "P_KB", "P_CLEAR", "P_NB", "P_EXP", "P_WS", "P_WC", "P_FUNB", "P_UNBMODE", "P_G", "P_FKIND", "P_FDEPTH",
    "P_FGAMMA", "P_FEPS", "P_FWIN", "P_WBS", "P_SLIP_ON", "P_SLIP_DT", "P_XLIM", "P_COSSP", "P_SINSP", "N_PAR",
    "FAULT_CODES", "N_STATE", "STATUS_OK", "STATUS_NONFINITE", "STATUS_DIVERGED", "STATUS_STEP_UNDERFLOW",
    "STATUS_MAX_STEPS", "TWO_PI", "LOG_1EM4", "T_IMP", "T_IMO", "T_IMI", "T_WSU", "T_UWIDTH", "T_SPACING",
    "T_ISPACING", "N_TUPLE", "N_LANES", "W_DIRS", "W_Y", "W_T", "W_1", "W_K", "W_D", "W_TAB", "W_B", "W_SIZE",
    "param_tuple", "_FM", "_FMV", "KERNEL_FLAGS",
]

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

# fast-math flag sets of the hot kernels.  _FM: LLVM may fuse a*b + c into FMAs and use reciprocals
# (round-off-level changes only; no assumptions about NaN or infinity, so the non-finite checks stay exact).
# _FMV: the stepper and its contact loop may also reassociate sums (and ignore the sign of zero), which lets LLVM
# vectorise the sum of the ball forces; again round-off-level changes only.
_FM = {"contract", "arcp"}
_FMV = {"contract", "arcp", "reassoc", "nsz"}

# the flags of every kernel compiled on its own, i.e. every one not inline="always" except the stepper.  Such a
# kernel can exist in two copies in one process: its own compiled library and the copy linked into a caller's,
# and a call goes to whichever the JIT linker met first (one that was compiled or loaded from the cache earlier).
# With fast-math flags the two copies round differently (LLVM fuses and reassociates each as inlining allows), so
# results would depend on what ran first; without them every copy gives the IEEE result of the source.  Both
# flags are set because a kernel that leaves one unset inherits it from the caller it is first compiled for
# (numba 0.68 numba/core/cpu.py, CPUTargetOptions.finalize: flags.inherit_if_not_set).  The stepper
# (integrate_chunk) has one copy and keeps _FMV; the contact loops it inlines are compiled with its flags.
# How this was found: docs/performance.md, "One result whatever ran first".
KERNEL_FLAGS = {"fastmath": False, "error_model": "numpy"}

# ---- derived constants appended by param_tuple ----------------------------------------------------------------
T_IMP, T_IMO, T_IMI = N_PAR, N_PAR + 1, N_PAR + 2  # reciprocal masses (1/kg)
T_WSU, T_UWIDTH = N_PAR + 3, N_PAR + 4  # ω_s for an inner-race defect, else 0 (rad/s); window width (-1: none)
T_SPACING = N_PAR + 5  # ball spacing 2π/M (rad)
T_ISPACING = N_PAR + 6  # its reciprocal (1/rad)
N_TUPLE = N_PAR + 7

# ball slots of the vectorised contact loop (balls beyond the bearing's M are padded with zeros): three 4-wide
# vectors (the slot count was chosen by measurement: docs/performance.md)
N_LANES = 12
W_DIRS = 2 * N_LANES  # length of the ball-direction table: cos then sin of 2π j/M for j < N_LANES

# offsets in the stepper's work array: state, trial state, 5th-order result, 7 stage values, 4 dense coefficients,
# the ball directions
W_Y, W_T, W_1, W_K = 0, N_STATE, 2 * N_STATE, 3 * N_STATE
W_D = W_K + 7 * N_STATE
W_TAB = W_D + 4 * N_STATE  # ball-direction table of race_force (ball_direction_table)
W_B = W_TAB + W_DIRS  # β of the defect-window ball at stages 1-6 (index W_B + stage)
W_SIZE = W_B + 7


@njit(cache=True, **KERNEL_FLAGS)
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

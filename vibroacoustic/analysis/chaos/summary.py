"""All chaos indicators of one response signal, and a tidy table row for reports."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..._validate import positive as _positive
from ..._validate import series_1d
from ...errors import InputError
from ._checks import Flow, _check_rng
from .lyapunov import BenettinResult, LyapunovResult, lyapunov_benettin, lyapunov_rosenstein
from .poincare import PoincareSection, poincare_section, strobe
from .zero_one import ZeroOneResult, zero_one_test

# ---------------------------------------------------------------------------------------------------------------
# summary for a response signal
# ---------------------------------------------------------------------------------------------------------------
K_THRESHOLD = 0.5
"""K of the 0–1 test above which a non-periodic response counts as chaotic (midway between 0 and 1)."""


@dataclass(frozen=True)
class ChaosIndicators:
    """All chaos indicators of one response signal at one shaft speed.

    Attributes
    ----------
    poincare : PoincareSection
        Section at the shaft period.
    zero_one : ZeroOneResult
        0–1 test on the displacement strobed :attr:`samples_per_period` times per shaft period (K is NaN when
        the run had too few revolutions).
    lyapunov : LyapunovResult
        Rosenstein estimate of the largest Lyapunov exponent of the displacement (1/s).
    shaft_hz : float
        Shaft speed (Hz).
    samples_per_period : int
        Strobe samples per shaft period fed to the 0–1 test (1 = the Poincaré section itself).
    benettin : BenettinResult or None
        Two-trajectory estimate from the system's flow (1/s), when one was computed
        (:func:`response_chaos_indicators` with ``flow=``, or :meth:`with_benettin`). It uses the full state,
        so it is preferred over the single-signal Rosenstein estimate wherever both exist.
    """

    poincare: PoincareSection
    zero_one: ZeroOneResult
    lyapunov: LyapunovResult
    shaft_hz: float
    samples_per_period: int
    benettin: BenettinResult | None = None

    def with_benettin(self, result: BenettinResult) -> ChaosIndicators:
        """A copy with a Benettin estimate attached."""
        if not isinstance(result, BenettinResult):
            raise InputError("with_benettin needs a BenettinResult")
        return replace(self, benettin=result)

    @property
    def K(self) -> float:
        """0–1 test result K (dimensionless)."""
        return self.zero_one.K

    @property
    def lyapunov_method(self) -> str:
        """``"benettin"`` when a flow estimate is attached, else ``"rosenstein"``."""
        return "rosenstein" if self.benettin is None else "benettin"

    @property
    def lyapunov_exponent(self) -> float:
        """Largest Lyapunov exponent (1/s): Benettin's when attached, else Rosenstein's."""
        return self.lyapunov.exponent if self.benettin is None else self.benettin.exponent

    @property
    def verdict(self) -> str:
        """Classification from the three indicators.

        ``"periodic"`` (a period-p Poincaré section to within the same-point tolerance), ``"quasi-periodic"``
        (aperiodic section, K < 0.5), ``"chaotic"`` (aperiodic, K ≥ 0.5 and λ_1 > 0) or ``"undetermined"``
        (aperiodic, K ≥ 0.5 and λ_1 ≤ 0, or K not computed because the run is too short). A Benettin
        λ_1 < 0 (an attracting, stable response) overrides K: "quasi-periodic" for an aperiodic section.
        "quasi-periodic" means regular but not periodic at the shaft period; a transient that has not
        decayed within the analysed window also lands here.
        """
        if self.poincare.periodicity > 0:
            return "periodic"
        if self.benettin is not None and self.benettin.exponent < 0:
            return "quasi-periodic"
        if not np.isfinite(self.K):
            return "undetermined"
        if self.K < K_THRESHOLD:
            return "quasi-periodic"
        return "chaotic" if self.lyapunov_exponent > 0 else "undetermined"

    def as_dict(self) -> dict:
        """The scalar indicators as a flat dict (units in the key names; NaN where not computed)."""
        b = self.benettin
        return {
            "shaft_hz": self.shaft_hz,
            "poincare_points": self.poincare.n_points,
            "poincare_distinct": self.poincare.n_distinct,
            "poincare_period": self.poincare.periodicity,
            "poincare_tolerance": self.poincare.tolerance,
            "zero_one_K": self.K,
            "zero_one_n": self.zero_one.n_samples,
            "zero_one_samples_per_period": self.samples_per_period,
            "zero_one_oversampled": self.zero_one.oversampled,
            "lyapunov_per_s": self.lyapunov_exponent,
            "lyapunov_per_rev": self.lyapunov_exponent / self.shaft_hz,
            "lyapunov_method": self.lyapunov_method,
            "rosenstein_per_s": self.lyapunov.exponent,
            "rosenstein_fit_start_s": self.lyapunov.fit_start,
            "rosenstein_fit_stop_s": self.lyapunov.fit_stop,
            "rosenstein_emb_dim": self.lyapunov.emb_dim,
            "rosenstein_lag_samples": self.lyapunov.lag,
            "benettin_per_s": float("nan") if b is None else b.exponent,
            "benettin_stderr_per_s": float("nan") if b is None else b.stderr,
            "benettin_time_s": float("nan") if b is None else b.interval * b.running.size,
            "verdict": self.verdict,
        }


def chaos_indicators(
    signal,
    sample_rate: float,
    shaft_hz: float,
    rng: np.random.Generator,
    *,
    velocity=None,
    start_time: float = 0.0,
    t0: float = 0.0,
    tolerance: float = 1e-2,
    max_period: int = 16,
    samples_per_period: int = 1,
    zero_one_min_points: int = 100,
    emb_dim: int = 5,
    lyapunov_fit_range: tuple[float, float] | None = None,
    lyapunov_max_points: int | None = 20_000,
) -> ChaosIndicators:
    """Poincaré point count, 0–1 test K and largest Lyapunov exponent of one response signal.

    Parameters
    ----------
    signal : array_like, shape (n,)
        Steady-state displacement (m), e.g. the pedestal y of a ``Response.steady()``, uniformly sampled.
    sample_rate : float
        Sample rate (Hz).
    shaft_hz : float
        Shaft speed (Hz); the strobe period is 1/shaft_hz.
    rng : numpy.random.Generator
        Source of the 0–1 test's random frequencies.
    velocity : array_like, shape (n,), optional
        Velocity (m/s) for the (x, ẋ) section; default: second-order central differences of ``signal``
        (:func:`numpy.gradient`).
    start_time : float
        Time of the first sample (s) on the clock of the shaft angle (shaft angle = 2π·shaft_hz·t).
    t0 : float
        Strobe phase (s): sections at t0 + k/shaft_hz.
    tolerance : float
        Same-point radius of the Poincaré count, fraction of the attractor size.
    max_period : int
        Largest Poincaré period sought.
    samples_per_period : int
        Strobe samples per revolution fed to the 0–1 test. When m = 1 and the section is period-p, its sub-tolerance
        jitter (round-off) is removed first, so K = 0 there. The default 1 uses the Poincaré samples, which
        Gottwald & Melbourne (2009) recommend for forced systems: they are not oversampled and carry no forced
        periodic component. m > 1 mixes strobe phases; the forced oscillation then adds bounded terms to
        M_c(n) that can pull K of a chaotic response far below 1 (Ueda's Duffing oscillator: K = 0.25 at
        m = 4 against 0.99 at m = 1), so use it only to check robustness.
    zero_one_min_points : int
        Fewest samples for the 0–1 test; with fewer (a short run) K is NaN and the verdict of an aperiodic
        section is "undetermined". Several hundred revolutions give a clear K.
    emb_dim : int
        Embedding dimension of the Rosenstein estimate.
    lyapunov_fit_range : (float, float), optional
        Fit range (s) of the divergence curve; default see :func:`lyapunov_rosenstein`.
    lyapunov_max_points : int or None
        Leading samples used for the Rosenstein estimate.

    Returns
    -------
    ChaosIndicators
    """
    x = series_1d(signal, "signal", 16)
    fs = _positive("sample rate", sample_rate)
    f = _positive("shaft speed", shaft_hz)
    _check_rng(rng)
    v = np.gradient(x, 1.0 / fs) if velocity is None else series_1d(velocity, "velocity", 16)
    T = 1.0 / f
    sec = poincare_section(
        x, v, fs, T, t0=t0, start_time=start_time, tolerance=tolerance, max_period=max_period
    )
    n_rev = sec.n_points
    if n_rev < 2:
        raise InputError(f"the signal spans {x.size / fs:g} s: fewer than two shaft revolutions")
    m = int(samples_per_period)
    if not 1 <= m <= fs * T / 2:
        raise InputError(f"samples_per_period must be between 1 and {int(fs * T / 2)}, got {samples_per_period!r}")
    if m == 1:
        series = sec.points[:, 0]
    else:
        _, series = strobe(x, fs, T / m, t0=t0, start_time=start_time)
    if sec.periodicity > 0 and m == 1:
        # A period-p section repeats to within the same-point tolerance; what is left is integration round-off,
        # which the 0–1 test would read as diffusion (noise drives K towards 1: Gottwald & Melbourne, Physica D
        # 212 (2005) 100–110). Test the exactly periodic sequence of the p cluster means instead.
        p = sec.periodicity
        phase_means = np.array([series[k::p].mean() for k in range(p)])
        series = phase_means[np.arange(series.size) % p]
    if series.size >= max(int(zero_one_min_points), 20):
        zo = zero_one_test(series, rng)
    else:
        zo = ZeroOneResult(float("nan"), np.empty(0), np.empty(0), int(series.size), 0, False)
    ly = lyapunov_rosenstein(
        x, fs, emb_dim=emb_dim, fit_range=lyapunov_fit_range, max_points=lyapunov_max_points
    )
    return ChaosIndicators(poincare=sec, zero_one=zo, lyapunov=ly, shaft_hz=f, samples_per_period=m)


def response_chaos_indicators(
    resp,
    rng: np.random.Generator,
    dof: str = "y_p",
    *,
    flow: Flow | None = None,
    benettin_revolutions: int = 150,
    benettin_transient_revolutions: int = 20,
    benettin_d0: float = 1e-6,
    **kwargs,
) -> ChaosIndicators:
    """:func:`chaos_indicators` of one DOF of a simulated response after its transient.

    Displacement (m), velocity (m/s), shaft speed and sample rate come from the
    :class:`~vibroacoustic.model.response.Response`.

    Parameters
    ----------
    resp : Response
        A simulation result.
    rng : numpy.random.Generator
        Source of the 0–1 test's random frequencies and of the Benettin perturbation direction.
    dof : str
        Degree of freedom, default the pedestal in y (the paper's Figure 4).
    flow : callable, optional
        ``flow(y0, t0, T) -> y`` of the simulated system (12 states: 6 displacements in m, then 6 velocities
        in m/s, DOF order of the response; t0 in s on the clock of the response). When given,
        :func:`lyapunov_benettin` runs from the state at the end of the transient with the shaft period as
        interval, ``scale`` = peak-to-peak of each state after the transient, and the result is attached.
    benettin_revolutions, benettin_transient_revolutions : int
        Renormalisation intervals (shaft revolutions) averaged, and run first and discarded.
    benettin_d0 : float
        Separation in the scaled norm (dimensionless; a fraction of the attractor size).
    **kwargs
        Passed on to :func:`chaos_indicators`.

    Returns
    -------
    ChaosIndicators
    """
    s = resp.steady()
    res = chaos_indicators(
        s.disp(dof), s.sample_rate, s.shaft_speed, rng, velocity=s.vel(dof), start_time=float(s.time[0]),
        **kwargs,
    )
    if flow is None:
        return res
    y0 = np.r_[s.displacement[0], s.velocity[0]]
    scale = np.r_[np.ptp(s.displacement, axis=0), np.ptp(s.velocity, axis=0)]
    tiny = np.r_[np.full(s.displacement.shape[1], 1e-12), np.full(s.velocity.shape[1], 1e-9)]
    scale = np.maximum(scale, tiny)
    ben = lyapunov_benettin(
        flow, y0, interval=1.0 / s.shaft_speed, n_intervals=int(benettin_revolutions),
        n_transient=int(benettin_transient_revolutions), t0=float(s.time[0]), d0=benettin_d0, scale=scale,
        rng=rng,
    )
    return res.with_benettin(ben)


def indicators_row(result: ChaosIndicators, **labels):
    """One-row tidy :class:`pandas.DataFrame` of a :class:`ChaosIndicators`, for a table against fault size.

    Parameters
    ----------
    result : ChaosIndicators
        The indicators.
    **labels
        Leading columns that identify the case, e.g. ``fault="inner", fault_length_mm=1.0``.

    Returns
    -------
    pandas.DataFrame
        Columns: the labels, then :meth:`ChaosIndicators.as_dict` (``shaft_hz``, ``poincare_points``,
        ``poincare_distinct``, ``poincare_period``, ``zero_one_K``, ``lyapunov_per_s``, ``lyapunov_per_rev``,
        ``lyapunov_method``, ``rosenstein_*`` with the fit range in s, ``benettin_*``, ``verdict``, …).
        ``pandas.concat`` the rows of several cases.
    """
    import pandas as pd

    if not isinstance(result, ChaosIndicators):
        raise InputError("indicators_row needs a ChaosIndicators result")
    return pd.DataFrame([{**labels, **result.as_dict()}])

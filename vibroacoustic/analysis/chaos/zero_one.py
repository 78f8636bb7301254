"""The 0–1 test for chaos (Gottwald & Melbourne, SIAM J. Appl. Dyn. Syst. 8 (2009) 129–145)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..._validate import series_1d
from ...errors import InputError
from ._checks import _check_rng


# ---------------------------------------------------------------------------------------------------------------
# 0–1 test for chaos
# ---------------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ZeroOneResult:
    """Result of the 0–1 test for chaos.

    Attributes
    ----------
    K : float
        Median of :attr:`K_c` (dimensionless): ≈ 0 for regular (periodic or quasi-periodic) dynamics, ≈ 1 for
        chaotic dynamics.
    K_c : ndarray, shape (n_c,)
        Correlation coefficient of the regularised mean-square displacement with n, per frequency c.
    c : ndarray, shape (n_c,)
        The random frequencies c ∈ (π/5, 4π/5) (rad per sample).
    n_samples : int
        Length N of the tested series.
    n_cut : int
        Largest lag n of the mean-square displacement (N/10 by default).
    oversampled : bool
        P. Matthews' two crude oversampling checks (``z1test.m``, 2009) raised a flag: the range of the data
        exceeds 10 mean absolute increments, or the median K_c of the lower half of the c values exceeds that
        of the upper half by more than 0.5. Subsample the data more coarsely if True.
    """

    K: float
    K_c: np.ndarray
    c: np.ndarray
    n_samples: int
    n_cut: int
    oversampled: bool


def _msd_all_lags(z: np.ndarray, n_cut: int) -> np.ndarray:
    """Mean over j of |z(j+n) − z(j)|² for n = 1..n_cut, each row of ``z`` separately (via FFT)."""
    n_c, N = z.shape
    nfft = 1 << int(np.ceil(np.log2(2 * N)))
    Z = np.fft.fft(z, nfft, axis=1)
    acf = np.fft.ifft(Z * np.conj(Z), axis=1)[:, 1 : n_cut + 1].real  # Σ_j z(j+n) conj z(j)
    a2 = np.abs(z) ** 2
    cs = np.cumsum(a2, axis=1)
    total = cs[:, -1:]
    lags = np.arange(1, n_cut + 1)
    head = cs[:, N - 1 - lags]  # Σ_{j < N-n} |z_j|²
    tail = total - cs[:, lags - 1]  # Σ_{j >= n} |z_j|²
    return (head + tail - 2.0 * acf) / (N - lags)


def zero_one_test(
    series,
    rng: np.random.Generator,
    *,
    n_c: int = 100,
    c_range: tuple[float, float] = (np.pi / 5, 4 * np.pi / 5),
    n_cut: int | None = None,
) -> ZeroOneResult:
    """The 0–1 test for chaos, correlation method (Gottwald & Melbourne 2009, Section 3).

    For each of ``n_c`` frequencies c drawn uniformly from ``c_range``:

    * translation variables p_c(n) = Σ_{j=1}^{n} φ(j) cos(jc), q_c(n) = Σ_{j=1}^{n} φ(j) sin(jc);
    * mean-square displacement M_c(n) = mean_j [(p_c(j+n) − p_c(j))² + (q_c(j+n) − q_c(j))²] over
      j = 1..N−n, for n = 1..n_cut;
    * regularised D_c(n) = M_c(n) − V_osc(c, n), V_osc = (Eφ)² (1 − cos nc) / (1 − cos c);
    * K_c = corr(n, D_c(n)) over n = 1..n_cut.

    K = median K_c. The range (π/5, 4π/5) keeps c away from the resonances at 0 and π (ibid.). Apply the test
    to a series that is not oversampled — for a forced system the stroboscopic samples at the forcing period
    are a good choice (ibid., Section 5).

    Parameters
    ----------
    series : array_like, shape (N,)
        Scalar observable φ(j) (any unit; K is invariant to scaling). N of a few hundred is a minimum,
        N ≥ 1000 is advised.
    rng : numpy.random.Generator
        Source of the random c values.
    n_c : int
        Number of c values (100 in Gottwald & Melbourne).
    c_range : (float, float)
        Open interval of c (rad per sample), inside (0, π).
    n_cut : int, optional
        Largest lag; default N/10 (ibid.).

    Returns
    -------
    ZeroOneResult
    """
    phi = series_1d(series, "series", 20)
    _check_rng(rng)
    N = phi.size
    if n_cut is None:
        n_cut = max(2, int(round(N / 10)))
    n_cut = int(n_cut)
    if not 2 <= n_cut <= N // 2:
        raise InputError(f"n_cut must be between 2 and N/2 = {N // 2}, got {n_cut}")
    lo, hi = (float(c_range[0]), float(c_range[1]))
    if not 0.0 < lo < hi < np.pi:
        raise InputError(f"c_range must satisfy 0 < low < high < pi, got {c_range!r}")
    if int(n_c) < 1:
        raise InputError(f"n_c must be at least 1, got {n_c!r}")
    if np.ptp(phi) == 0.0:
        # a constant series is regular: M_c(n) = V_osc exactly, D_c ≡ 0, the correlation is undefined
        c = rng.uniform(lo, hi, int(n_c))
        return ZeroOneResult(0.0, np.zeros_like(c), c, N, n_cut, False)
    c = rng.uniform(lo, hi, int(n_c))
    j = np.arange(1, N + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * c[:, None] * j[None, :]), axis=1)  # p + i q
    M = _msd_all_lags(z, n_cut)
    n = np.arange(1, n_cut + 1)
    V = phi.mean() ** 2 * (1.0 - np.cos(n[None, :] * c[:, None])) / (1.0 - np.cos(c[:, None]))
    D = M - V
    nc = n - n.mean()
    Dc = D - D.mean(axis=1, keepdims=True)
    denom = np.sqrt(np.sum(nc**2) * np.sum(Dc**2, axis=1))
    Kc = np.where(denom > 0, Dc @ nc / np.where(denom > 0, denom, 1.0), 0.0)
    K = float(np.median(Kc))
    lower = c < c.mean()
    split = (
        float(np.median(Kc[lower]) - np.median(Kc[~lower])) if lower.any() and (~lower).any() else 0.0
    )
    mean_step = np.mean(np.abs(np.diff(phi)))
    oversampled = bool(np.ptp(phi) > 10.0 * mean_step or split > 0.5)
    return ZeroOneResult(K, Kc, c, N, n_cut, oversampled)

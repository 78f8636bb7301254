"""Would a listener notice it?  Level JNDs, A-weighted level, audibility in quiet, loudness, tones and modulation.

Every threshold carries its source.  Pressures are in pascals, levels in dB re 20 µPa, frequencies in hertz.

Models and sources
------------------
* **Level JND.**  A fixed 1 dB for everyday listening to a broadband machine sound (a change of about 1 dB is
  the smallest a listener notices outside the laboratory; Zwicker & Fastl, *Psychoacoustics*, 3rd ed. 2007,
  §7.1: ~0.5–1 dB for broadband noise in a 2-interval task; 1 dB is the customary engineering value), or the
  level-dependent pure-tone JND of Jesteadt, Wier & Green (1977), *J. Acoust. Soc. Am.* 61(1):169–177, whose
  fit over 200 Hz–8 kHz and 5–80 dB sensation level is the near-miss to Weber's law
  ΔI/I = 0.463 · (I/I₀)^(−0.072),  with I/I₀ = 10^(SL/10),  ΔL = 10·lg(1 + ΔI/I)  (dB),
  i.e. ΔL ≈ 1.5 dB at 5 dB SL, 0.9 dB at 40 dB SL and 0.5 dB at 80 dB SL (2-interval forced choice, 70.7 %
  correct).
* **Threshold of hearing.**  T_f of ISO 226:2023, Table 1 (free field, frontal incidence, binaural, otologically
  normal 18–25-year-olds), at the 29 preferred third-octave frequencies 20 Hz–12.5 kHz; between them linear in
  log-frequency.  Outside 20 Hz–12.5 kHz ISO 226 gives no value.
* **Audibility in quiet.**  A sound is taken as audible when the level in at least one third-octave band
  (IEC 61260-1 base-10 band edges) exceeds T_f at the band's mid-frequency — the pure-tone threshold applied to
  the band's power, exact for a tone and a close (slightly conservative) bound for noise narrower than a
  critical band.
* **Loudness.**  ISO 532-1:2017 Zwicker method for stationary sounds, computed by MoSQITo's ``loudness_zwst``
  (which follows the standard's program code); loudness level L_N = 40 + 10·log₂ N phon for N ≥ 1 sone and
  L_N = 40·(N + 0.0005)^0.35 below (ISO 532-1:2017, Formula (25)).  Validated against the standard's Annex B test
  signals at its tolerance (±5 % or ±0.1 sone, clause 5.1).
* **Tone audibility in noise.**  ISO 1996-2:2017 Annex J ("objective method for assessing the audibility of tones
  in noise — reference method"): critical bandwidth Δf_c = 25 + 75·(1 + 1.4 (f/kHz)²)^0.69 Hz (Zwicker & Terhardt
  1980), masking index a_v = −2 − lg(1 + (f/502)^2.5) dB, audibility ΔL_ta = L_pt − L_pn − a_v; the tone is
  audible when ΔL_ta > 0 dB, and the standard's adjustment K_t is 0 for ΔL_ta < 4 dB, ΔL_ta − 4 for
  4–10 dB and 6 dB above.  Beside it, the ECMA-418-1 tone-to-noise ratio and its *prominence* criterion
  (MoSQITo's ``tnr_ecma_st``), a stricter test than audibility.
* **Modulation detection.**  Sinusoidal amplitude-modulation detection threshold 20·lg m ≈ −25 dB (m ≈ 0.056) at
  low modulation rates, rising as a first-order low-pass with a 64 Hz corner (time constant 2.5 ms) for a
  broadband-noise carrier (Viemeister 1979, *J. Acoust. Soc. Am.* 66(5):1364–1380), and flat up to about
  130 Hz for a tonal carrier ≥ 2 kHz (Kohlrausch, Fassel & Dau 2000, *J. Acoust. Soc. Am.* 108(2):723–734).
  These are 50 %-observer laboratory values (±3 dB across listeners); everyday noticing needs more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._validate import signal_1d
from ..errors import InputError
from ..units import P_REF_AIR
from ._verdict import HearingVerdict, margin_level_db

__all__ = [
    "LEVEL_JND_DB",
    "ISO226_FREQUENCIES_HZ",
    "ISO226_THRESHOLD_DB",
    "level_jnd_db",
    "jesteadt_jnd_db",
    "hearing_threshold_db",
    "a_weighted_level_db",
    "third_octave_levels",
    "ThirdOctaveLevels",
    "audibility_in_quiet",
    "loudness",
    "loudness_from_third_octaves",
    "Loudness",
    "loudness_level_phon",
    "critical_bandwidth_hz",
    "masking_index_db",
    "tone_audibility",
    "ToneAudibility",
    "tone_prominence",
    "modulation_depth",
    "modulation_threshold",
    "modulation_audibility",
    "level_change_verdict",
    "loudness_change_verdict",
]

LEVEL_JND_DB = 1.0
"""Level change a listener notices in everyday listening to a steady broadband sound (dB).

Zwicker & Fastl, *Psychoacoustics* (3rd ed., 2007), §7.1: the just-noticeable level difference of broadband
noise is 0.5–1 dB in the laboratory; 1 dB is the customary value for everyday listening (a conservative choice).
"""

ISO226_FREQUENCIES_HZ = np.array([
    20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600, 2000,
    2500, 3150, 4000, 5000, 6300, 8000, 10000, 12500,
], dtype=float)
"""The 29 preferred frequencies (ISO 266) of ISO 226:2023 Table 1 (Hz)."""

ISO226_THRESHOLD_DB = np.array([
    78.1, 68.7, 59.5, 51.1, 44.0, 37.5, 31.5, 26.5, 22.1, 17.9, 14.4, 11.4, 8.6, 6.2, 4.4, 3.0, 2.2, 2.4, 3.5,
    1.7, -1.3, -4.2, -6.0, -5.4, -1.5, 6.0, 12.6, 13.9, 12.3,
])
"""Threshold of hearing T_f of ISO 226:2023 Table 1 (dB re 20 µPa, free field, binaural)."""

_JESTEADT_SL_RANGE = (5.0, 80.0)


# -- level JND ------------------------------------------------------------------------------------------------
def jesteadt_jnd_db(sensation_level_db) -> np.ndarray | float:
    """Pure-tone level JND ΔL (dB) of Jesteadt, Wier & Green (1977) at a sensation level.

    ΔI/I = 0.463 (I/I₀)^(−0.072) with I/I₀ = 10^(SL/10) (their fitted equation, 200 Hz–8 kHz, 5–80 dB SL);
    ΔL = 10 lg(1 + ΔI/I).  Sensation levels outside the measured 5–80 dB are clipped to it (no extrapolation).

    Parameters
    ----------
    sensation_level_db : float or array_like
        Level above the threshold of hearing, SL (dB).

    Returns
    -------
    float or ndarray
        ΔL (dB): 1.54 dB at 5 dB SL, 0.93 dB at 40 dB SL, 0.50 dB at 80 dB SL.
    """
    sl = np.asarray(sensation_level_db, dtype=float)
    if not np.all(np.isfinite(sl)):
        raise InputError("sensation level must be finite (dB)")
    sl = np.clip(sl, *_JESTEADT_SL_RANGE)
    weber = 0.463 * 10.0 ** (-0.072 * sl / 10.0)
    out = 10.0 * np.log10(1.0 + weber)
    return float(out) if out.ndim == 0 else out


def level_jnd_db(level_db: float | None = None, *, model: str = "fixed", frequency_hz: float = 1000.0) -> float:
    """The just-noticeable level change (dB) under a model.

    Parameters
    ----------
    level_db : float, optional
        Sound pressure level of the sound (dB re 20 µPa); needed by ``model="jesteadt"``.
    model : {"fixed", "jesteadt"}
        ``"fixed"``: :data:`LEVEL_JND_DB` (1 dB, everyday listening).  ``"jesteadt"``: the level-dependent
        pure-tone JND of Jesteadt et al. (1977) at the sensation level ``level_db − T_f(frequency_hz)``.
    frequency_hz : float
        Frequency at which the threshold of hearing is taken for the sensation level (Hz); 1 kHz by default.

    Returns
    -------
    float
        ΔL (dB).
    """
    if model == "fixed":
        return LEVEL_JND_DB
    if model != "jesteadt":
        raise InputError(f"JND model must be 'fixed' or 'jesteadt', got {model!r}")
    if level_db is None or not math.isfinite(level_db):
        raise InputError("the Jesteadt JND needs a finite level_db (dB SPL)")
    sl = level_db - float(hearing_threshold_db(frequency_hz))
    if sl <= 0:
        raise InputError(f"a {level_db:.1f} dB tone at {frequency_hz:g} Hz is below the threshold of hearing")
    return float(jesteadt_jnd_db(sl))


# -- threshold of hearing -------------------------------------------------------------------------------------
def hearing_threshold_db(frequency_hz) -> np.ndarray | float:
    """Threshold of hearing T_f (dB re 20 µPa) of ISO 226:2023 Table 1.

    Exact at the 29 tabulated frequencies, linear in log-frequency between them.

    Parameters
    ----------
    frequency_hz : float or array_like
        Frequency (Hz), 20 Hz–12.5 kHz (the standard's range; outside it raises :class:`InputError`).

    Returns
    -------
    float or ndarray
        T_f (dB): 2.4 dB at 1 kHz, −5.4 dB at 4 kHz, 26.5 dB at 100 Hz.
    """
    f = np.asarray(frequency_hz, dtype=float)
    lo, hi = ISO226_FREQUENCIES_HZ[0], ISO226_FREQUENCIES_HZ[-1]
    if not np.all(np.isfinite(f)) or np.any(f < lo * (1 - 1e-9)) or np.any(f > hi * (1 + 1e-9)):
        raise InputError(f"ISO 226:2023 gives the threshold of hearing only for {lo:g} Hz to {hi:g} Hz")
    out = np.interp(np.log10(np.clip(f, lo, hi)), np.log10(ISO226_FREQUENCIES_HZ), ISO226_THRESHOLD_DB)
    return float(out) if out.ndim == 0 else out


# -- levels -----------------------------------------------------------------------------------------------------
def a_weighted_level_db(p, fs: float) -> float:
    """A-weighted sound pressure level L_A (dB re 20 µPa) of a pressure signal, IEC 61672-1:2013.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure (Pa).
    fs : float
        Sample rate (Hz).
    """
    from ..acoustics.levels import spl_db

    return float(spl_db(p, fs, "A"))


@dataclass(frozen=True)
class ThirdOctaveLevels:
    """Third-octave band levels of a signal.

    Attributes
    ----------
    mid_hz : ndarray
        Exact base-10 mid-band frequencies 1000·10^(k/10) (Hz), IEC 61260-1:2014 Eq. (1)–(3).
    level_db : ndarray
        Band levels (dB re 20 µPa); ``-inf`` for an empty band.
    """

    mid_hz: np.ndarray
    level_db: np.ndarray


def third_octave_levels(p, fs: float, f_min: float = 20.0, f_max: float = 12500.0) -> ThirdOctaveLevels:
    """Third-octave band levels by summing the power spectrum between the band edges f_m·10^(∓1/20).

    The periodogram (Hann window, density scaling, power-preserving) is integrated per band, so the bands of a
    steady sound add up to its overall level.  Bands above Nyquist are dropped.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure (Pa).
    fs : float
        Sample rate (Hz).
    f_min, f_max : float
        Lowest and highest mid-band frequencies kept (Hz).
    """
    from scipy.signal import periodogram

    x, fs = signal_1d(p, fs, "pressure signal")
    freqs, psd = periodogram(x, fs=fs, window="hann", scaling="density")
    df = freqs[1] - freqs[0]
    ks = np.arange(math.floor(10 * math.log10(f_min / 1000.0) + 0.5), math.floor(10 * math.log10(f_max / 1000.0)
                                                                                  + 0.5) + 1)
    mids = 1000.0 * 10.0 ** (ks / 10.0)
    mids = mids[mids * 10 ** 0.05 <= fs / 2]
    cum = np.concatenate([[0.0], np.cumsum(psd * df)])
    levels = []
    for fm in mids:
        lo, hi = fm * 10 ** -0.05, fm * 10 ** 0.05
        i0, i1 = np.searchsorted(freqs, [lo, hi])
        power = cum[i1] - cum[i0]
        levels.append(10 * math.log10(power / P_REF_AIR**2) if power > 0 else -math.inf)
    return ThirdOctaveLevels(mids, np.array(levels))


def audibility_in_quiet(p, fs: float) -> HearingVerdict:
    """Audibility in quiet: is any third-octave band above the threshold of hearing (ISO 226:2023 T_f).

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure at the listener (Pa).
    fs : float
        Sample rate (Hz).

    Returns
    -------
    HearingVerdict
        ``value`` is the level of the band that rises most above threshold, ``threshold`` its T_f (dB);
        ``margin_db`` their difference.
    """
    bands = third_octave_levels(p, fs, 20.0, 12500.0)
    # exact base-10 mid-bands 19.95 Hz and 12.59 kHz are the nominal 20 Hz and 12.5 kHz of ISO 266
    tf = hearing_threshold_db(np.clip(bands.mid_hz, ISO226_FREQUENCIES_HZ[0], ISO226_FREQUENCIES_HZ[-1]))
    excess = bands.level_db - tf
    k = int(np.argmax(excess))
    margin = float(excess[k])
    return HearingVerdict(
        quantity=f"band level above threshold of hearing (worst band {bands.mid_hz[k]:.0f} Hz)",
        value=float(bands.level_db[k]), threshold=float(tf[k]), unit="dB", margin_db=margin,
        noticeable=bool(margin >= 0),
        model="third-octave band level vs pure-tone threshold in quiet at the band mid-frequency",
        source="ISO 226:2023 Table 1 (T_f); IEC 61260-1:2014 band edges",
    )


# -- loudness ---------------------------------------------------------------------------------------------------
def loudness_level_phon(sone) -> float:
    """Loudness level L_N (phon) from loudness N (sone), ISO 532-1:2017 Formula (25).

    L_N = 40 + 33.22·lg N for N ≥ 1 sone; L_N = 40·(N + 0.0005)^0.35 below.
    """
    n = float(sone)
    if not (math.isfinite(n) and n >= 0):
        raise InputError(f"loudness must be finite and non-negative (sone), got {sone!r}")
    if n >= 1.0:
        return 40.0 + 33.22 * math.log10(n)
    return 40.0 * (n + 0.0005) ** 0.35


@dataclass(frozen=True)
class Loudness:
    """ISO 532-1 stationary loudness.

    Attributes
    ----------
    sone : float
        Total loudness N (sone).
    phon : float
        Loudness level L_N (phon), :func:`loudness_level_phon`.
    specific : ndarray, shape (240,)
        Specific loudness N' (sone/Bark) on ``bark``.
    bark : ndarray, shape (240,)
        Critical-band rate z, 0.1–24 Bark.
    field : str
        "free" or "diffuse".
    """

    sone: float
    phon: float
    specific: np.ndarray
    bark: np.ndarray
    field: str


def _check_field(field: str) -> str:
    if field not in ("free", "diffuse"):
        raise InputError(f"sound field must be 'free' or 'diffuse', got {field!r}")
    return field


def loudness(p, fs: float, field: str = "free") -> Loudness:
    """Stationary loudness (sone) per ISO 532-1:2017 clause 5 (Zwicker), by MoSQITo's ``loudness_zwst``.

    Signals sampled below 48 kHz (the standard's requirement, clause 4) are resampled to 48 kHz with a
    polyphase filter first.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure at the listener (Pa), at least 0.1 s long.
    fs : float
        Sample rate (Hz).
    field : {"free", "diffuse"}
        Sound field (ISO 532-1 clause 5.2).

    Returns
    -------
    Loudness
        A 1 kHz tone at 40 dB SPL gives 1 sone (the definition of the sone); at 60 dB 4.0 sone.
    """
    from mosqito.sq_metrics import loudness_zwst
    from scipy.signal import resample_poly

    x, fs = signal_1d(p, fs, "pressure signal")
    _check_field(field)
    if x.size < 0.1 * fs:
        raise InputError(f"loudness needs at least 0.1 s of signal, got {x.size / fs:.3g} s")
    if fs < 48_000.0:
        ratio = Fraction(48_000.0 / fs).limit_denominator(1000)
        x = resample_poly(x, ratio.numerator, ratio.denominator)
        fs = fs * ratio.numerator / ratio.denominator
    n, spec, bark = loudness_zwst(x, fs, field_type=field)
    n = float(n)
    return Loudness(n, loudness_level_phon(n), np.asarray(spec, dtype=float), np.asarray(bark), field)


def loudness_from_third_octaves(levels_db, field: str = "free") -> Loudness:
    """Stationary loudness from the 28 third-octave levels 25 Hz–12.5 kHz, ISO 532-1:2017 clause 5.

    Parameters
    ----------
    levels_db : array_like, shape (28,)
        Unweighted third-octave band levels (dB re 20 µPa), 25 Hz to 12.5 kHz.
    field : {"free", "diffuse"}
        Sound field.

    Returns
    -------
    Loudness
        ISO 532-1 Annex B.2 (test signal 1) gives 83.296 sone.
    """
    from mosqito.sq_metrics.loudness.loudness_zwst._calc_slopes import _calc_slopes
    from mosqito.sq_metrics.loudness.loudness_zwst._main_loudness import _main_loudness

    lv = np.asarray(levels_db, dtype=float)
    if lv.shape != (28,) or not np.all(np.isfinite(lv)):
        raise InputError(f"need 28 finite third-octave levels (25 Hz-12.5 kHz), got shape {lv.shape}")
    n, spec = _calc_slopes(_main_loudness(lv, _check_field(field)))
    n = float(n)
    return Loudness(n, loudness_level_phon(n), np.asarray(spec, dtype=float), np.linspace(0.1, 24, 240), field)


# -- tones in noise: ISO 1996-2 Annex J ------------------------------------------------------------------------
def critical_bandwidth_hz(frequency_hz) -> np.ndarray | float:
    """Critical bandwidth Δf_c = 25 + 75·(1 + 1.4 (f/1000)²)^0.69 (Hz), Zwicker & Terhardt (1980).

    The formula ISO 1996-2:2017 Annex J and ECMA-418-1 use; it matches Zwicker's tabulated critical bands
    (100 Hz below 500 Hz, 160 Hz at 1 kHz, 700 Hz at 4 kHz) within about 10 %.
    """
    f = np.asarray(frequency_hz, dtype=float)
    out = 25.0 + 75.0 * (1.0 + 1.4 * (f / 1000.0) ** 2) ** 0.69
    return float(out) if out.ndim == 0 else out


def masking_index_db(frequency_hz) -> np.ndarray | float:
    """Masking index a_v = −2 − lg(1 + (f/502)^2.5) (dB), ISO 1996-2:2017 Annex J.

    The level of a just-audible tone relative to the masking-noise level in its critical band.
    """
    f = np.asarray(frequency_hz, dtype=float)
    out = -2.0 - np.log10(1.0 + (f / 502.0) ** 2.5)
    return float(out) if out.ndim == 0 else out


def _critical_band_edges(f0: float) -> tuple[float, float]:
    """Band of width Δf_c centred on f0: arithmetically below 500 Hz, geometrically (f1·f2 = f0²) above."""
    dfc = critical_bandwidth_hz(f0)
    if f0 < 500.0:
        return f0 - dfc / 2, f0 + dfc / 2
    f1 = -dfc / 2 + math.sqrt(dfc**2 + 4 * f0**2) / 2
    return f1, f1 + dfc


@dataclass(frozen=True)
class ToneAudibility:
    """ISO 1996-2:2017 Annex J evaluation of one tone.

    Attributes
    ----------
    tone_hz : float
        Frequency of the tone (Hz): the spectral peak within the search window.
    tone_level_db : float
        L_pt, energy sum of the tone's lines (dB re 20 µPa).
    noise_level_db : float
        L_pn, masking-noise level in the critical band (dB re 20 µPa).
    critical_band_hz : tuple of float
        Edges f1, f2 of the critical band (Hz).
    masking_index_db : float
        a_v (dB).
    audibility_db : float
        ΔL_ta = L_pt − L_pn − a_v (dB); audible when > 0.
    adjustment_db : float
        K_t (dB): 0 below ΔL_ta = 4 dB, ΔL_ta − 4 up to 10 dB, 6 dB above.
    verdict : HearingVerdict
        The same as a verdict (value ΔL_ta, threshold 0 dB).
    """

    tone_hz: float
    tone_level_db: float
    noise_level_db: float
    critical_band_hz: tuple[float, float]
    masking_index_db: float
    audibility_db: float
    adjustment_db: float
    verdict: HearingVerdict


def tone_audibility(p, fs: float, tone_hz: float, *, search_hz: float | None = None,
                    resolution_hz: float = 2.0, background=None) -> ToneAudibility:
    """Audibility of a tone in the noise around it, ISO 1996-2:2017 Annex J.

    The power spectrum (Welch, Hann, density scaling, line spacing ≈ ``resolution_hz``) is searched for the
    peak within ``tone_hz ± search_hz``.  The tone level L_pt is the energy sum of the lines within ±2 lines of
    the peak (the Hann main lobe, J.3.2), less the noise energy expected under those lines.  The masking noise
    L_pn is the energetic mean of the other lines in the critical band centred on the tone, times the critical
    bandwidth (J.3.3).  With ``background`` given, the noise is taken from that signal instead (e.g. the healthy
    machine, or the room without the machine), the right choice when the tone sits on its own modulation
    sidebands.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure at the listener (Pa).
    fs : float
        Sample rate (Hz).
    tone_hz : float
        Expected tone frequency (Hz), e.g. a bearing defect frequency or one of its harmonics.
    search_hz : float, optional
        Half-width of the peak search (Hz); default 1 % of ``tone_hz`` or 2 lines, whichever is larger.
    resolution_hz : float
        Target line spacing (Hz); Annex J asks for lines narrower than 5 % of the critical band.
    background : array_like, optional
        A background-noise pressure signal at the same sample rate (Pa).

    Returns
    -------
    ToneAudibility
    """
    from scipy.signal import welch

    x, fs = signal_1d(p, fs, "pressure signal")
    if not (math.isfinite(tone_hz) and 20.0 <= tone_hz < fs / 2):
        raise InputError(f"tone frequency must lie between 20 Hz and Nyquist ({fs / 2:g} Hz), got {tone_hz!r}")
    nper = int(2 ** math.ceil(math.log2(fs / resolution_hz)))
    if nper > x.size:
        nper = int(2 ** math.floor(math.log2(x.size)))
    df = fs / nper
    f1, f2 = _critical_band_edges(tone_hz)
    if (f2 - f1) < 10 * df:
        raise InputError(f"signal too short: line spacing {df:.3g} Hz is too coarse for the {f2 - f1:.0f} Hz "
                         f"critical band at {tone_hz:g} Hz (need below {(f2 - f1) / 10:.3g} Hz); give a longer signal")
    freqs, psd = welch(x, fs=fs, window="hann", nperseg=nper, scaling="density")
    half = search_hz if search_hz is not None else max(0.01 * tone_hz, 2 * df)
    win = np.flatnonzero(np.abs(freqs - tone_hz) <= half)
    if win.size == 0:
        raise InputError(f"no spectral line within {half:g} Hz of {tone_hz:g} Hz")
    k = int(win[np.argmax(psd[win])])
    tone_lines = np.arange(max(k - 2, 0), min(k + 3, freqs.size))
    tone_power = float(np.sum(psd[tone_lines]) * df)
    band = np.flatnonzero((freqs >= f1) & (freqs <= f2))
    if background is None:
        noise_lines = np.setdiff1d(band, tone_lines)
        noise_psd = psd[noise_lines]
    else:
        b, _ = signal_1d(background, fs, "pressure signal")
        if b.size < nper:
            raise InputError("the background signal is shorter than one analysis segment")
        _, psd_b = welch(b, fs=fs, window="hann", nperseg=nper, scaling="density")
        noise_psd = psd_b[band]
    mean_psd = float(np.mean(noise_psd)) if noise_psd.size else 0.0
    noise_power = mean_psd * (f2 - f1)
    # the noise under the tone's lines is not tone: remove its expected energy
    tone_power = max(tone_power - mean_psd * df * tone_lines.size, 0.0)
    l_pt = 10 * math.log10(tone_power / P_REF_AIR**2) if tone_power > 0 else -math.inf
    l_pn = 10 * math.log10(noise_power / P_REF_AIR**2) if noise_power > 0 else -math.inf
    a_v = masking_index_db(freqs[k])
    if l_pn == -math.inf:
        dl_ta = math.inf if l_pt > -math.inf else -math.inf
    else:
        dl_ta = l_pt - l_pn - a_v
    k_t = 0.0 if dl_ta < 4 else (6.0 if dl_ta > 10 else dl_ta - 4.0)
    verdict = HearingVerdict(
        quantity=f"tone audibility at {freqs[k]:.1f} Hz (dL_ta)", value=float(dl_ta), threshold=0.0, unit="dB",
        margin_db=float(dl_ta), noticeable=bool(dl_ta > 0),
        model="tone level minus critical-band masking noise minus masking index; audible above 0 dB",
        source="ISO 1996-2:2017 Annex J (critical band after Zwicker & Terhardt 1980)",
        note="" if math.isfinite(dl_ta) else ("no tone found" if l_pt == -math.inf else "no masking noise"),
    )
    return ToneAudibility(float(freqs[k]), l_pt, l_pn, (f1, f2), a_v, float(dl_ta), k_t, verdict)


def tone_prominence(p, fs: float, tone_hz: float) -> HearingVerdict:
    """Tone-to-noise ratio of the tone nearest ``tone_hz`` and its prominence per ECMA-418-1 (ECMA-74 Annex D).

    Computed by MoSQITo's ``tnr_ecma_st`` (automatic tone search, 89.1 Hz–11.2 kHz).  A tone is *prominent*
    when ΔL_T ≥ 8 dB at f ≥ 1 kHz, or ΔL_T ≥ 8 + 8.33·lg(1000/f) dB below (ECMA-418-1, clause on TNR prominence
    criteria).  Prominence is stricter than audibility (:func:`tone_audibility`): a tone can be heard well below
    it.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure (Pa).
    fs : float
        Sample rate (Hz).
    tone_hz : float
        Expected tone frequency (Hz), 89.1 Hz–11.2 kHz.

    Returns
    -------
    HearingVerdict
        ``value`` ΔL_T (dB), ``threshold`` the prominence criterion at that frequency (dB); ``value`` is
        ``-inf`` when no tone is found within the critical band around ``tone_hz``.
    """
    from mosqito.sq_metrics import tnr_ecma_st

    x, fs = signal_1d(p, fs, "pressure signal")
    if not (math.isfinite(tone_hz) and 89.1 <= tone_hz <= 11200.0):
        raise InputError(f"ECMA-418-1 tone search covers 89.1 Hz to 11.2 kHz, got {tone_hz!r} Hz")
    _, tnr, _, freqs = tnr_ecma_st(x, fs, prominence=False)
    tnr = np.asarray(tnr, dtype=float).ravel()
    freqs = np.asarray(freqs, dtype=float).ravel()
    half = critical_bandwidth_hz(tone_hz) / 2
    near = np.flatnonzero(np.abs(freqs - tone_hz) <= half)
    if near.size:
        k = int(near[np.argmin(np.abs(freqs[near] - tone_hz))])
        value, f = float(tnr[k]), float(freqs[k])
    else:
        value, f = -math.inf, float(tone_hz)
    criterion = 8.0 if f >= 1000.0 else 8.0 + 8.33 * math.log10(1000.0 / f)
    return HearingVerdict(
        quantity=f"tone-to-noise ratio at {f:.1f} Hz", value=value, threshold=criterion, unit="dB",
        margin_db=value - criterion, noticeable=bool(value >= criterion),
        model="ECMA-418-1 TNR (MoSQITo tnr_ecma_st) vs the prominent-tone criterion",
        source="ECMA-418-1 (TNR and prominence criterion); MoSQITo 1.2 implementation",
        note="" if math.isfinite(value) else f"no tone found within the critical band around {tone_hz:.1f} Hz",
    )


# -- modulation -------------------------------------------------------------------------------------------------
def modulation_depth(p, fs: float, modulation_hz: float, band_hz: tuple[float, float] | None = None) -> float:
    """Sinusoidal amplitude-modulation depth m of a signal at a modulation rate.

    The Hilbert envelope e(t) of ``p`` (optionally band-passed to ``band_hz`` first, 4th-order Butterworth,
    zero phase) is analysed by an exact single-frequency DFT at ``modulation_hz`` over a whole number of
    modulation periods: m = 2·|E(f_m)| / mean(e).  For p = (1 + m cos 2π f_m t)·c(t) this returns m.

    Parameters
    ----------
    p : array_like, shape (n,)
        Signal (any unit).
    fs : float
        Sample rate (Hz).
    modulation_hz : float
        Modulation rate f_m (Hz), e.g. a bearing defect frequency.
    band_hz : (float, float), optional
        Carrier band to isolate before taking the envelope (Hz).

    Returns
    -------
    float
        m (dimensionless, 0 for no modulation, 1 for full modulation).
    """
    from scipy.signal import butter, hilbert, sosfiltfilt

    x, fs = signal_1d(p, fs, "pressure signal")
    if not (math.isfinite(modulation_hz) and 0 < modulation_hz < fs / 2):
        raise InputError(f"modulation rate must be between 0 and Nyquist, got {modulation_hz!r} Hz")
    if band_hz is not None:
        lo, hi = band_hz
        if not (0 < lo < hi < fs / 2):
            raise InputError(f"carrier band must satisfy 0 < low < high < Nyquist, got {band_hz!r}")
        x = sosfiltfilt(butter(4, [lo, hi], btype="band", fs=fs, output="sos"), x)
    env = np.abs(hilbert(x))
    periods = math.floor(env.size * modulation_hz / fs)
    if periods < 4:
        raise InputError(f"need at least 4 modulation periods of {modulation_hz:g} Hz, got {periods}")
    # trim 5 % at both ends (Hilbert edge effects), then keep whole periods
    trim = env.size // 20
    env = env[trim:env.size - trim]
    n = int(round(math.floor(env.size * modulation_hz / fs) * fs / modulation_hz))
    env = env[:n]
    t = np.arange(n) / fs
    mean = float(np.mean(env))
    if mean <= 0:
        raise InputError("the signal is silent: no envelope to analyse")
    amp = 2.0 * abs(np.mean(env * np.exp(-2j * np.pi * modulation_hz * t)))
    return float(amp / mean)


_MOD_THRESHOLD_DB = -25.0
_MOD_NOISE_CORNER_HZ = 64.0
_MOD_TONE_FLAT_HZ = 130.0


def modulation_threshold(modulation_hz: float, carrier: str = "noise") -> float:
    """Just-detectable sinusoidal AM depth m_thr at a modulation rate (dimensionless).

    ``carrier="noise"`` (broadband noise, Viemeister 1979): 20 lg m_thr = −25 + 10 lg(1 + (f_m/64 Hz)²) dB, a
    first-order low-pass temporal modulation transfer function (time constant 2.5 ms).  ``carrier="tone"``
    (sinusoidal carrier ≥ 2 kHz, Kohlrausch, Fassel & Dau 2000): −25 dB up to 130 Hz; above that the sidebands
    are resolved spectrally and the question becomes one of tone audibility (raises :class:`InputError`).

    Parameters
    ----------
    modulation_hz : float
        Modulation rate (Hz), > 0.
    carrier : {"noise", "tone"}
        Kind of carrier.

    Returns
    -------
    float
        m_thr: 0.056 (−25 dB) at low rates.
    """
    if not (math.isfinite(modulation_hz) and modulation_hz > 0):
        raise InputError(f"modulation rate must be positive, got {modulation_hz!r} Hz")
    if carrier == "noise":
        db = _MOD_THRESHOLD_DB + 10 * math.log10(1 + (modulation_hz / _MOD_NOISE_CORNER_HZ) ** 2)
    elif carrier == "tone":
        if modulation_hz > _MOD_TONE_FLAT_HZ:
            raise InputError(f"above {_MOD_TONE_FLAT_HZ:g} Hz the sidebands of a tonal carrier are resolved: "
                             "judge them with tone_audibility instead")
        db = _MOD_THRESHOLD_DB
    else:
        raise InputError(f"carrier must be 'noise' or 'tone', got {carrier!r}")
    return min(1.0, 10 ** (db / 20))


def modulation_audibility(p, fs: float, modulation_hz: float, *, carrier: str = "noise",
                          band_hz: tuple[float, float] | None = None) -> HearingVerdict:
    """Detectability of the amplitude modulation of a sound at ``modulation_hz``.

    Compares :func:`modulation_depth` with :func:`modulation_threshold`; margin 20·lg(m/m_thr) dB.

    Parameters
    ----------
    p : array_like, shape (n,)
        Sound pressure (Pa).
    fs : float
        Sample rate (Hz).
    modulation_hz : float
        Modulation rate (Hz), e.g. BPFO.
    carrier : {"noise", "tone"}
        Kind of carrier, see :func:`modulation_threshold`.
    band_hz : (float, float), optional
        Carrier band to isolate first (Hz).
    """
    m = modulation_depth(p, fs, modulation_hz, band_hz)
    thr = modulation_threshold(modulation_hz, carrier)
    margin = 20 * math.log10(m / thr) if m > 0 else -math.inf
    return HearingVerdict(
        quantity=f"amplitude-modulation depth at {modulation_hz:.1f} Hz", value=m, threshold=thr, unit="1",
        margin_db=margin, noticeable=bool(margin >= 0),
        model=f"Hilbert-envelope AM depth vs the {carrier}-carrier modulation detection threshold (50 % observer)",
        source=("Viemeister 1979, JASA 66:1364 (noise carrier); Kohlrausch, Fassel & Dau 2000, JASA 108:723 "
                "(tonal carrier)"),
        note="" if m > 0 else "no modulation found",
    )


# -- changes between two sounds ---------------------------------------------------------------------------------
def level_change_verdict(level_a_db: float, level_b_db: float, *, model: str = "fixed",
                         frequency_hz: float = 1000.0, quantity: str = "SPL change") -> HearingVerdict:
    """Noticeability of a level change from ``level_a_db`` to ``level_b_db``.

    Parameters
    ----------
    level_a_db, level_b_db : float
        The two levels (dB).
    model : {"fixed", "jesteadt"}
        JND model, see :func:`level_jnd_db` (the Jesteadt JND is taken at the lower level).
    frequency_hz : float
        Frequency for the Jesteadt sensation level (Hz).
    quantity : str
        Label of the quantity.

    Returns
    -------
    HearingVerdict
        ``value`` |ΔL|, ``threshold`` the JND, ``margin_db`` |ΔL| − JND.
    """
    for v in (level_a_db, level_b_db):
        if not math.isfinite(v):
            raise InputError(f"levels must be finite (dB), got {v!r}")
    jnd = level_jnd_db(min(level_a_db, level_b_db), model=model, frequency_hz=frequency_hz)
    delta = abs(level_b_db - level_a_db)
    src = ("Zwicker & Fastl, Psychoacoustics 3rd ed. 2007, sec. 7.1 (1 dB everyday JND)" if model == "fixed"
           else "Jesteadt, Wier & Green 1977, JASA 61:169 (dI/I = 0.463 (I/I0)^-0.072)")
    return HearingVerdict(
        quantity=quantity, value=delta, threshold=jnd, unit="dB", margin_db=margin_level_db(delta, jnd),
        noticeable=bool(delta >= jnd), model=f"|level difference| vs level JND ({model})", source=src,
    )


def loudness_change_verdict(sone_a: float, sone_b: float, *, jnd_db: float = LEVEL_JND_DB) -> HearingVerdict:
    """Noticeability of a loudness change from ``sone_a`` to ``sone_b``.

    The loudness-level difference |L_N(b) − L_N(a)| (phon, ISO 532-1 Formula (25)) is compared with the level
    JND: a change of 1 dB at 1 kHz is a change of 1 phon by the definition of the phon (ISO 532-1 clause 3).

    Parameters
    ----------
    sone_a, sone_b : float
        The two loudnesses (sone).
    jnd_db : float
        The just-noticeable loudness-level change (phon), default :data:`LEVEL_JND_DB`.
    """
    la, lb = loudness_level_phon(sone_a), loudness_level_phon(sone_b)
    delta = abs(lb - la)
    return HearingVerdict(
        quantity="loudness-level change", value=delta, threshold=jnd_db, unit="phon",
        margin_db=margin_level_db(delta, jnd_db), noticeable=bool(delta >= jnd_db),
        model="|loudness-level difference| (ISO 532-1 loudness) vs the level JND in phon",
        source="ISO 532-1:2017 (Zwicker loudness); Zwicker & Fastl 2007 sec. 7.1 (JND)",
    )

"""Hearing thresholds against the standards' tables and test signals, and against analytic signals."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from vibroacoustic.errors import InputError
from vibroacoustic.perception import hearing as h

P0 = 20e-6


def tone(level_db, f, fs, seconds=1.0):
    t = np.arange(int(round(fs * seconds))) / fs
    return math.sqrt(2) * P0 * 10 ** (level_db / 20) * np.sin(2 * np.pi * f * t)


# -- level JND -----------------------------------------------------------------------------------------------
def test_jesteadt_jnd_at_published_sensation_levels():
    # Jesteadt, Wier & Green (1977): dI/I = 0.463 (I/I0)^-0.072, i.e. dL = 10 lg(1 + dI/I): evaluated by hand
    # 1.542, 0.929, 0.503 dB at 5, 40, 80 dB SL (~1.5 dB near threshold to ~0.5 dB at 80 dB SL, as they
    # report); 0.005 dB is the rounding of those hand values.
    assert_allclose(h.jesteadt_jnd_db([5.0, 40.0, 80.0]), [1.542, 0.929, 0.503], atol=0.005)
    # below their lowest measured sensation level (5 dB SL) the fit is not extrapolated: clipped to 5 dB SL
    assert h.jesteadt_jnd_db(0.0) == pytest.approx(h.jesteadt_jnd_db(5.0))


def test_level_jnd_models():
    assert h.level_jnd_db() == 1.0
    # 62 dB SPL at 1 kHz is 59.6 dB SL (T_f = 2.4 dB): Jesteadt gives ~0.69 dB
    jnd = h.level_jnd_db(62.0, model="jesteadt", frequency_hz=1000.0)
    assert_allclose(jnd, 10 * math.log10(1 + 0.463 * 10 ** (-0.072 * 5.96)), rtol=1e-12)
    with pytest.raises(InputError):
        h.level_jnd_db(1.0, model="jesteadt")  # below threshold
    with pytest.raises(InputError):
        h.level_jnd_db(60.0, model="weber")


def test_paper_claims_against_the_jnd():
    # Table 2: healthy 62.09 dB vs 1 mm outer fault 62.17 dB -> 0.08 dB, below the JND;
    # vs 6.5 mm 64.97 dB -> 2.88 dB, above it (the paper's conclusions, Section 4).
    small = h.level_change_verdict(62.09, 62.17)
    big = h.level_change_verdict(62.09, 64.97)
    assert not small.noticeable and small.margin_db == pytest.approx(0.08 - 1.0)
    assert big.noticeable and big.margin_db == pytest.approx(2.88 - 1.0)
    assert h.level_change_verdict(62.09, 64.97, model="jesteadt").noticeable


# -- ISO 226:2023 threshold of hearing ------------------------------------------------------------------------
def test_threshold_of_hearing_matches_iso226_2023_table1():
    # ISO 226:2023 Table 1 values, exact at the tabulated frequencies (values printed to 0.1 dB)
    table = {20: 78.1, 50: 44.0, 100: 26.5, 250: 11.4, 500: 4.4, 1000: 2.4, 2000: -1.3, 3150: -6.0,
             4000: -5.4, 8000: 12.6, 12500: 12.3}
    assert_allclose(h.hearing_threshold_db(list(table)), list(table.values()), atol=1e-9)
    # between table points: linear in log f, so the geometric mean of 1 and 1.25 kHz lies halfway
    assert h.hearing_threshold_db(math.sqrt(1000 * 1250)) == pytest.approx((2.4 + 3.5) / 2)
    with pytest.raises(InputError):
        h.hearing_threshold_db(16000.0)


def test_audibility_in_quiet_of_a_tone():
    fs = 48_000.0
    v = h.audibility_in_quiet(tone(10.0, 1000.0, fs), fs)
    assert v.noticeable and v.margin_db == pytest.approx(10.0 - 2.4, abs=0.05)  # periodogram leakage < 0.05 dB
    v = h.audibility_in_quiet(tone(20.0, 100.0, fs), fs)  # T_f(100 Hz) = 26.5 dB
    assert not v.noticeable and v.margin_db == pytest.approx(20.0 - 26.5, abs=0.05)


def test_third_octaves_add_up_to_the_overall_level():
    fs = 48_000.0
    rng = np.random.default_rng(7)
    x = rng.normal(0, 0.02, int(fs))
    b = h.third_octave_levels(x, fs, 20, 20000)
    total = 10 * np.log10(np.sum(10 ** (b.level_db / 10)))
    # bands 17.8 Hz - 22.4 kHz of 24 kHz: the missing edges hold ~7 % of white noise (0.3 dB)
    expected = 10 * np.log10(np.mean(x**2) / P0**2) + 10 * np.log10((22387 - 17.8) / 24000)
    assert total == pytest.approx(expected, abs=0.05)


def test_a_weighted_level_of_a_100_hz_tone():
    fs = 48_000.0
    # IEC 61672-1 Table 3: A(100 Hz) = -19.1 dB
    assert h.a_weighted_level_db(tone(60.0, 100.0, fs), fs) == pytest.approx(60.0 - 19.1, abs=0.1)


# -- ISO 532-1 loudness -----------------------------------------------------------------------------------------
ISO532_TOL = dict(rtol=0.05, atol=0.1)  # ISO 532-1:2017 clause 5.1: +-5 % or +-0.1 sone


@pytest.mark.parametrize(
    ("f", "level", "sone"),
    [
        (1000.0, 40.0, 1.0),  # definition of the sone
        (250.0, 80.0, 14.655),  # ISO 532-1 Annex B.3 test signal 2
        (1000.0, 60.0, 4.019),  # test signal 3
        (4000.0, 40.0, 1.549),  # test signal 4
    ],
)
def test_loudness_of_iso532_test_tones(f, level, sone):
    fs = 48_000.0
    n = h.loudness(tone(level, f, fs), fs)
    assert abs(n.sone - sone) <= max(ISO532_TOL["rtol"] * sone, ISO532_TOL["atol"])


def test_loudness_resamples_below_48khz():
    # the simulator writes 50 kHz; CWRU-like 12 kHz is too low for 4 kHz content but fine for 1 kHz
    for fs in (50_000.0, 44_100.0):
        assert abs(h.loudness(tone(60.0, 1000.0, fs), fs).sone - 4.019) <= 0.05 * 4.019


def test_loudness_from_third_octaves_annex_b2():
    # ISO 532-1:2017 Annex B.2, test signal 1 (machinery noise spectrum): N = 83.296 sone, L_N = 103.802 phon
    levels = [-60, -60, 78, 79, 89, 72, 80, 89, 75, 87, 85, 79, 86, 80, 71, 70, 72, 71, 72, 74, 69, 65, 67, 77,
              68, 58, 45, 30]
    n = h.loudness_from_third_octaves(levels)
    assert abs(n.sone - 83.296) <= 0.05 * 83.296
    assert n.phon == pytest.approx(103.802, abs=0.25)  # 5 % in sone is 0.7 phon; MoSQITo rounds N to 0.1 sone


def test_loudness_level_formula_against_annex_b_pairs():
    # ISO 532-1 Annex B reference pairs (N, L_N): the standard's Formula (25) links them
    for n, ln in [(83.296, 103.802), (14.655, 78.733), (4.019, 60.069), (1.549, 46.317), (10.498, 73.920)]:
        assert h.loudness_level_phon(n) == pytest.approx(ln, abs=0.01)
    assert h.loudness_level_phon(1.0) == pytest.approx(40.0)


def test_loudness_change_of_one_phon_is_one_jnd():
    v = h.loudness_change_verdict(1.0, 2 ** 0.1)  # +1 phon above 40 phon is a factor 2^(1/10) in sone
    assert v.value == pytest.approx(1.0, abs=1e-3)


# -- tones in noise (ISO 1996-2 Annex J) -------------------------------------------------------------------
def test_critical_bandwidth_against_zwicker_table():
    # Zwicker (1961) critical bandwidths: 100 Hz at 100-500 Hz, 160 Hz at 1 kHz, 700 Hz at 4 kHz,
    # 2500 Hz at 10.5 kHz; Zwicker & Terhardt (1980) state their formula agrees within ~10 %.
    assert_allclose(h.critical_bandwidth_hz([100, 1000, 4000, 10500]), [100, 160, 700, 2500], rtol=0.10)


def test_masking_index_values():
    # ISO 1996-2 Annex J: a_v = -2 - lg(1 + (f/502)^2.5): -2.0 dB at low frequency, -2.82 dB at 1 kHz
    assert_allclose(h.masking_index_db([20.0, 1000.0, 4000.0]), [-2.0007, -2.820, -4.257], atol=2e-3)


def _noise_plus_tone(tone_db, f, fs, seconds, noise_density_db, seed):
    rng = np.random.default_rng(seed)
    s0 = P0**2 * 10 ** (noise_density_db / 10)  # Pa^2/Hz
    noise = rng.normal(0.0, math.sqrt(s0 * fs / 2), int(fs * seconds))
    return noise + tone(tone_db, f, fs, seconds)


def test_tone_audibility_in_white_noise():
    fs, f = 48_000.0, 1000.0
    # noise 20 dB/Hz; critical band 1000 Hz: 162.3 Hz -> L_pn = 20 + 10 lg 162.3 = 42.10 dB
    x = _noise_plus_tone(50.0, f, fs, 8.0, 20.0, seed=3)
    r = h.tone_audibility(x, fs, f)
    dfc = r.critical_band_hz[1] - r.critical_band_hz[0]
    assert dfc == pytest.approx(h.critical_bandwidth_hz(f))
    # Welch estimate with ~23 averages: noise level within 0.3 dB, tone level within 0.2 dB (tone 8 dB above)
    assert r.noise_level_db == pytest.approx(20.0 + 10 * math.log10(dfc), abs=0.3)
    assert r.tone_level_db == pytest.approx(50.0, abs=0.2)
    expected = r.tone_level_db - r.noise_level_db - h.masking_index_db(r.tone_hz)
    assert r.audibility_db == pytest.approx(expected, abs=1e-9)
    assert r.verdict.noticeable and r.adjustment_db == pytest.approx(min(6.0, r.audibility_db - 4.0))
    # the same tone 15 dB lower is masked: 35 - 42.1 + 2.8 = -4.3 dB
    quiet = h.tone_audibility(_noise_plus_tone(35.0, f, fs, 8.0, 20.0, seed=4), fs, f)
    assert not quiet.verdict.noticeable and quiet.adjustment_db == 0.0


def test_tone_audibility_with_a_separate_background():
    fs, f = 48_000.0, 500.0
    bg = _noise_plus_tone(-200.0, f, fs, 4.0, 10.0, seed=5)
    x = bg + tone(40.0, f, fs, 4.0)
    r = h.tone_audibility(x, fs, f, background=bg)
    assert r.noise_level_db == pytest.approx(10.0 + 10 * math.log10(h.critical_bandwidth_hz(f)), abs=0.3)


def test_tone_prominence_ecma_tnr():
    fs, f = 48_000.0, 1000.0
    x = _noise_plus_tone(50.0, f, fs, 2.0, 20.0, seed=8)
    v = h.tone_prominence(x, fs, f)
    # TNR = L_tone - L_noise(critical band) = 50 - (20 + 10 lg 162.3) = 7.90 dB; ECMA-418-1 criterion 8 dB at
    # 1 kHz.  0.5 dB: the spectrum estimate's scatter over 2 s of noise.
    assert v.value == pytest.approx(50.0 - 20.0 - 10 * math.log10(h.critical_bandwidth_hz(f)), abs=0.5)
    assert v.threshold == pytest.approx(8.0)
    assert h.tone_prominence(x, fs, 250.0).threshold == pytest.approx(8 + 8.33 * math.log10(4))


def test_tone_audibility_rejects_bad_input():
    fs = 48_000.0
    with pytest.raises(InputError):
        h.tone_audibility(np.zeros(100), fs, 1000.0)  # too short for the critical band
    with pytest.raises(InputError):
        h.tone_audibility(np.full(48000, np.nan), fs, 1000.0)
    with pytest.raises(InputError):
        h.tone_audibility(tone(40, 1000, fs), fs, 30000.0)


# -- modulation -------------------------------------------------------------------------------------------------
def test_modulation_depth_of_analytic_am():
    fs = 50_000.0
    t = np.arange(int(fs * 2)) / fs
    for m in (0.02, 0.1, 0.5):
        x = (1 + m * np.cos(2 * np.pi * 107.4 * t)) * np.sin(2 * np.pi * 3000 * t)
        assert h.modulation_depth(x, fs, 107.4) == pytest.approx(m, rel=0.01)  # exact DFT over whole periods


def test_modulation_threshold_values():
    # Viemeister (1979): -25 dB plateau, first-order low-pass with 64 Hz corner (3 dB up at the corner)
    assert 20 * math.log10(h.modulation_threshold(4.0)) == pytest.approx(-25.0, abs=0.05)
    assert 20 * math.log10(h.modulation_threshold(64.0)) == pytest.approx(-25.0 + 3.01, abs=0.01)
    assert 20 * math.log10(h.modulation_threshold(100.0, "tone")) == pytest.approx(-25.0)
    with pytest.raises(InputError):
        h.modulation_threshold(300.0, "tone")


def test_modulation_audibility_verdict():
    fs = 50_000.0
    rng = np.random.default_rng(11)
    t = np.arange(int(fs * 2)) / fs
    carrier = rng.normal(0, 0.1, t.size)
    strong = h.modulation_audibility((1 + 0.5 * np.cos(2 * np.pi * 20 * t)) * carrier, fs, 20.0)
    assert strong.noticeable
    # unmodulated noise has intrinsic envelope fluctuations; its depth estimate over 2 s stays well below -25 dB
    weak = h.modulation_audibility(carrier, fs, 20.0)
    assert not weak.noticeable


def test_no_tone_found_is_said_not_printed_as_minus_infinity():
    fs = 48_000
    x = 0.2 * np.sin(2 * np.pi * 1000.0 * np.arange(fs) / fs)  # one tone at 1 kHz, nothing near 4 kHz
    v = h.tone_prominence(x, fs, 4000.0)
    assert v.value == -math.inf and not v.noticeable
    assert "no tone found" in v.line() and "inf" not in v.line()
    d = v.as_dict()
    assert d["value"] is None and d["margin_db"] is None and d["note"].startswith("no tone found")


def test_a_zero_value_line_keeps_its_note():
    # a verdict whose value is exactly 0 (e.g. no modulation found) prints 0 against the threshold and says why
    v = h.HearingVerdict(quantity="AM depth", value=0.0, threshold=0.05, unit="1", margin_db=-math.inf,
                         noticeable=False, model="m", source="s", note="no modulation found")
    assert v.line() == "AM depth: 0 1 (no modulation found) vs threshold 0.05 1 -> not noticeable"

r"""Sound radiated by the inner ring (+ shaft), the outer ring and the pedestal as cylindrical sources.

Two models, both reporting the SPL of each source and the total at a :class:`~.microphones.Microphone`:

``mode="paper"`` — the paper's Section 2.2, exactly:

* Eq. (10), the "far-field" pressure of a cylindrical source of radius a at distance r and angle θ,
  P = A·U·sqrt(B² + C²)·exp{j(ωt − kr − atan(C/B))}, with
  A = ρ0 c cos θ / (1/4 + (2/(π k² a²))²),  B = 1/(π k r) + r/(π k a²),  C = k r/4 + 4/(π² k³ r a²);
* Eq. (11), U_j(t) = sqrt(ẋ_j² + ẏ_j²), the magnitude of the body's velocity, a time series;
* so the pressure whose RMS Eq. (12) takes is p_j(t) = A·U_j(t)·sqrt(B² + C²) (the complex exponential only
  carries the phase), p_RMS over the steady state (after ``Response.transient``);
* Eq. (13), L_p^j = 20 lg(p_RMS / p_ref) with p_ref = 20 µPa (the paper prints 2×10^5 Pa, a misprint);
* Eq. (14), SPL = 10 lg Σ_j 10^(L_p^j / 10), the sources added as incoherent.

The paper leaves two inputs unstated; both are parameters of :class:`RadiationSetup` with documented defaults
that are **choices**, not the paper's: the frequency at which k = ω/c is taken (default the shaft frequency,
where the unbalance response, the largest velocity, is) and the pedestal's radius (default 50 mm, see
:class:`RadiationSetup`).

What Eq. (10) is: it is the exact solution below with the *small-argument* (low-frequency) expansions
H1⁽²⁾(z) ≈ z/2 + 2j/(πz) and H1⁽²⁾'(z) ≈ 1/2 − 2j/(πz²) put in for both kr and ka: then
1/|H1'(ka)|² = 1/(1/4 + (2/(πk²a²))²) is A/(ρ0 c cos θ), and H1(kr)·conj(H1'(ka)) = (kr/4 − 4/(π²k³ra²)) +
j(1/(πkr) + r/(πka²)), i.e. B and, up to the sign of its second term, C.  It therefore holds for ka ≪ 1 and
kr ≲ 1 (the incompressible dipole near field, |p| ∝ 1/r), **not** for kr ≫ 1, where it grows ∝ r instead of
decaying ∝ r^(−1/2).  ``tests/test_acoustics_radiation.py`` checks both statements.

``mode="physical"`` — the exact 2-D solution for a rigid cylinder of radius a oscillating transversely with
velocity v(t) (a dipole-like source; Morse & Ingard, *Theoretical Acoustics*, 1968, Sec. 7.3; Junger & Feit,
*Sound, Structures, and Their Interaction*, 2nd ed. 1986, Ch. 4).  The normal surface velocity is
u_r(a, φ) = v·e_r; with the e^{jωt} convention the outgoing solution and Euler's equation jωρ0 u_r = −∂p/∂r give

    p(r, θ, ω) = H(ω) · V_n(ω),   H(ω) = −j ρ0 c · H1⁽²⁾(kr) / H1⁽²⁾'(ka),   k = ω / c,

where V_n = v·e is the signed velocity component towards the microphone (e = (sin θ, cos θ), θ from +y),
so the cos θ directivity is built in.  H is applied per frequency bin to the FFT of each body's v_x sin θ +
v_y cos θ over the steady state, so p(t) carries the impacts at their own frequencies; H(0) = 0.  The pure
propagation delay e^{−jk(r−a)} is removed (p(t) is given in retarded time t − (r − a)/c), which keeps the
circular FFT from wrapping the end of the record onto its start.  Far-field limit (kr ≫ 1):
|H| → ρ0 c sqrt(2/(π k r)) / |H1'(ka)|.  The three sources share one centre, so the total pressure is the
coherent sum p = Σ_j p_j(t) (scattering by the other bodies is neglected); Eq. (14)'s incoherent sum is
reported beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import positive
from ..errors import InputError
from .levels import pa_rms_to_db, spl_db
from .microphones import DEFAULT_MICROPHONE, Microphone

__all__ = [
    "RHO_AIR",
    "C_AIR",
    "SOURCES",
    "RadiationSetup",
    "PaperTerms",
    "SoundField",
    "paper_terms",
    "paper_pressure",
    "surface_velocity",
    "p_rms",
    "level_db",
    "total_level_db",
    "cylinder_transfer",
    "radiate",
    "paper_spl_db",
    "MODES",
]

RHO_AIR = 1.204
"""Density of air at 20 °C and 101.325 kPa (kg/m³)."""
C_AIR = 343.2
"""Speed of sound in dry air at 20 °C (m/s), 331.3·sqrt(1 + 20/273.15)."""
SOURCES = {"inner": "i", "outer": "o", "pedestal": "p"}
"""Source name → body letter of :class:`~vibroacoustic.model.response.Response` (DOFs x_<b>, y_<b>)."""
MODES = ("paper", "physical")


@dataclass(frozen=True)
class RadiationSetup:
    """Air properties and source radii of the cylindrical radiation model (SI units).

    Parameters
    ----------
    density : float
        ρ0, density of air (kg/m³); default 1.204 (20 °C, 101.325 kPa).
    speed_of_sound : float
        c (m/s); default 343.2 (20 °C).
    radius_inner : float
        Radius a of the inner ring + shaft source (m); default 15.547 mm, Table 1's "inner ring radius".
    radius_outer : float
        Radius of the outer ring source (m); default 23.493 mm, Table 1's "outer ring radius".
    radius_pedestal : float
        Radius of the pedestal source (m).  **A choice**: the paper gives none.  Default 50 mm, about the
        shaft-centre height of a plummer-block housing for a 52 mm-OD bearing such as the 6205; a steel
        (7850 kg/m³) cylinder of that radius with Table 1's pedestal mass 8.56 kg would be 139 mm long, a
        plausible housing length.
    k_frequency : float or "shaft"
        The frequency (Hz) at which the paper mode evaluates k = 2πf/c.  **A choice**: the paper does not say.
        Default ``"shaft"``: the shaft frequency of the response (50 Hz at 3000 rpm), the frequency of the
        unbalance response that dominates the velocities.  Unused by the physical mode (k = ω/c per bin).
    """

    density: float = RHO_AIR
    speed_of_sound: float = C_AIR
    radius_inner: float = 15.547e-3
    radius_outer: float = 23.493e-3
    radius_pedestal: float = 50.0e-3
    k_frequency: float | str = "shaft"

    def __post_init__(self) -> None:
        for n in ("density", "speed_of_sound", "radius_inner", "radius_outer", "radius_pedestal"):
            positive(n, getattr(self, n))
        if self.k_frequency != "shaft":
            positive("k_frequency (Hz)", self.k_frequency)

    def radius(self, source: str) -> float:
        """Radius of a source, by name ("inner", "outer", "pedestal") (m)."""
        try:
            return float(getattr(self, f"radius_{source}"))
        except AttributeError:
            raise InputError(f"unknown source {source!r}; choose from {', '.join(SOURCES)}") from None

    def k_frequency_hz(self, shaft_hz: float) -> float:
        """The frequency (Hz) at which the paper mode takes k: ``k_frequency`` or the shaft frequency."""
        return positive("shaft frequency (Hz)", shaft_hz) if self.k_frequency == "shaft" else float(
            self.k_frequency)

    def as_dict(self) -> dict:
        """JSON-serialisable view (SI units)."""
        return {"density_kg_m3": self.density, "speed_of_sound_m_s": self.speed_of_sound,
                "radius_inner_m": self.radius_inner, "radius_outer_m": self.radius_outer,
                "radius_pedestal_m": self.radius_pedestal, "k_frequency": self.k_frequency}


def _check_far_field(r: float, a: float, source: str = "source") -> None:
    if not r > a:
        raise InputError(
            f"microphone at r = {r:g} m is inside the {source} radius a = {a:g} m; the cylindrical-source "
            "model is valid outside the source (far field) only"
        )


@dataclass(frozen=True)
class PaperTerms:
    """The A, B, C terms of Eq. (10) and what they make.

    Attributes
    ----------
    A : float
        ρ0 c cos θ / (1/4 + (2/(π k² a²))²) (Pa·s/m, i.e. kg/(m²·s)).
    B, C : float
        Dimensionless terms of Eq. (10).
    gain : float
        A·sqrt(B² + C²), the pressure per unit surface velocity (Pa per m/s).
    phase : float
        atan(C/B) (rad), the phase lag of Eq. (10) besides kr.
    """

    A: float
    B: float
    C: float

    @property
    def gain(self) -> float:
        """A·sqrt(B² + C²) (Pa per m/s)."""
        return self.A * math.hypot(self.B, self.C)

    @property
    def phase(self) -> float:
        """atan(C/B) (rad)."""
        return math.atan2(self.C, self.B)


def paper_terms(k: float, a: float, r: float, theta: float = 0.0, density: float = RHO_AIR,
                speed_of_sound: float = C_AIR) -> PaperTerms:
    """A, B and C of the paper's Eq. (10), as printed.

    Parameters
    ----------
    k : float
        Wavenumber ω/c (rad/m).
    a : float
        Source radius (m).
    r : float
        Distance from the source axis (m), > a (the model is far-field only).
    theta : float
        Angle θ between the microphone direction and the vibration direction (rad).
    density, speed_of_sound : float
        ρ0 (kg/m³) and c (m/s).

    Returns
    -------
    PaperTerms
    """
    k = positive("wavenumber k (rad/m)", k)
    a = positive("source radius a (m)", a)
    r = positive("microphone distance r (m)", r)
    _check_far_field(r, a)
    rho_c = positive("density", density) * positive("speed of sound", speed_of_sound)
    cos_t = math.cos(theta)
    if abs(cos_t) < 1e-9:
        raise InputError(f"the paper's model radiates nothing at theta = {math.degrees(theta):g} deg (A is "
                         "proportional to cos theta, Eq. 10): choose another microphone angle")
    A = rho_c / (0.25 + (2.0 / (math.pi * k**2 * a**2)) ** 2) * cos_t
    B = 1.0 / (math.pi * k * r) + r / (math.pi * k * a**2)
    C = k * r / 4.0 + 4.0 / (math.pi**2 * k**3 * r * a**2)
    return PaperTerms(A, B, C)


def paper_pressure(U, k: float, a: float, r: float, theta: float = 0.0, density: float = RHO_AIR,
                   speed_of_sound: float = C_AIR) -> np.ndarray:
    """The pressure of Eq. (10) whose RMS Eq. (12) takes: p(t) = A·U(t)·sqrt(B² + C²) (Pa).

    Parameters
    ----------
    U : array_like
        Surface velocity magnitude U_j(t) of Eq. (11) (m/s).
    k, a, r, theta, density, speed_of_sound
        As in :func:`paper_terms`.

    Returns
    -------
    ndarray
        Pressure (Pa), same shape as ``U``; the magnitude of Eq. (10) (its exponential is a phase only).
    """
    return np.asarray(U, dtype=float) * paper_terms(k, a, r, theta, density, speed_of_sound).gain


def surface_velocity(response, source: str) -> np.ndarray:
    """U_j(t) = sqrt(ẋ_j² + ẏ_j²) of one source over the whole response (m/s), Eq. (11)."""
    if source not in SOURCES:
        raise InputError(f"unknown source {source!r}; choose from {', '.join(SOURCES)}")
    return response.total_velocity(SOURCES[source])


def p_rms(p) -> float:
    """p_RMS = sqrt((1/T) ∫ p² dt) of a uniformly sampled pressure (Pa), Eq. (12)."""
    x = np.asarray(p, dtype=float)
    if x.size == 0:
        raise InputError("p_RMS of an empty signal")
    return float(np.sqrt(np.mean(x * x)))


def level_db(p_rms_pa: float) -> float:
    """L_p = 20 lg(p_RMS / p_ref), p_ref = 20 µPa (dB), Eq. (13) with the misprinted 2×10^5 Pa corrected."""
    return float(pa_rms_to_db(p_rms_pa))


def total_level_db(levels) -> float:
    """SPL = 10 lg Σ 10^(L_p^i/10) (dB), Eq. (14): the incoherent sum of the sources' levels."""
    L = np.asarray(list(levels.values()) if isinstance(levels, dict) else levels, dtype=float)
    if L.size == 0:
        raise InputError("Eq. (14) needs at least one source level")
    with np.errstate(divide="ignore"):
        return float(10.0 * np.log10(np.sum(10.0 ** (L / 10.0))))


def cylinder_transfer(frequency_hz, a: float, r: float, density: float = RHO_AIR,
                      speed_of_sound: float = C_AIR, delay: bool = False) -> np.ndarray:
    """Exact 2-D transfer function p/V_n of a transversely oscillating rigid cylinder (Pa per m/s).

    H(f) = −j ρ0 c H1⁽²⁾(kr) / H1⁽²⁾'(ka), k = 2πf/c, for the e^{j2πft} convention of ``numpy.fft``; V_n is
    the velocity component towards the microphone (cos θ directivity included).  See the module docstring
    for the derivation and references.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies (Hz), ≥ 0; H(0) = 0.
    a : float
        Cylinder radius (m).
    r : float
        Distance from the axis (m), > a.
    density, speed_of_sound : float
        ρ0 (kg/m³), c (m/s).
    delay : bool
        Keep the propagation delay e^{−jk(r−a)} (default False: remove it, i.e. retarded time).

    Returns
    -------
    ndarray of complex
        H (Pa·s/m), same shape as ``frequency_hz``.
    """
    from scipy.special import h2vp, hankel2

    a = positive("source radius a (m)", a)
    r = positive("microphone distance r (m)", r)
    _check_far_field(r, a)
    rho = positive("density", density)
    c = positive("speed of sound", speed_of_sound)
    f = np.asarray(frequency_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise InputError("transfer-function frequencies must be finite and non-negative (Hz)")
    H = np.zeros(f.shape, dtype=complex)
    pos = f > 0
    k = 2.0 * np.pi * f[pos] / c
    Hp = -1j * rho * c * hankel2(1, k * r) / h2vp(1, k * a)
    if not delay:
        Hp = Hp * np.exp(1j * k * (r - a))
    H[pos] = Hp
    return H


@dataclass(frozen=True)
class SoundField:
    """Pressure and levels at one microphone.

    Attributes
    ----------
    mode : {"paper", "physical"}
        The radiation model.
    microphone : Microphone
        Where.
    sample_rate : float
        Sample rate of the pressure signals (Hz), that of the response.
    time : ndarray, shape (n,)
        Sample times of the steady state (s, from the start of the run).
    pressure : dict of str to ndarray
        Per source ("inner", "outer", "pedestal"): in paper mode A·U_j(t)·sqrt(B² + C²) (Pa, ≥ 0, Eq. 10's
        magnitude); in physical mode the signed p_j(t) (Pa).
    waveform : ndarray, shape (n,)
        The signed total pressure at the microphone, for listening (Pa): physical mode Σ p_j(t); paper mode the
        real part of Eq. (10) summed over the sources, Σ A·U_j(t)·sqrt(B²+C²)·cos(ωt − kr − atan(C/B)) with
        ω = 2π·``k_frequency_hz``.  In paper mode its level is *not* the paper's SPL (which is
        :attr:`total_spl_db`).
    source_spl_db : dict of str to float
        L_p^j of each source, Eqs. (12)–(13) (dB re 20 µPa).
    total_spl_db : float
        The total: paper mode Eq. (14); physical mode the level of the coherent sum :attr:`waveform` (dB).
    eq14_spl_db : float
        Eq. (14)'s incoherent sum of the source levels, in both modes (dB).
    k_frequency_hz : float
        The frequency of the paper mode's k (Hz); NaN in physical mode.
    setup : RadiationSetup
        Air and radii used.
    """

    mode: str
    microphone: Microphone
    sample_rate: float
    time: np.ndarray
    pressure: dict
    waveform: np.ndarray
    source_spl_db: dict
    total_spl_db: float
    eq14_spl_db: float
    k_frequency_hz: float
    setup: RadiationSetup = field(default_factory=RadiationSetup)

    def levels(self) -> dict[str, float]:
        """Source levels and the total, ``{"inner": …, "outer": …, "pedestal": …, "total": …}`` (dB)."""
        return {**self.source_spl_db, "total": self.total_spl_db}

    def waveform_spl_db(self, weighting: str = "Z") -> float:
        """Level of :attr:`waveform` (dB re 20 µPa), Z- or A-weighted."""
        return spl_db(self.waveform, self.sample_rate, weighting)

    def summary(self) -> dict:
        """JSON-serialisable summary: mode, microphone, levels (dB), k frequency, setup."""
        return {
            "mode": self.mode,
            "microphone": {"distance_m": self.microphone.distance,
                           "angle_deg": math.degrees(self.microphone.angle)},
            "source_spl_db": dict(self.source_spl_db),
            "total_spl_db": self.total_spl_db,
            "eq14_spl_db": self.eq14_spl_db,
            "k_frequency_hz": None if math.isnan(self.k_frequency_hz) else self.k_frequency_hz,
            "setup": self.setup.as_dict(),
        }


def _steady_velocities(response):
    steady = response.steady()
    if steady.time.size < 2:
        raise InputError("the response has fewer than 2 samples after its transient")
    if not np.all(np.isfinite(steady.velocity)):
        raise InputError("the response's velocities contain NaN or infinite values")
    return steady


def radiate(response, microphone: Microphone | None = None, mode: str = "paper",
            setup: RadiationSetup | None = None) -> SoundField:
    """Pressure and SPL at a microphone from a simulated response (steady state only).

    Parameters
    ----------
    response : Response
        Velocities of the six DOFs (m/s); only the samples after ``response.transient`` are used.
    microphone : Microphone, optional
        Default :data:`~.microphones.DEFAULT_MICROPHONE` (1 m, on the +y axis).
    mode : {"paper", "physical"}
        ``"paper"``: Eqs. (10)–(14) exactly, U_j(t) = |v_j(t)|, k at ``setup.k_frequency``, θ of Eq. (10) the
        microphone angle from the y axis.  ``"physical"``: the exact cylinder transfer function applied per
        frequency to each body's v·e.  See the module docstring.
    setup : RadiationSetup, optional
        Air and radii (defaults documented in :class:`RadiationSetup`).

    Returns
    -------
    SoundField
    """
    mic = DEFAULT_MICROPHONE if microphone is None else microphone
    if not isinstance(mic, Microphone):
        raise InputError(f"microphone must be a Microphone, got {mic!r}")
    setup = RadiationSetup() if setup is None else setup
    if mode not in MODES:
        raise InputError(f"radiation mode must be one of {', '.join(MODES)}, got {mode!r}")
    r = mic.distance
    for src in SOURCES:
        _check_far_field(r, setup.radius(src), f"{src} source")
    steady = _steady_velocities(response)
    fs = float(steady.sample_rate)
    t = steady.time
    rho, c = setup.density, setup.speed_of_sound
    pressure: dict[str, np.ndarray] = {}
    if mode == "paper":
        f_k = setup.k_frequency_hz(steady.shaft_speed)
        k = 2.0 * math.pi * f_k / c
        carrier_w = 2.0 * math.pi * f_k
        wave = np.zeros_like(t)
        for src, body in SOURCES.items():
            terms = paper_terms(k, setup.radius(src), r, mic.angle, rho, c)
            p = steady.total_velocity(body) * terms.gain
            pressure[src] = p
            wave += p * np.cos(carrier_w * t - k * r - terms.phase)
        levels = {src: level_db(p_rms(p)) for src, p in pressure.items()}
        total = total_level_db(levels)
    else:
        f_k = float("nan")
        ex, ey = mic.direction
        n = t.size
        freqs = np.fft.rfftfreq(n, d=1.0 / fs)
        wave = np.zeros_like(t)
        for src, body in SOURCES.items():
            vn = steady.vel(f"x_{body}") * ex + steady.vel(f"y_{body}") * ey
            H = cylinder_transfer(freqs, setup.radius(src), r, rho, c)
            p = np.fft.irfft(np.fft.rfft(vn) * H, n=n)
            pressure[src] = p
            wave += p
        levels = {src: level_db(p_rms(p)) for src, p in pressure.items()}
        total = level_db(p_rms(wave))
    return SoundField(mode, mic, fs, t, pressure, wave, levels, total, total_level_db(levels), f_k, setup)


def paper_spl_db(response, microphone: Microphone | None = None, setup: RadiationSetup | None = None) -> float:
    """Total SPL of the paper's model, Eq. (14), at a microphone (default 1 m on the y axis) (dB re 20 µPa).

    What is computed: for each source j ∈ {inner ring + shaft (a = 15.547 mm), outer ring (23.493 mm),
    pedestal (50 mm, a choice)}, p_j(t) = A·U_j(t)·sqrt(B² + C²) with U_j(t) = |v_j(t)| of Eq. (11) over the
    steady state, A, B, C of Eq. (10) at k = 2π f_shaft / c (a choice), θ = 0, ρ0 = 1.204 kg/m³,
    c = 343.2 m/s; L_p^j from its RMS (Eqs. 12–13, p_ref = 20 µPa); their Eq. (14) sum.
    """
    return radiate(response, microphone, mode="paper", setup=setup).total_spl_db

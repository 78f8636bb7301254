"""One recording: simulate, add measurement noise, radiate and render the sound, write the MCAP file atomically.

This is what a worker runs; it depends only on the recording's row of the plan and the dataset settings, never on
the worker, the host, the clock or the order of completion, so the file is byte-identical wherever it is made.
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import InputError, ValidityWarning
from .spec import PARAMETERS, format_value, scenario_of

__all__ = ["synthesize", "write_one", "write_many", "metadata_of", "rngs_of", "PARTIAL_SUFFIX"]

PARTIAL_SUFFIX = ".partial"
"""Suffix of a recording being written (``.<id>.mcap.<pid>.partial``); renamed to ``<id>.mcap`` when complete,
removed on resume."""
HEADROOM_DB = 1.0
"""Peak of the int16 audio below digital full scale (dB)."""


def rngs_of(row: dict, dataset_seed: int) -> tuple[np.random.Generator, np.random.Generator, list]:
    """Independent generators for the slip, the measurement noise and each microphone's background sound.

    Seeded by ``SeedSequence([dataset_seed, int(recording_id, 16)])`` and :meth:`~numpy.random.SeedSequence.spawn`,
    so a recording's draws depend on its parameters (through its id) and the dataset seed only.
    """
    ss = np.random.SeedSequence([dataset_seed, int(row["recording_id"], 16)])
    slip, vib, audio = ss.spawn(3)
    mics = [np.random.default_rng(s) for s in audio.spawn(len(row["microphones"]))]
    return np.random.default_rng(slip), np.random.default_rng(vib), mics


def metadata_of(row: dict, extra: dict | None = None) -> dict:
    """The ``scenario`` metadata strings of a recording: every parameter and label, plus ``extra``."""
    from ..io.mcap_contract import CONTRACT
    from ..model.revision import OUTPUT_REVISION

    meta = {k: format_value(row[k]) for k in PARAMETERS}
    for k in ("recording_id", "group_id", "split", "sweep"):
        meta[k] = str(row[k])
    meta["dataset"] = str(row.get("dataset", ""))
    meta["contract"] = CONTRACT
    meta["simulator_revision"] = str(OUTPUT_REVISION)  # which simulator made the numbers (model/revision.py)
    for k, v in (extra or {}).items():
        meta[k] = format_value(v)
    return meta


def synthesize(row: dict, dataset_seed: int, block_s: float = 0.1, summary_s: float = 0.1, *, simulate_fn=None):
    """Make the content of one recording (arrays and metadata) from its plan row.

    Steps: the scenario (:func:`~.spec.scenario_of`) is simulated over transient + duration; the recording keeps
    the ``duration_s × output_rate_hz`` samples after the transient; white Gaussian measurement noise is added to
    each acceleration channel (RMS = channel RMS / 10^(snr_db/20), or ``noise_rms_m_s2``); the sound at each
    microphone is :func:`~vibroacoustic.acoustics.radiation.radiate`'s waveform over the same samples, resampled
    to ``audio_rate_hz`` (:func:`~vibroacoustic.acoustics.render.resample_pressure`) plus background noise
    (:func:`~vibroacoustic.acoustics.render.background_noise`) at ``background_dba``; its calibration puts the
    peak :data:`HEADROOM_DB` below full scale.

    Returns
    -------
    vibroacoustic.io.mcap_contract.RecordingContent
    """
    from ..acoustics.microphones import Microphone
    from ..acoustics.radiation import radiate
    from ..acoustics.render import background_noise, full_scale_for, resample_pressure
    from ..io.mcap_contract import MicrophoneTrack, RecordingContent
    from ..model import simulate

    sim = simulate if simulate_fn is None else simulate_fn
    scenario = scenario_of(row)
    slip_rng, vib_rng, mic_rngs = rngs_of(row, dataset_seed)
    response = sim(scenario, rng=slip_rng, progress=False)
    fs = float(row["output_rate_hz"])
    n = int(round(row["duration_s"] * fs))
    recorded = _recorded(response, n)
    if recorded.time.size < n:
        raise InputError(f"recording {row['recording_id']}: the simulation returned {recorded.time.size} of {n} "
                         "samples")
    acc = np.array(recorded.acceleration, dtype=float)
    if math.isfinite(row["snr_db"]):
        sigma = np.sqrt(np.mean(acc * acc, axis=0)) / 10.0 ** (row["snr_db"] / 20.0)
        acc += vib_rng.standard_normal(acc.shape) * sigma
    elif row["noise_rms_m_s2"] > 0:
        acc += vib_rng.standard_normal(acc.shape) * row["noise_rms_m_s2"]
    tracks, extra = [], {"n_vibration_samples": n}
    fa = int(row["audio_rate_hz"])
    for m_i, ((dist, ang), rng) in enumerate(zip(row["microphones"], mic_rngs)):
        mic = Microphone.from_deg(dist, ang)
        with warnings.catch_warnings():  # the model's validity notes travel in the file's metadata instead
            warnings.simplefilter("ignore", ValidityWarning)
            fld = radiate(recorded, mic, mode=row["radiation_mode"], setup=None)
        p = resample_pressure(np.asarray(fld.waveform), fs, fa, check_content=False)
        if math.isfinite(row["background_dba"]):
            p = p + background_noise(p.size, fa, row["background_dba"], row["background_spectrum"], rng)
        scale = full_scale_for(p, headroom_db=HEADROOM_DB)
        name = f"mic{m_i}"
        tracks.append(MicrophoneTrack(name, p, fa, scale, dist, ang, row["radiation_mode"]))
        extra[f"{name}_pa_per_full_scale"] = float(scale)
        extra[f"{name}_n_samples"] = int(p.size)
        if fld.notes:
            extra[f"{name}_validity_notes"] = " | ".join(fld.notes)
    meta = metadata_of(row, extra)
    return RecordingContent(float(recorded.time[0]), fs, acc, tracks, meta, block_s, summary_s)


def _recorded(response, n: int):
    """The ``n`` samples after the transient as a Response (transient 0): exactly what the file holds.

    The sound is radiated from these samples, so the audio spans the same interval as the vibration (the
    physical radiation model works over the record's FFT; ``n`` = duration × rate is also an FFT-friendly size
    where the simulator's ``n + 1`` samples often are not).
    """
    from dataclasses import replace

    i0 = int(np.argmax(response.steady_mask))
    sl = slice(i0, i0 + n)
    return replace(response, time=response.time[sl], displacement=response.displacement[sl],
                   velocity=response.velocity[sl], acceleration=response.acceleration[sl], transient=0.0)


def write_one(row: dict, dataset_seed: int, folder, block_s: float = 0.1, summary_s: float = 0.1) -> dict:
    """Synthesize one recording and write ``folder/<id>.mcap`` atomically (temporary name, then rename).

    No fsync: a file cut short by a crash of the machine fails its CRCs or its sha256 and is made again by the
    next run (:func:`~.generate.generate` checks every file it keeps).

    Returns
    -------
    dict
        ``recording_id``, ``sha256``, ``size_bytes``, ``n_messages`` and the per-microphone calibration.
    """
    from ..io.mcap_contract import sha256_file, write_recording

    folder = Path(folder)
    rid = row["recording_id"]
    content = synthesize(row, dataset_seed, block_s, summary_s)
    final = folder / f"{rid}.mcap"
    tmp = folder / f".{rid}.mcap.{os.getpid()}{PARTIAL_SUFFIX}"  # per process: an orphaned writer never clashes
    try:
        with open(tmp, "wb") as f:
            counts = write_recording(f, content)
        os.chmod(tmp, 0o644)
        os.replace(tmp, final)
    except OSError as exc:
        raise InputError(f"cannot write {final}: {exc.strerror or exc}") from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return {"recording_id": rid, "sha256": sha256_file(final), "size_bytes": final.stat().st_size,
            "n_messages": int(sum(counts.values())),
            **{k: float(v) for k, v in content.metadata.items() if k.endswith("_pa_per_full_scale")}}


def write_many(rows: list, dataset_seed: int, folder, block_s: float = 0.1, summary_s: float = 0.1) -> list:
    """:func:`write_one` for each row in turn (one Dask task of several recordings); their results in order."""
    return [write_one(row, dataset_seed, folder, block_s, summary_s) for row in rows]

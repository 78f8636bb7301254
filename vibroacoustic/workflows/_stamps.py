"""Per-stage stamps of a pipeline run: SHA-256 digests of a stage's parameters, input files and output files.

A stage whose stamp ``<out>/.stamps/<k>-<name>.json`` still matches is skipped by
:func:`~vibroacoustic.workflows.pipeline.run_pipeline`.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

# ``stage`` and ``spec`` below are a pipeline.Stage and a pipeline.StageSpec (not imported: no import circle)

STAMP_DIR = ".stamps"
"""Folder (inside the output folder) of the per-stage stamps."""


def _hash_path(p: Path, h) -> None:
    """Feed a file's bytes, or a folder's files (names and bytes, sorted), into hash ``h``; "missing" otherwise."""
    if p.is_file():
        h.update(b"file\0")
        with open(p, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
    elif p.is_dir():
        h.update(b"dir\0")
        for q in sorted(x for x in p.rglob("*") if x.is_file()):
            h.update(str(q.relative_to(p)).encode() + b"\0")
            _hash_path(q, h)
    else:
        h.update(b"missing\0")


def _digest(paths) -> str:
    h = hashlib.sha256()
    for p in paths:
        h.update(str(p).encode() + b"\0")
        _hash_path(Path(p), h)
    return h.hexdigest()


def _input_paths(spec, params: dict) -> list[str]:
    out = []
    for name in spec.inputs:
        v = params.get(name)
        out.extend(v if isinstance(v, list) else [] if v is None else [v])
    return [str(x) for x in out]


def _stage_key(stage, params: dict, spec) -> str:
    from .._version import __version__
    from ..model.revision import OUTPUT_REVISION

    # the simulator's output revision too: a stage whose numbers a newer simulator would change is not up to date
    text = json.dumps({"run": stage.run, "params": params, "version": __version__,
                       "simulator_revision": OUTPUT_REVISION}, sort_keys=True, default=str)
    return hashlib.sha256((text + _digest(_input_paths(spec, params))).encode()).hexdigest()


def _stamp_path(folder: Path, k: int, stage) -> Path:
    return folder / STAMP_DIR / f"{k}-{stage.run}.json"


def _up_to_date(stamp: Path, key: str) -> bool:
    try:
        data = json.loads(stamp.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    outs = data.get("outputs", [])
    return data.get("key") == key and bool(outs) and all(Path(o).exists() for o in outs) \
        and data.get("outputs_sha256") == _digest(outs)


def _stamp_outputs(stamp: Path) -> list[str]:
    try:
        return [str(o) for o in json.loads(stamp.read_text(encoding="utf-8")).get("outputs", [])]
    except (OSError, ValueError):
        return []

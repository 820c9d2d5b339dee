"""What made an atlas table: the settings stored with it (Parquet/NPZ metadata, ``manifest.json``).

Every table file carries one JSON document, :func:`run_metadata`: the
fingerprint (what resuming checks), the package and format versions, the arm
(name, joints, limits, gravity, URDF digest), the atlas and tracer options, and
the caller's own settings (``provenance``: the command line records its robot,
grid and limit arguments). It is stored

* in ``atlas.parquet`` as the schema's key-value metadata under :data:`METADATA_KEY`,
* in ``atlas.npz`` as the 0-d string array ``metadata``,
* for ``atlas.csv`` (kept a plain table that pandas and NumPy read as before) in its
  sidecar ``manifest.json``, which also lists the SHA-256 of every table of the run.

:func:`read_metadata` reads it back from any of the three (checking, for the
CSV, that the manifest lists this very file).
"""


from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import platform
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import InvalidInputError
from ..io import to_jsonable
from ..robots.base import Arm
from .._version import __version__
from .layout import MANIFEST_NAME, METADATA_KEY, file_digest  # noqa: F401 - file_digest: the manifest record
from .results import FORMAT_VERSION, AtlasOptions

#: Key of the metadata in the Parquet schema (and the name of the NPZ entry is ``metadata``).


def _values(value: Any) -> Any:
    """JSON-ready limits: arrays as lists, infinite entries as the strings "inf" / "-inf" (strict JSON has none)."""
    if value is None:
        return None
    array = np.asarray(value, dtype=float)
    listed = [float(x) if math.isfinite(x) else ("inf" if x > 0 else "-inf" if x < 0 else "nan")
              for x in array.ravel()]
    return listed if array.ndim else listed[0]


def robot_metadata(arm: Arm) -> dict[str, Any]:
    """The arm as the results depend on it: joints, task, limits, gravity, and its model's digest."""
    limits = arm.limits
    out: dict[str, Any] = {
        "name": arm.name, "type": type(arm).__qualname__, "joints": int(arm.n), "task_dimension": int(arm.m),
        "joint_names": list(arm.joint_names), "revolute": [bool(x) for x in np.asarray(arm.revolute)],
        "limits": {name: _values(getattr(limits, name)) for name in ("lower", "upper", "velocity", "effort")},
    }
    for name in ("lengths", "masses"):  # planar arms
        if hasattr(arm, name):
            out[name] = _values(getattr(arm, name))
    if hasattr(arm, "gravity_acceleration"):
        out["gravity"] = float(getattr(arm, "gravity_acceleration"))
    if hasattr(arm, "gravity_vector"):
        out["gravity"] = _values(getattr(arm, "gravity_vector"))
    for name in ("tip_frame", "task_kind", "urdf_source"):  # URDF arms
        if hasattr(arm, name):
            out[name] = str(getattr(arm, name))
    if hasattr(arm, "urdf_text"):
        out["urdf_sha256"] = hashlib.sha256(str(getattr(arm, "urdf_text")).encode("utf-8")).hexdigest()
    return out


def run_metadata(arm: Arm, task_kind: str, count: int, options: AtlasOptions, fingerprint: str,
                 provenance: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Every setting behind an atlas table (see the module doc); strict-JSON ready.

    Raises:
        InvalidInputError: ``provenance`` holds a value that is not JSON (checked before the work).
    """
    try:
        json.dumps(to_jsonable(dict(provenance or {})), allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"provenance must hold JSON values (numbers, strings, lists, dicts): {exc}") from exc
    return to_jsonable({
        "format_version": FORMAT_VERSION, "selfmotion_version": __version__, "numpy_version": np.__version__,
        "python_version": platform.python_version(), "fingerprint": fingerprint, "arm": arm.name,
        "task_kind": task_kind, "targets": int(count), "robot": robot_metadata(arm),
        "options": options.record(), "trace_options": dataclasses.asdict(options.trace),
        "provenance": dict(provenance or {}),
    })


def read_metadata(path: str | Path) -> dict[str, Any]:
    """The :func:`run_metadata` stored with an atlas table (``.parquet``, ``.npz`` or ``.csv``).

    Raises:
        InvalidInputError: the file holds no metadata, or (CSV) its ``manifest.json`` is
            missing or lists another file (the CSV was written by another run).
    """
    target = Path(path)
    if not target.is_file():
        raise InvalidInputError(f"no atlas table at {target}")
    if target.suffix == ".parquet":
        import pyarrow.parquet as pq

        stored = (pq.read_schema(target).metadata or {}).get(METADATA_KEY.encode())
        if stored is None:
            raise InvalidInputError(f"{target} has no {METADATA_KEY} metadata (not written by selfmotion atlas)")
        return dict(json.loads(stored))
    if target.suffix == ".npz":
        with np.load(target, allow_pickle=False) as data:
            if "metadata" not in data.files:
                raise InvalidInputError(f"{target} has no metadata entry (not written by selfmotion atlas)")
            return dict(json.loads(str(data["metadata"])))
    if target.suffix == ".csv":
        manifest_path = target.with_name(MANIFEST_NAME)
        if not manifest_path.is_file():
            raise InvalidInputError(f"{target} has no {MANIFEST_NAME} next to it (its metadata sidecar)")
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        listed = manifest.get("tables", {}).get(target.name)
        if listed is None or listed != file_digest(target):
            raise InvalidInputError(f"{manifest_path} does not describe this {target.name} "
                                    "(written by another or an unfinished run)")
        return {key: value for key, value in manifest.items() if key not in ("tables", "chunk_files")}
    raise InvalidInputError(f"unknown atlas table format {target.suffix!r}: expected .parquet, .npz or .csv")

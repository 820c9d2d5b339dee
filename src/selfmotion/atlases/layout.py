"""The names of an atlas folder's files and the manifest's per-file record (see :mod:`selfmotion.atlases.metadata`)."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

#: Key of the settings in ``atlas.parquet``'s key-value metadata (and the NPZ entry's name is ``metadata``).
METADATA_KEY = "selfmotion.atlas"
#: The sidecar written last: the size and SHA-256 of each table, and the settings behind them.
MANIFEST_NAME = "manifest.json"


def file_digest(path: Path) -> dict[str, Any]:
    """Size (bytes) and SHA-256 of a file, as listed in the manifest."""
    data = path.read_bytes()
    return {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}

"""Records on disk: Parquet tables and JSON, each written aside then renamed."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

__all__ = ["read_rows", "write_json_atomic", "write_parquet_atomic"]


def _atomic_target(path: Path) -> tuple[int, str]:
    path.parent.mkdir(parents=True, exist_ok=True)
    return tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")


def write_parquet_atomic(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Write rows (dicts with the same keys) as one Parquet file, atomically."""
    table = pa.Table.from_pylist(list(rows))
    fd, tmp = _atomic_target(path)
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(data: Mapping[str, Any], path: Path) -> None:
    """Write JSON with sorted keys (byte-identical for equal data), atomically."""
    fd, tmp = _atomic_target(path)
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, indent=2, sort_keys=True)
            fh.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_rows(path: Path) -> list[dict[str, Any]]:
    """Rows of a Parquet file (or a directory of parts) as dicts."""
    rows: list[dict[str, Any]] = pq.read_table(path).to_pylist()
    return rows

"""Writing results: files atomically, a run's time series as CSV or Parquet with provenance, values
as strict JSON."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def jsonable(v: Any) -> Any:
    """A value as strict JSON takes it: NaN and infinities as null, numpy scalars and arrays as
    Python ones, tuples as lists."""
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


class OutputError(Exception):
    """The output file cannot be written as asked."""


def check_out_path(path: Path) -> None:
    """Refuse an output path with an unknown extension or in a missing folder, before running."""
    if path.suffix.lower() not in (".csv", ".parquet"):
        raise OutputError(f"--out {path}: extension must be .csv or .parquet")
    if not path.parent.exists():
        raise OutputError(f"--out {path}: folder {path.parent} does not exist")
    if path.is_dir():
        raise OutputError(f"--out {path}: is a folder; give a file name")


def write_file_atomic(path: Path, data: bytes | str) -> None:
    """Write a whole file at once: a temporary beside it, then a rename (a failed write leaves
    no half file); an ordinary file's permissions (mkstemp alone would make it 0600)."""
    blob = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(blob)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def parquet_bytes(series: dict[str, np.ndarray], meta: dict[str, Any]) -> bytes:
    """A time series as Parquet bytes (one column each, SI), with meta in the schema."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({k: pa.array(np.asarray(v)) for k, v in series.items()})
    table = table.replace_schema_metadata({b"takeoff_stand": json.dumps(meta).encode()})
    buf = pa.BufferOutputStream()
    pq.write_table(table, buf, compression="zstd")
    return bytes(buf.getvalue().to_pybytes())


def csv_text(series: dict[str, np.ndarray], provenance: dict[str, Any]) -> str:
    """A time series as CSV text with a '# key: value' provenance header."""
    lines = [f"# {k}: {v}" for k, v in provenance.items()]
    cols = list(series)
    lines.append(",".join(cols))
    data = np.column_stack([series[c] for c in cols]) if cols else np.zeros((0, 0))
    lines.extend(",".join(repr(float(x)) for x in row) for row in data)
    return "\n".join(lines) + "\n"


def write_series(path: Path, series: dict[str, np.ndarray], provenance: dict[str, Any]) -> None:
    """Write the series to path (.csv with a '# key: value' header, or .parquet with metadata)."""
    check_out_path(path)
    if path.suffix.lower() == ".csv":
        write_file_atomic(path, csv_text(series, provenance))
    else:
        write_file_atomic(path, parquet_bytes(series, provenance))

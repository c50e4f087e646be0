"""Writing a run's time series: CSV or Parquet, atomically, with provenance."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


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


def write_series(path: Path, series: dict[str, np.ndarray], provenance: dict[str, Any]) -> None:
    """Write the series to path (.csv with a '# key: value' header, or .parquet with metadata)."""
    check_out_path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        if path.suffix.lower() == ".csv":
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
                for k, v in provenance.items():
                    fh.write(f"# {k}: {v}\n")
                cols = list(series)
                fh.write(",".join(cols) + "\n")
                data = np.column_stack([series[c] for c in cols]) if cols else np.zeros((0, 0))
                for row in data:
                    fh.write(",".join(repr(float(x)) for x in row) + "\n")
        else:
            os.close(fd)
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.table({k: pa.array(v) for k, v in series.items()})
            meta = {b"takeoff_stand": json.dumps(provenance).encode()}
            table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
            pq.write_table(table, tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a result file is an ordinary file
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise

"""Parsed log columns kept on disk between the two passes of ``ndo estimate``:
the first pass parses and checks every row (nothing is computed from a log
that turns out to be bad) and learns t's steps; the second runs the observer
over what the first stored. An anonymous temporary file, so that nothing is
left on disk whatever happens, and memory stays bounded."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator

import numpy as np

from ndo.logio import Chunk, required_columns


class ColumnSpool:
    """Rows of float64 columns (a log's required columns for an arm of
    ``joints`` joints), appended chunk by chunk and read back in chunks of
    any size."""

    def __init__(self, joints: int) -> None:
        self._width = len(required_columns(joints))
        self._row_bytes = self._width * np.dtype(np.float64).itemsize
        self._file = tempfile.TemporaryFile()
        self.rows = 0

    def append(self, data: np.ndarray) -> None:
        if data.ndim != 2 or data.shape[1] != self._width:
            raise ValueError(f"data: expected {self._width} columns, got shape {data.shape}")
        self._file.write(np.ascontiguousarray(data, dtype=np.float64).tobytes())
        self.rows += len(data)

    def chunks(self, rows: int) -> Iterator[Chunk]:
        """The stored rows, ``rows`` at a time."""
        self._file.flush()
        self._file.seek(0)
        first = 0
        while first < self.rows:
            raw = self._file.read(min(rows, self.rows - first) * self._row_bytes)
            data = np.frombuffer(raw, dtype=np.float64).reshape(-1, self._width)
            yield Chunk(first, data)
            first += len(data)

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> ColumnSpool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

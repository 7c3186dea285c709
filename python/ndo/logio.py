"""Robot logs as CSV: streamed in chunks with bounded memory, every problem
reported with its file, line and column, and output written atomically.

The input has a header row naming at least ``t, theta1, theta2, dtheta1,
dtheta2, u1, u2`` (s, rad, rad/s and the arm's input units); other columns
are ignored. Row k's u is the input applied from t_k to t_{k+1}. t must
increase strictly.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from typing import IO

import numpy as np

from ndo.errors import FileError

REQUIRED = ("t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2")
CHUNK_ROWS = 65536


@dataclass
class Chunk:
    """Consecutive rows of a log: ``first_line`` is the file line of row 0."""

    first_line: int
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    u: np.ndarray
    extra: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.t)


class LogReader:
    """Reads a log's header, then its rows chunk by chunk.

    ``extra`` names optional columns to read as well (for example the true
    disturbance in a simulated log); they must be numeric where present.
    """

    def __init__(self, path: str, extra: tuple[str, ...] = (), chunk_rows: int = CHUNK_ROWS):
        self.path = path
        self.chunk_rows = chunk_rows
        try:
            self._file: IO[str] = open(path, encoding="utf-8", newline="")
        except OSError as err:
            raise FileError(path, None, None, f"cannot read: {err.strerror}") from err
        self.size = os.fstat(self._file.fileno()).st_size
        self.bytes_read = 0
        try:
            header = self._file.readline()
        except UnicodeDecodeError as err:
            raise FileError(path, 1, None, "not UTF-8 text") from err
        self.bytes_read += len(header.encode())
        if not header.strip():
            raise FileError(
                path, 1 if header else None, None, "the file is empty: expected a header row"
            )
        self.names = [n.strip() for n in header.rstrip("\r\n").split(",")]
        self.fields = len(self.names)
        seen: dict[str, int] = {}
        for i, name in enumerate(self.names):
            if name in seen:
                raise FileError(path, 1, self._column_of(i), f"column {name!r} appears twice")
            seen[name] = i
        missing = [n for n in REQUIRED if n not in seen]
        if missing:
            raise FileError(
                path,
                1,
                None,
                f"missing column(s) {', '.join(missing)}; "
                f"the header must name {', '.join(REQUIRED)}",
            )
        self.index = seen
        self.extra = tuple(n for n in extra if n in seen)
        self.wanted = list(REQUIRED) + list(self.extra)
        self._cols = [seen[n] for n in self.wanted]
        self.line = 1
        self.last_t: float | None = None
        self.rows = 0

    def _column_of(self, field: int) -> int:
        """1-based column number of a field (fields are counted, not characters)."""
        return field + 1

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> LogReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _bad_cell(self, line_no: int, line: str) -> FileError:
        """Locates the first bad cell of a line the fast parser refused."""
        cells = line.rstrip("\r\n").split(",")
        if len(cells) != self.fields:
            kind = "short" if len(cells) < self.fields else "long"
            return FileError(
                self.path,
                line_no,
                None,
                f"{kind} row: {len(cells)} fields, the header has {self.fields}",
            )
        for field in self._cols:
            text = cells[field].strip()
            try:
                value = float(text)
            except ValueError:
                return FileError(
                    self.path,
                    line_no,
                    self._column_of(field),
                    f"{self.names[field]} = {text!r} is not a number",
                )
            if not math.isfinite(value):
                return FileError(
                    self.path,
                    line_no,
                    self._column_of(field),
                    f"{self.names[field]} = {text!r} is not finite",
                )
        return FileError(self.path, line_no, None, "cannot parse this row")

    def chunks(self) -> Iterator[Chunk]:
        """Yields the rows in chunks; raises FileError at the first bad row."""
        while True:
            lines: list[str] = []
            first = self.line + 1
            for line in self._file:
                self.line += 1
                self.bytes_read += len(line)
                if not line.strip():
                    # Blank lines are allowed only at the end of the file.
                    rest = self._file.read()
                    if rest.strip():
                        raise FileError(
                            self.path, self.line, None, "empty row in the middle of the log"
                        )
                    self.bytes_read = self.size
                    break
                lines.append(line)
                if len(lines) >= self.chunk_rows:
                    break
            if not lines:
                if self.rows == 0:
                    raise FileError(self.path, 2, None, "the log has a header but no rows")
                return
            yield self._parse(first, lines)

    def _parse(self, first: int, lines: list[str]) -> Chunk:
        commas = self.fields - 1
        for i, line in enumerate(lines):
            if line.count(",") != commas:
                raise self._bad_cell(first + i, line)
        try:
            data = np.loadtxt(lines, delimiter=",", usecols=self._cols, dtype=np.float64, ndmin=2)
        except ValueError:
            for i, line in enumerate(lines):
                try:
                    np.loadtxt([line], delimiter=",", usecols=self._cols, dtype=np.float64, ndmin=2)
                except ValueError:
                    raise self._bad_cell(first + i, line) from None
            raise FileError(self.path, first, None, "cannot parse these rows") from None
        bad = ~np.isfinite(data)
        if bad.any():
            row = np.argwhere(bad)[0][0]
            raise self._bad_cell(first + int(row), lines[int(row)])
        t = data[:, 0]
        previous = np.concatenate([[self.last_t], t[:-1]]) if self.last_t is not None else None
        steps = np.diff(t) if previous is None else t - previous
        offset = 1 if previous is None else 0
        not_increasing = np.nonzero(steps <= 0)[0]
        if len(not_increasing):
            i = int(not_increasing[0]) + offset
            before = float(t[i - 1]) if i > 0 else self.last_t
            now = float(t[i])
            what = "duplicates" if now == before else "is below"
            raise FileError(
                self.path,
                first + i,
                self._column_of(self.index["t"]),
                f"t = {now!r} {what} the previous t = {before!r}: t must increase strictly",
            )
        self.last_t = float(t[-1])
        self.rows += len(t)
        extra = {name: data[:, 7 + j] for j, name in enumerate(self.extra)}
        return Chunk(first, t, data[:, 1:3], data[:, 3:5], data[:, 5:7], extra)


class AtomicOutput:
    """A text output that appears only when complete.

    Rows go to a temporary file next to the destination (or in the temp
    directory for stdout); ``commit`` renames it into place (or copies it to
    stdout), and an error before that leaves nothing behind.
    """

    def __init__(self, path: str | None) -> None:
        self.path = path
        directory = os.path.dirname(os.path.abspath(path)) if path else None
        fd, self._tmp = tempfile.mkstemp(prefix=".ndo-", suffix=".csv.part", dir=directory)
        # mkstemp makes the file private; the result should get the usual mode.
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        self.file = os.fdopen(fd, "w", encoding="utf-8", newline="")

    def commit(self, stdout: IO[str]) -> None:
        self.file.close()
        if self.path:
            os.replace(self._tmp, self.path)
        else:
            with open(self._tmp, encoding="utf-8") as f:
                while block := f.read(1 << 20):
                    stdout.write(block)
            os.unlink(self._tmp)

    def discard(self) -> None:
        self.file.close()
        if os.path.exists(self._tmp):
            os.unlink(self._tmp)


def format_rows(columns: list[np.ndarray]) -> str:
    """CSV text of equal-length columns, each value at full precision."""
    if not columns or len(columns[0]) == 0:
        return ""
    fmt = ",".join(["%.17g"] * len(columns)) + "\n"
    stacked = np.column_stack(columns)
    return "".join(fmt % tuple(row) for row in stacked.tolist())

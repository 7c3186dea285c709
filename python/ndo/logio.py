"""Robot logs as CSV: read in chunks with bounded memory, every row parsed and
checked, every problem reported with its file, line and column.

The log has a header row naming at least ``t``, ``theta1`` to ``thetan``,
``dtheta1`` to ``dthetan`` and ``u1`` to ``un`` for an arm of n joints (s,
rad, rad/s and the arm's input units); other columns are ignored. Row k's u
is the input applied from t_k to t_{k+1}. t must increase strictly. The
file is UTF-8 (a byte-order mark is accepted) with comma-separated values
and no comments: a ``#`` anywhere is an error, not the start of a comment
that would silently drop data. ``-`` reads stdin.
"""

from __future__ import annotations

import itertools
import math
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from typing import IO

import numpy as np

from ndo.errors import FileError, not_utf8
from ndo.interruptible import open_stdin
from ndo.joints import joints_text, numbered

#: theta<k>, dtheta<k> and u<k>: the columns that belong to joint k.
_JOINT_COLUMN = re.compile(r"(theta|dtheta|u)([1-9][0-9]*)")

#: Rows parsed at a time.
READ_ROWS = 65536
STDIN = "-"
_BOM = b"\xef\xbb\xbf"
_SEPARATORS = {"\t": "tab", ";": "semicolon", "|": "pipe"}


def required_columns(n: int) -> tuple[str, ...]:
    """The columns a log of an n-joint arm must have, in the order a Chunk
    holds them: t, theta1..n, dtheta1..n, u1..n."""
    return ("t", *numbered("theta", n), *numbered("dtheta", n), *numbered("u", n))


def estimate_columns(n: int) -> tuple[str, ...]:
    """The columns ndo estimate writes for an n-joint arm: t, d1_hat..dn_hat."""
    return ("t", *numbered("d", n, "_hat"))


@dataclass
class Chunk:
    """Consecutive rows of a log: ``first_row`` is the 0-based index of row 0
    in the log, ``data`` the columns of required_columns(n), one row per log
    row (so 1 + 3n columns)."""

    first_row: int
    data: np.ndarray

    def __len__(self) -> int:
        return len(self.data)

    @property
    def joints(self) -> int:
        return (self.data.shape[1] - 1) // 3

    @property
    def t(self) -> np.ndarray:
        return self.data[:, 0]

    @property
    def theta(self) -> np.ndarray:
        n = self.joints
        return self.data[:, 1 : 1 + n]

    @property
    def dtheta(self) -> np.ndarray:
        n = self.joints
        return self.data[:, 1 + n : 1 + 2 * n]

    @property
    def u(self) -> np.ndarray:
        n = self.joints
        return self.data[:, 1 + 2 * n : 1 + 3 * n]


def line_of(row: int) -> int:
    """The file line of a 0-based row: the header is line 1, and empty lines
    are allowed only at the end."""
    return row + 2


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return "_" not in text  # float() accepts 1_000, the CSV parser does not


class LogReader:
    """Reads the log of an arm of ``joints`` joints: its header, then its
    rows chunk by chunk, each parsed and checked; raises FileError at the
    first problem."""

    def __init__(self, path: str, chunk_rows: int = READ_ROWS, *, joints: int) -> None:
        self.path = path
        self.joints = joints
        #: The columns the log must have (see required_columns).
        self.required = required_columns(joints)
        #: How messages name the log.
        self.name = "<stdin>" if path == STDIN else path
        self.chunk_rows = chunk_rows
        # About chunk_rows lines of a typical log (~100 bytes a row).
        self._block_bytes = max(chunk_rows, 1) * 100
        self._ended = False
        self.size: int | None = None  # bytes, when known (a regular file)
        self.bytes_read = 0
        self.rows = 0
        self._line = 1
        self._last_t: float | None = None
        self._file: IO[bytes]
        if path == STDIN:
            self._file, self._owned = open_stdin()
        else:
            try:
                self._file = open(path, "rb")
            except OSError as err:
                raise FileError(path, None, None, f"cannot read: {err.strerror}") from err
            self._owned = True
            st = os.fstat(self._file.fileno())
            if stat.S_ISREG(st.st_mode):
                self.size = st.st_size
        try:
            self._read_header()
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        if self._owned:
            self._file.close()

    def __enter__(self) -> LogReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def column_of(self, name: str) -> int:
        """1-based column of a named field (fields are counted, not characters)."""
        return self.index[name] + 1

    # --- the header -------------------------------------------------------------

    def _read_header(self) -> None:
        raw = self._file.readline()
        self.bytes_read += len(raw)
        raw = raw.removeprefix(_BOM)
        try:
            header = raw.decode("utf-8")
        except UnicodeDecodeError as err:
            raise not_utf8(self.name, raw, err) from err
        header = header.rstrip("\r\n")
        if not header.strip():
            line = 1 if raw else None
            raise FileError(self.name, line, None, "the file is empty: expected a header row")
        if "#" in header:
            field = header[: header.index("#")].count(",") + 1
            raise FileError(
                self.name,
                1,
                field,
                "'#' in the header: an ndo log has no comments; its first line must be the "
                f"header row naming {', '.join(self.required)}",
            )
        separator = "," if "," in header else next((s for s in _SEPARATORS if s in header), ",")
        if all(_is_number(cell) for cell in header.split(separator)):
            raise FileError(
                self.name,
                1,
                None,
                "the first line is numbers, not a header: the log needs a header row naming "
                f"{', '.join(self.required)}",
            )
        if separator != ",":
            raise FileError(
                self.name,
                1,
                None,
                f"the header is {_SEPARATORS[separator]}-separated; "
                "ndo reads comma-separated values",
            )
        self.names = [n.strip() for n in header.split(",")]
        self.fields = len(self.names)
        seen: dict[str, int] = {}
        for i, name in enumerate(self.names):
            if name in seen:
                raise FileError(self.name, 1, i + 1, f"column {name!r} appears twice")
            seen[name] = i
        missing = [n for n in self.required if n not in seen]
        if missing:
            raise FileError(
                self.name,
                1,
                None,
                f"missing column(s) {', '.join(missing)}; for an arm of "
                f"{joints_text(self.joints)} the header must name {', '.join(self.required)}",
            )
        # A joint column beyond the arm's joints means the log is of another arm.
        extra = [
            (i, name)
            for i, name in enumerate(self.names)
            if (m := _JOINT_COLUMN.fullmatch(name)) and int(m.group(2)) > self.joints
        ]
        if extra:
            column, name = extra[0]
            raise FileError(
                self.name,
                1,
                column + 1,
                f"column {name!r} is beyond the arm's {joints_text(self.joints)}: the log is of "
                f"an arm with more joints (columns {', '.join(n for _, n in extra)})",
            )
        self.index = seen
        self._cols = [seen[n] for n in self.required]

    # --- the rows ---------------------------------------------------------------

    def chunks(self) -> Iterator[Chunk]:
        """Yields the rows in chunks of about chunk_rows (a chunk ends at a
        line boundary; its size only bounds memory)."""
        while True:
            first_line = self._line + 1
            lines = self._read_lines()
            if not lines:
                if self.rows == 0:
                    raise FileError(self.name, 2, None, "the log has a header but no rows")
                return
            yield self._parse(first_line, lines)

    def _read_lines(self) -> list[bytes]:
        """The next block of whole lines, up to the first blank one."""
        if self._ended:
            return []
        # readlines with a size hint reads whole blocks of lines at C speed.
        lines = self._file.readlines(self._block_bytes)
        blank = next((i for i, raw in enumerate(lines) if raw.isspace()), None)
        if blank is not None:
            self._ended = True
            self._line += blank + 1
            self.bytes_read += sum(map(len, lines[: blank + 1]))
            self._rest_is_blank(lines[blank + 1 :])
            return lines[:blank]
        self._line += len(lines)
        self.bytes_read += sum(map(len, lines))
        return lines

    def _rest_is_blank(self, read_ahead: list[bytes]) -> None:
        """Empty lines are allowed only at the end of the file."""
        blank = self._line
        for raw in itertools.chain(read_ahead, self._file):
            self.bytes_read += len(raw)
            if not raw.isspace():
                raise FileError(self.name, blank, None, "empty row in the middle of the log")

    def _parse(self, first_line: int, raw_lines: list[bytes]) -> Chunk:
        block = b"".join(raw_lines)
        try:
            text = block.decode("utf-8")
        except UnicodeDecodeError as err:
            raise not_utf8(self.name, block, err, first_line) from err
        lines = text.split("\n")
        if lines[-1] == "":
            lines.pop()
        if "#" in text:
            i = text.count("\n", 0, text.index("#"))
            raise self._hash_error(first_line + i, lines[i])
        commas = self.fields - 1
        # One count for the whole block; only a mismatch needs the lines.
        if text.count(",") != commas * len(lines):
            for i, line in enumerate(lines):
                if line.count(",") != commas:
                    raise self._bad_cell(first_line + i, line)
        try:
            data = np.loadtxt(
                lines,
                delimiter=",",
                usecols=self._cols,
                dtype=np.float64,
                ndmin=2,
                comments=None,
            )
        except ValueError:
            for i, line in enumerate(lines):
                try:
                    np.loadtxt(
                        [line], delimiter=",", usecols=self._cols, dtype=np.float64, comments=None
                    )
                except ValueError:
                    raise self._bad_cell(first_line + i, line) from None
            raise FileError(self.name, first_line, None, "cannot parse these rows") from None
        bad = ~np.isfinite(data)
        if bad.any():
            row = int(np.argwhere(bad)[0][0])
            raise self._bad_cell(first_line + row, lines[row])
        self._check_time(first_line, data[:, 0])
        chunk = Chunk(self.rows, data)
        self.rows += len(data)
        return chunk

    def _check_time(self, first_line: int, t: np.ndarray) -> None:
        """t must increase strictly, within the chunk and from the last one."""
        before = t[:-1] if self._last_t is None else np.concatenate([[self._last_t], t[:-1]])
        now = t[1:] if self._last_t is None else t
        offset = 1 if self._last_t is None else 0
        not_increasing = np.nonzero(now <= before)[0]
        if len(not_increasing):
            i = int(not_increasing[0])
            previous, value = float(before[i]), float(now[i])
            what = "duplicates" if value == previous else "is below"
            raise FileError(
                self.name,
                first_line + i + offset,
                self.column_of("t"),
                f"t = {value!r} {what} the previous t = {previous!r}: t must increase strictly",
            )
        self._last_t = float(t[-1])

    def _hash_error(self, line_no: int, line: str) -> FileError:
        cells = line.split(",")
        field = next(i for i, cell in enumerate(cells) if "#" in cell)
        name = self.names[field] if field < self.fields else f"field {field + 1}"
        return FileError(
            self.name,
            line_no,
            field + 1,
            f"{name} = {cells[field].strip()!r} contains '#': an ndo log has no comments",
        )

    def _bad_cell(self, line_no: int, line: str) -> FileError:
        """Locates the first bad cell of a line the fast parser refused."""
        line = line.rstrip("\r")
        cells = line.split(",")
        if len(cells) != self.fields:
            kind = "short" if len(cells) < self.fields else "long"
            separated = next((n for s, n in _SEPARATORS.items() if s in line), None)
            hint = (
                f" (this row is {separated}-separated; ndo reads comma-separated values)"
                if separated and len(cells) == 1
                else ""
            )
            return FileError(
                self.name,
                line_no,
                None,
                f"{kind} row: {len(cells)} fields, the header has {self.fields}{hint}",
            )
        for field in self._cols:
            text = cells[field].strip()
            if not _is_number(text):
                return FileError(
                    self.name,
                    line_no,
                    field + 1,
                    f"{self.names[field]} = {text!r} is not a number",
                )
            if not math.isfinite(float(text)):
                return FileError(
                    self.name,
                    line_no,
                    field + 1,
                    f"{self.names[field]} = {text!r} is not finite",
                )
        return FileError(self.name, line_no, None, "cannot parse this row")


def format_rows(columns: list[np.ndarray]) -> str:
    """CSV text of equal-length columns, each value at full precision."""
    if not columns or len(columns[0]) == 0:
        return ""
    fmt = ",".join(["%.17g"] * len(columns)) + "\n"
    stacked = np.column_stack(columns)
    return "".join(fmt % tuple(row) for row in stacked.tolist())

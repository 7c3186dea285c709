"""`ndo estimate`: the observer over a recorded log, streamed."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import IO

import numpy as np

import ndo
from ndo.errors import FileError
from ndo.logio import AtomicOutput, LogReader, format_rows
from ndo.progress import Progress

#: The gain used when neither --c nor [observer] c is given: the paper's
#: simulation value. Lower it for noisy velocities (the paper's arm used 1).
DEFAULT_C = 50.0
DEFAULT_METHOD = "foh"
#: Sample times within this relative spread count as uniform.
UNIFORM_TOLERANCE = 1e-6


@dataclass(frozen=True)
class FilterSpec:
    kind: str
    cutoff_hz: float

    @staticmethod
    def parse(text: str) -> FilterSpec | None:
        """``none``, ``lowpass:HZ`` or ``butterworth:HZ``."""
        if text == "none":
            return None
        kind, _, cutoff = text.partition(":")
        if kind not in ("lowpass", "butterworth") or not cutoff:
            raise ValueError(f"--filter {text!r}: expected none, lowpass:HZ or butterworth:HZ")
        try:
            hz = float(cutoff)
        except ValueError:
            raise ValueError(f"--filter {text!r}: the cutoff {cutoff!r} is not a number") from None
        return FilterSpec(kind, hz)


def estimate(
    log_path: str,
    arm: ndo.TwoLinkArm,
    c: float,
    method: str,
    velocity_filter: FilterSpec | None,
    out_path: str | None,
    stdout: IO[str] | None = None,
    stderr: IO[str] | None = None,
) -> int:
    """Writes ``t, d1_hat, d2_hat`` for every row of the log; returns the
    number of rows. Nothing is written if any row is rejected."""
    stdout = stdout if stdout is not None else sys.stdout
    stderr = stderr if stderr is not None else sys.stderr
    output = AtomicOutput(out_path)
    try:
        with LogReader(log_path) as reader:
            progress = Progress("estimate", stderr)
            observer: ndo.Observer | None = None
            filt: ndo.VelocityFilter | None = None
            uniform = True
            h = 0.0
            u_prev = np.zeros(2)
            t_prev: float | None = None
            output.file.write("t,d1_hat,d2_hat\n")
            for chunk in reader.chunks():
                if observer is None:
                    h, uniform = _sample_time(chunk.t, log_path)
                    kind = "uniform" if uniform else "non-uniform, per-row h"
                    filter_text = (
                        f"; {velocity_filter.kind} velocity filter at "
                        f"{velocity_filter.cutoff_hz:g} Hz"
                        if velocity_filter
                        else ""
                    )
                    stderr.write(
                        f"ndo estimate: {log_path}: sample time {h:.6g} s ({kind}){filter_text}\n"
                    )
                    try:
                        observer = ndo.Observer(arm, c, h, method)
                        if velocity_filter is not None:
                            filt = ndo.VelocityFilter(
                                velocity_filter.kind, velocity_filter.cutoff_hz, h
                            )
                    except ndo.NdoError as err:
                        raise FileError(
                            log_path,
                            chunk.first_line,
                            None,
                            f"at the log's sample time h = {h:.6g} s: {err}",
                        ) from err
                dtheta = filt.run(chunk.dtheta) if filt is not None else chunk.dtheta
                dt = None
                if not uniform:
                    dt = np.diff(
                        np.concatenate([[t_prev if t_prev is not None else chunk.t[0]], chunk.t])
                    )
                try:
                    d_hat = observer.run(chunk.theta, dtheta, chunk.u, dt=dt, u0=u_prev)
                except ndo.NdoError as err:
                    raise _row_error(log_path, reader, chunk, err) from err
                output.file.write(format_rows([chunk.t, d_hat[:, 0], d_hat[:, 1]]))
                u_prev = chunk.u[-1]
                t_prev = float(chunk.t[-1])
                progress.update(reader.bytes_read / max(reader.size, 1), f"({reader.rows} rows)")
            progress.done(f"({reader.rows} rows)")
            rows = reader.rows
    except BaseException:
        output.discard()
        raise
    output.commit(stdout)
    return rows


def _sample_time(t: np.ndarray, path: str) -> tuple[float, bool]:
    """The nominal sample time (median step) and whether t is uniform."""
    if len(t) < 2:
        raise FileError(path, 2, None, "need at least two rows to know the sample time")
    steps = np.diff(t)
    h = float(np.median(steps))
    uniform = bool(np.all(np.abs(steps - h) <= UNIFORM_TOLERANCE * h))
    return h, uniform


def _row_error(path: str, reader: LogReader, chunk, err: Exception) -> FileError:
    """Maps an observer error ("row k: theta[1] = ...") to the file position."""
    import re

    text = str(err)
    m = re.match(r"row (\d+): (.*)", text)
    row, message = (int(m.group(1)), m.group(2)) if m else (0, text)
    column = None
    n = re.match(r"(theta|dtheta|u)\[(\d)\]", message)
    if n:
        name = f"{n.group(1)}{int(n.group(2)) + 1}"
        column = reader.index[name] + 1
    return FileError(path, chunk.first_line + row, column, message)

"""`ndo estimate`: the observer over a recorded log, in two passes.

The first pass parses and checks every row, stores the parsed columns in an
anonymous temporary file and learns t's steps, so that a bad row anywhere is
reported before anything is computed and the sample time is decided over the
whole log (:mod:`ndo.sampling`). The second runs the observer (and the
velocity filter, its state carried) over the stored rows in chunks; a log
gives bit for bit the same result whatever the chunk size.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, cast

import numpy as np

import ndo
from ndo.errors import FileError, OptionError
from ndo.friction_model import JointFriction
from ndo.human import number
from ndo.joints import joint_count
from ndo.logio import READ_ROWS, Chunk, LogReader, estimate_columns, format_rows, line_of
from ndo.output import OutputTarget
from ndo.progress import Reporter
from ndo.sampling import SampleTime, StepStats
from ndo.settings import ObserverSettings, Setting
from ndo.spool import ColumnSpool

#: Rows the observer runs over at a time (--chunk-rows).
CHUNK_ROWS = 65536
#: Beyond this λ(L)·h the observer's error decays within a sample, whatever
#: the data: the estimate is then a difference of the data, not a filter of it.
LAMBDA_H_WARNING = 50.0
#: The guard's setting that bounds each checked argument.
_LIMIT_OF = {"dtheta": "dtheta_max", "u": "u_max", "dt": "dt_ratio_max"}


@dataclass(frozen=True)
class FilterSpec:
    kind: Literal["lowpass", "butterworth"]
    cutoff_hz: float
    text: str  # as given to --filter

    @staticmethod
    def parse(text: str) -> FilterSpec | None:
        """``none``, ``lowpass:HZ`` or ``butterworth:HZ``."""
        if text == "none":
            return None
        kind, _, cutoff = text.partition(":")
        if kind not in ("lowpass", "butterworth") or not cutoff:
            raise ValueError(f"--filter {text!r}: expected none, lowpass:HZ or butterworth:HZ")
        kind = cast(Literal["lowpass", "butterworth"], kind)
        try:
            hz = float(cutoff)
        except ValueError:
            raise ValueError(f"--filter {text!r}: the cutoff {cutoff!r} is not a number") from None
        return FilterSpec(kind, hz, text)

    def describe(self) -> str:
        return f"{self.kind} velocity filter at {number(self.cutoff_hz)} Hz"


@dataclass(frozen=True)
class Estimate:
    """What a run did: its rows, the observer's health record and t's steps."""

    rows: int
    health: ndo.Health
    sample_time: SampleTime

    def summary(self) -> str:
        """One line: what the guard did with the rows, and t's jitter."""
        h = self.health
        text = (
            f"{self.rows} rows: {h.accepted} accepted, {h.rejected} rejected, {h.held} held, "
            f"{h.uncertified} uncertified; {self.sample_time.jitter()}; "
            f"max λ(L)·h = {number(h.max_lambda_h, 3)}"
        )
        if h.last_fault:
            text += f"; last fault: {h.last_fault}"
        return text


def estimate(
    log: str,
    arm: ndo.Arm,
    settings: ObserverSettings,
    velocity_filter: FilterSpec | None,
    output: OutputTarget,
    report: Reporter,
    *,
    forced_dt: float | None = None,
    chunk_rows: int = CHUNK_ROWS,
    friction: JointFriction | None = None,
) -> Estimate:
    """Writes ``t, d1_hat, ..., dn_hat`` (n = the arm's joints) for every row
    of the log to output (not committed: that is the caller's, once it is
    sure). Raises FileError for a bad row, rejected rows included under
    on_fault = "raise".

    With a friction model F, every row's input becomes u_k − F(θ̇_k) (the
    measured velocity, held over the period like u), so that d̂ estimates
    d + F: what the friction model leaves unexplained."""
    n = joint_count(arm)
    report.note(settings.summary())
    if friction is not None:
        report.note("friction model subtracted from u: d_hat is what it does not explain")
    with LogReader(log, READ_ROWS, joints=n) as reader, ColumnSpool(n) as spool:
        stats = _first_pass(reader, spool, report, friction)
        sample_time = SampleTime.of(stats, reader.name, forced_dt)
        filt = _filter(velocity_filter, sample_time)
        if settings.is_tuned:
            observer = _tuned(arm, settings, sample_time, spool, filt, report)
            if filt is not None:
                filt = _filter(velocity_filter, sample_time)
        else:
            observer = _observer(arm, settings, sample_time)
        filter_text = f"; {velocity_filter.describe()}" if velocity_filter else ""
        report.note(
            f"{reader.name}: {spool.rows} rows, h = {number(sample_time.h, 6)} s "
            f"({sample_time.how}){filter_text}"
        )
        for warning in _warnings(observer, settings, sample_time):
            report.warning(warning)

        progress = report.progress("estimating")
        output.write(",".join(estimate_columns(n)) + "\n")
        t_before: float | None = None
        for chunk in spool.chunks(chunk_rows):
            dtheta = filt.run(chunk.dtheta) if filt is not None else chunk.dtheta
            dt = sample_time.steps(chunk.t, t_before)
            try:
                d_hat = observer.run(chunk.theta, dtheta, chunk.u, dt=dt)
            except ndo.NdoError as err:
                if err.row is None:
                    raise
                raise _row_error(err, chunk, reader, settings, sample_time.h) from err
            output.write(format_rows([chunk.t, *d_hat.T]))
            t_before = float(chunk.t[-1])
            done = chunk.first_row + len(chunk)
            progress.update(done / spool.rows, f"({done} rows)")
        progress.done(f"({spool.rows} rows)")
        return Estimate(spool.rows, observer.health, sample_time)


def _first_pass(
    reader: LogReader, spool: ColumnSpool, report: Reporter, friction: JointFriction | None
) -> StepStats:
    """Parses and checks every row, storing the columns (u less the friction
    model's torque, if one is given) and t's steps."""
    stats = StepStats()
    progress = report.progress(f"reading {reader.name}")
    for chunk in reader.chunks():
        stats.add(chunk.t)
        if friction is not None:
            chunk.u[:] -= friction.torque(chunk.dtheta)
        spool.append(chunk.data)
        fraction = reader.bytes_read / reader.size if reader.size else None
        progress.update(fraction, f"({reader.rows} rows)")
    progress.done(f"({reader.rows} rows)")
    return stats


def _observer(arm: ndo.Arm, settings: ObserverSettings, sample_time: SampleTime) -> ndo.Observer:
    """The observer at the log's h. A problem with h names the log (or --dt);
    one with a setting names the setting's source."""
    try:
        return ndo.Observer(arm, settings.c.value, sample_time.h, **settings.arguments())
    except ndo.NdoError as err:
        mapped = _at_source(err, settings, sample_time)
        if mapped is err:
            raise
        raise mapped from err


def _at_source(
    err: ndo.NdoError, settings: ObserverSettings, sample_time: SampleTime
) -> ndo.NdoError:
    """An observer's refusal, reported where the refused value came from: the log's h (or
    --dt), a flag or the arm file; unchanged if it came from none of them."""
    if err.argument == "dt":
        return sample_time.error(err)
    setting = settings.for_argument(err.argument)
    return err if setting is None else setting.error(err)


def _tuned(
    arm: ndo.Arm,
    settings: ObserverSettings,
    sample_time: SampleTime,
    spool: ColumnSpool,
    filt: ndo.VelocityFilter | None,
    report: Reporter,
) -> ndo.Observer:
    """The observer ndo.auto picks on the whole log (the Kalman filter alone for
    --observer kalman), with the guard; what it picked and why goes to the report."""
    chunks = list(spool.chunks(CHUNK_ROWS))
    theta, dtheta, u, t = (
        np.concatenate([getattr(c, name) for c in chunks]) for name in ("theta", "dtheta", "u", "t")
    )
    if filt is not None:
        dtheta = filt.run(dtheta)
    kalman = settings.observer.value == "kalman"
    families = ndo.auto.KALMAN_FAMILIES if kalman else ndo.auto.FAMILIES
    try:
        choice = ndo.choose_observer(
            arm,
            theta,
            dtheta,
            u,
            sample_time.h,
            periods=sample_time.steps(t, None),
            families=families,
        )
        observer = choice.build(arm, sample_time.h, **settings.guard())
    except ndo.NdoError as err:
        mapped = _at_source(err, settings, sample_time)
        if mapped is err:
            raise
        raise mapped from err
    for line in choice.explain().splitlines():
        report.note(line)
    return observer


def _filter(spec: FilterSpec | None, sample_time: SampleTime) -> ndo.VelocityFilter | None:
    if spec is None:
        return None
    try:
        return ndo.VelocityFilter(spec.kind, spec.cutoff_hz, sample_time.h)
    except ndo.NdoError as err:
        raise OptionError(
            f"--filter {spec.text}: {err} (at the sample time h = {number(sample_time.h)} s)"
        ) from err


def _warnings(
    observer: ndo.Observer, settings: ObserverSettings, sample_time: SampleTime
) -> list[str]:
    found = sample_time.warnings()
    lambda_h = observer.max_error_gain_eigenvalue * sample_time.h
    if lambda_h > LAMBDA_H_WARNING:
        found.append(
            f"λ(L)·h = {number(lambda_h, 3)} at {settings.c} and h = {number(sample_time.h, 6)} s, "
            f"far beyond what the data can support (the observer then just differences the "
            f"data): lower c or check t's units"
        )
    return found


def _row_error(
    err: ndo.NdoError, chunk: Chunk, reader: LogReader, settings: ObserverSettings, h: float
) -> FileError:
    """A row the observer rejected, at the line and column of the bad value."""
    assert err.row is not None
    row = chunk.first_row + err.row
    message = str(err).removeprefix(f"row {err.row}: ")
    argument, joint = err.argument, err.joint
    if argument in ("theta", "dtheta") and joint is not None:
        line, column = line_of(row), reader.column_of(f"{argument}{joint + 1}")
    elif argument == "u" and joint is not None:
        # Row k is stepped with the input of row k − 1, which acted over the
        # period that just ended: that is the value to look at.
        line, column = line_of(row - 1), reader.column_of(f"u{joint + 1}")
    elif argument in ("dt", "method"):
        line, column = line_of(row), reader.column_of("t")
    else:
        line, column = line_of(row), None
    limit = _configured_limit(err, settings)
    if limit is not None and err.value is not None:
        if argument == "dt":
            message = (
                f"t steps by {number(err.value, 6)} s here, more than {number(limit.value)} "
                f"times away from the nominal h = {number(h, 6)} s: row rejected"
            )
        elif column is not None:
            name = reader.names[column - 1]
            message = f"{name} = {number(err.value)} is beyond {limit}: row rejected"
        message += (
            f" ({limit.name} from {limit.origin}; --on-fault hold holds the estimate instead)"
        )
    return FileError(reader.name, line, column, message)


def _configured_limit(err: ndo.NdoError, settings: ObserverSettings) -> Setting | None:
    """The guard setting that rejected a row, if it was one (a value can also
    be refused for being too large for the arithmetic, at a fixed limit)."""
    setting = settings.for_argument(_LIMIT_OF.get(err.argument or ""))
    if setting is None or setting.value is None or err.limit is None:
        return None
    if err.argument == "dt":
        return setting
    if err.joint is not None and setting.value[err.joint] == err.limit:
        return setting
    return None

"""The `ndo` command line: `ndo paper`, `ndo estimate`, `ndo certify`,
`ndo simulate`, `ndo excite`. Exit status 0 on success, 2 on bad input or an output that
cannot be written, 130 on SIGINT, 143 on SIGTERM and 141 when the reader of
stdout has gone; in every case but success nothing is written."""

from __future__ import annotations

import argparse
import io
import math
import os
import shutil
import sys
import tempfile
from contextlib import ExitStack
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

import ndo
from ndo.errors import FileError, OptionError, OutputError
from ndo.human import number
from ndo.joints import joint_count, joints_text, numbered, parse_numbers, per_joint
from ndo.output import STDOUT, OutputTarget
from ndo.signals import EXIT_SIGINT, EXIT_SIGPIPE, EXIT_SIGTERM, Terminated, terminate_as_exception

if TYPE_CHECKING:
    from ndo.armfile import ArmFile

EXAMPLES = {
    "paper": "example:\n  ndo paper --out ndo-paper",
    "estimate": (
        "examples:\n"
        "  ndo estimate log.csv --arm arm.toml -o friction.csv\n"
        "  ndo estimate log.csv --arm arm.toml --c 5 --filter butterworth:30 > friction.csv\n"
        "  ndo estimate - --arm arm.toml --u-max 20,10 --on-fault hold -o - < log.csv\n"
        "  ndo estimate log3.csv --arm three_joint.toml -o d_hat.csv   # a 3-joint [serial] arm\n\n"
        "LOG.csv (- for stdin) has a header with at least t and, per joint i of the arm,\n"
        "theta<i>, dtheta<i> and u<i> (s, rad, rad/s, input units; t, theta1, theta2,\n"
        "dtheta1, dtheta2, u1, u2 for a two-link arm); row k's u is the input applied\n"
        "from t_k to t_{k+1}. The output has columns t, d1_hat, d2_hat, ..., one per\n"
        "joint, one row per input row, in the convention J θ̈ + G = u + d (friction is\n"
        "negative when θ̇ > 0). --u-max and --dtheta-max take one value for every joint\n"
        "or one per joint.\n"
        "Without --c or [observer] c the gain is c = 50 (the paper's simulation).\n\n"
        "t is uniform if every step is within a relative 1e-6 of the mean step; then\n"
        "every row uses that h. Otherwise every row uses its own step and the nominal\n"
        "h is the median of the first 65536 steps. --dt H forces h for every row.\n"
        "The guard (--u-max, --dtheta-max, --dt-ratio-max, or the same keys in\n"
        "[observer]) rejects implausible rows: an error at the row's line and column\n"
        "with --on-fault raise (the default), a held estimate with --on-fault hold.\n"
        "A summary of accepted, rejected and held rows and of t's steps ends the run."
    ),
    "compare": (
        "examples:\n"
        "  ndo compare log.csv --urdf ur5.urdf\n"
        "  ndo compare sim.csv --arm arm.toml --c 5,50 --figure compare.png -o table.md\n\n"
        "Every observer (Chen's, the momentum observer, the Kalman filter) runs over the\n"
        "log at the gains --observer auto picks for it, and Chen's and the momentum\n"
        "observer at each --c. The table gives, per joint, RMS(d - d_hat) when the log\n"
        "has truth columns d1, d2, ... (ndo simulate writes them), else the truth-free\n"
        "prediction error auto ranks them by.\n"
    ),
    "identify": (
        "examples:\n"
        "  ndo identify excitation.csv --urdf ur5.urdf -o ur5_identified.toml\n"
        "  ndo identify log.csv --arm arm.toml --window 0.1 -o identified.toml\n"
        "  ndo estimate other.csv --arm identified.toml --subtract-friction -o contact.csv\n\n"
        "LOG.csv is in the format ndo estimate reads (t, theta<i>, dtheta<i>, u<i>),\n"
        "recorded in free motion along a rich trajectory (ndo excite designs one). Each\n"
        "window of --window seconds gives one equation per joint,\n"
        "P(t_b) - P(t_a) + integral(beta + F) dt = integral(u) dt, linear in the\n"
        "parameters (P = M(q) dtheta, beta = g - C^T dtheta, F the friction). The\n"
        "identified file keeps the prior's kinematics and limits and adds [friction]."
    ),
    "detect": (
        "examples:\n"
        "  ndo detect run.csv --urdf panda.urdf --tip panda_hand --calibrate free.csv "
        "--events events.csv\n"
        "  ndo detect run.csv --arm identified.toml --thresholds 5,5,4,4,2,2,1 "
        "--events events.csv -o tau.csv --frame panda_link7\n\n"
        "EVENTS.csv has one row per contact: start, end (s, the log's t), peak (the largest\n"
        "|tau_ext|, N·m), joints (over threshold, 1-based, space-separated) and link (the\n"
        "URDF link of the last joint over threshold: the contact is on it or beyond it)."
    ),
    "noise": (
        "examples:\n"
        "  ndo noise log.csv --arm arm.toml\n"
        "  ndo noise ur5.csv --urdf ur5.urdf\n\n"
        "Prints, per joint, the standard deviation of the measured velocity's noise,\n"
        "estimated from the log's own dtheta columns (their third differences, checked\n"
        "against the fourth; docs/theory.md §12), and how sure it is: white noise with\n"
        "its standard error, or only an upper bound when the motion is still in the\n"
        "differences. t must step uniformly."
    ),
    "certify": (
        "examples:\n"
        "  ndo certify --arm arm.toml --dtheta2-max 3 --c 50\n"
        "  ndo certify --arm arm.toml --dtheta2-max 3 --rate 100"
    ),
    "simulate": (
        "examples:\n"
        "  ndo simulate -o sim.csv --duration 4 --compensation\n"
        "  ndo simulate -o sim.csv --noise 0.05 --filter butterworth:20 --c 1 --figure sim.png\n"
        "  ndo simulate -o sim.csv --load 2.0:0.1,0.0   # a 0.1 N·m load on link 1 from t = 2 s\n"
        "  ndo simulate -o sim.csv --arm three_joint.toml --load 1:0.5,-1,0.3 --noise 0.01\n"
        "  ndo excite --arm arm.toml --coefficients exc.toml -o exc.csv\n"
        "  ndo simulate --arm arm.toml --excitation exc.toml --duration 30 -o sim.csv\n\n"
        "The CSV is in the format ndo estimate reads, with the true disturbance\n"
        "(d1, d2, ...), the estimate (d1_hat, d2_hat, ...) and the references as extra\n"
        "columns, one of each per joint. --amplitude, --period, --noise and --load's\n"
        "torque take one value for every joint or one per joint (V1,V2,... or, but for\n"
        "--load, V1 V2 ...). The default reference alternates the two-link arm's square\n"
        "waves (0.5 rad every 4 s, 0.3 rad every 3 s) over the joints; --excitation\n"
        "follows an excitation instead, from its starting state, for a log to identify\n"
        "(ndo identify). The paper's friction is the default on a two-link arm; a serial\n"
        "arm has none."
    ),
    "excite": (
        "examples:\n"
        "  ndo excite --arm three_joint.toml -o excitation.csv\n"
        "  ndo excite --urdf ur5.urdf --period 8 --harmonics 4 --ddtheta-max 5 -o exc.csv "
        "--coefficients exc.toml\n\n"
        "Designs a periodic excitation for identification (a Fourier series per joint,\n"
        "Swevers et al. 1997; docs/identification.md) that minimizes the condition number\n"
        "of the base regressor, columns scaled to unit norm, within the joint limits:\n"
        "the arm's where it has them (less --margin), else ±pi/2 rad, pi rad/s and 10\n"
        "rad/s² (every joint's acceleration unless --ddtheta-max). The CSV has columns t,\n"
        "theta<i>_ref, dtheta<i>_ref and ddtheta<i>_ref, one row every --dt from 0 to\n"
        "--periods periods inclusive; it starts and ends at rest at its first row's\n"
        "position, so move the arm there first. The condition number and how much of\n"
        "each limit is used go to stderr."
    ),
}


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return v


def _non_negative(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(v) and v >= 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return v


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _numbers(text: str) -> tuple[float, ...]:
    """U for every joint, or U1,U2,... one per joint; inf for no limit. How
    many values the arm needs is checked once the arm is known."""
    try:
        return parse_numbers(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _positive_numbers(text: str) -> tuple[float, ...]:
    values = _numbers(text)
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: every value must be a finite number > 0")
    return values


def _non_negative_numbers(text: str) -> tuple[float, ...]:
    values = _numbers(text)
    if not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: every value must be a finite number >= 0")
    return values


def _whole_number(text: str, least: int) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < least:
        raise argparse.ArgumentTypeError(f"{text!r} must be at least {least}")
    return n


def _count(text: str) -> int:
    return _whole_number(text, 1)


def _non_negative_count(text: str) -> int:
    return _whole_number(text, 0)


def _filter(text: str):
    from ndo.estimate import FilterSpec

    try:
        return FilterSpec.parse(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


@dataclass(frozen=True)
class LoadSpec:
    """--load START[:END]:TAU[,TAU2,...]: a load torque, one for every joint
    or one per joint, from START to END (inf: to the end)."""

    start: float
    end: float
    torque: tuple[float, ...]
    text: str  # as given

    def step(self, n: int) -> ndo.LoadStep:
        """The load on an n-joint arm."""
        try:
            return ndo.LoadStep(per_joint(self.torque, n), start=self.start, end=self.end)
        except (ValueError, ndo.NdoError) as err:
            raise OptionError(f"--load {self.text}: {err}") from None


def _load(text: str) -> LoadSpec:
    """START:TAU[,TAU2,...] or START:END:TAU[,TAU2,...]."""
    parts = text.split(":")
    try:
        torque = tuple(float(x) for x in parts[-1].split(","))
        times = [float(x) for x in parts[:-1]]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--load {text!r}: expected START[:END]:TAU[,TAU2,...] (numbers)"
        ) from None
    if len(times) not in (1, 2):
        raise argparse.ArgumentTypeError(f"--load {text!r}: expected START[:END]:TAU[,TAU2,...]")
    end = times[1] if len(times) == 2 else math.inf
    return LoadSpec(times[0], end, torque, text)


def _paper(args: argparse.Namespace) -> int:
    from ndo import paper

    out_dir = args.out
    _make_directory(out_dir)
    # Everything is made in a scratch directory first; then each file is put
    # in place atomically, so that a failure leaves no partial file in DIR.
    with tempfile.TemporaryDirectory(prefix="ndo-paper-") as scratch:
        metrics = paper.run(scratch, stdout=io.StringIO())
        names = sorted(os.listdir(scratch))
        with ExitStack() as stack:
            targets = [
                stack.enter_context(OutputTarget(os.path.join(out_dir, name), option="--out"))
                for name in names
            ]
            for name, target in zip(names, targets, strict=True):
                with open(os.path.join(scratch, name), "rb") as staged:
                    shutil.copyfileobj(staged, target.file)
            for target in targets:
                target.commit()
    paper.print_table(metrics, sys.stdout)
    sys.stdout.write(f"\nmetrics: {os.path.join(out_dir, 'metrics.json')}\n")
    return 0


def _make_directory(path: str) -> None:
    try:
        os.makedirs(path, exist_ok=True)
    except FileExistsError:
        raise OutputError(path, f"cannot write {path}: Not a directory") from None
    except OSError as err:
        raise OutputError(path, f"cannot write {path}: {err.strerror}") from err


def _arm_options(p: argparse.ArgumentParser, *, required: bool, arm_help: str) -> None:
    """--arm ARM.toml or --urdf ROBOT.urdf (with --base, --tip and --armature)."""
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("--arm", metavar="ARM.toml", help=arm_help)
    g.add_argument(
        "--urdf",
        metavar="ROBOT.urdf",
        help="a serial chain of a URDF file, fixed links merged (docs/urdf.md)",
    )
    p.add_argument("--base", metavar="LINK", help="with --urdf: the chain's base link")
    p.add_argument("--tip", metavar="LINK", help="with --urdf: the chain's tip link")
    p.add_argument(
        "--armature",
        type=_numbers,
        metavar="A[,A2,...]",
        help="with --urdf: reflected rotor inertia, one for every joint or one per joint",
    )


def _load_arm(args: argparse.Namespace) -> tuple[ArmFile, str]:
    """The arm of --arm or --urdf, and the file it came from."""
    from ndo import armfile

    if args.urdf is None:
        for flag in ("base", "tip", "armature"):
            if getattr(args, flag) is not None:
                raise OptionError(f"--{flag} needs --urdf")
        return armfile.load(args.arm), args.arm
    return armfile.from_urdf(args.urdf, args.base, args.tip, args.armature), args.urdf


def _estimate(args: argparse.Namespace) -> int:
    from ndo.estimate import estimate
    from ndo.progress import Reporter
    from ndo.settings import ObserverSettings

    arm_file, arm_path = _load_arm(args)
    settings = ObserverSettings.resolve(args, arm_file)
    settings.check(arm_file.arm)
    friction = None
    if args.subtract_friction:
        friction = arm_file.friction
        if friction is None:
            raise OptionError(
                f"--subtract-friction: {arm_path} has no [friction] table (ndo identify writes one)"
            )
    report = Reporter("estimate", quiet=args.quiet)
    inputs = [("input log", args.log), ("arm file", arm_path)]
    with OutputTarget(args.output or STDOUT, inputs=inputs) as output:
        result = estimate(
            args.log,
            arm_file.arm,
            settings,
            args.filter,
            output,
            report,
            forced_dt=args.dt,
            chunk_rows=args.chunk_rows,
            friction=friction,
        )
        output.commit()
    report.note(result.summary())
    if not output.is_stdout:
        report.note(f"wrote {result.rows} rows to {args.output}")
    return 0


def _identify(args: argparse.Namespace) -> int:
    import numpy as np

    from ndo.identification import IdentificationError, identify
    from ndo.identified_file import arm_file_text
    from ndo.logio import LogReader

    arm_file, arm_path = _load_arm(args)
    with LogReader(args.log, joints=joint_count(arm_file.arm)) as reader:
        chunks = list(reader.chunks())
        name = reader.name
    if not chunks:
        raise FileError(name, None, None, "no rows to identify from")
    data = np.vstack([c.data for c in chunks])
    whole = type(chunks[0])(0, data)
    try:
        result = identify(
            arm_file.arm,
            whole.theta,
            whole.dtheta,
            whole.u,
            t=whole.t,
            window=args.window,
            prior_friction=arm_file.friction,
        )
    except IdentificationError as err:
        raise FileError(name, None, None, str(err)) from None
    report = result.report()
    header = [
        f"identified by ndo identify from {name} with the prior {arm_path}",
        *report.splitlines(),
    ]
    with OutputTarget(args.output or STDOUT, inputs=[("input log", args.log)]) as output:
        output.write(arm_file_text(result, header))
        output.commit()
    if args.output not in (None, STDOUT) and not args.quiet:
        print(report, file=sys.stderr)
        print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _detect(args: argparse.Namespace) -> int:
    import numpy as np

    from ndo import detect
    from ndo.logio import format_rows

    arm_file, _ = _load_arm(args)
    arm = arm_file.arm
    n = joint_count(arm)
    if args.thresholds is not None and args.calibrate is not None:
        raise OptionError("--thresholds and --calibrate: give one")
    if args.false_alarms_per_hour is not None and args.calibrate is None:
        raise OptionError("--false-alarms-per-hour needs --calibrate FREE_LOG")
    friction, friction_text = detect.friction_for(arm, arm_file.friction, args.friction)
    observer_kind = args.observer
    c = args.c if args.c is not None else ndo.DEFAULT_C

    def make_observer(h: float) -> ndo.Observer:
        try:
            return ndo.Observer(arm, c, h, observer=observer_kind)
        except ndo.NdoError as err:
            raise OptionError(f"--c {c!r} (--observer {observer_kind}): {err}") from None

    log = detect.read_log(args.log, n)
    thresholds = None
    on = None
    if args.thresholds is not None:
        try:
            on = np.asarray(per_joint(args.thresholds, n))
        except ValueError as err:
            raise OptionError(f"--thresholds: {err}") from None
        how = "--thresholds"
    else:
        if args.calibrate is None:
            raise OptionError(
                "give --calibrate FREE_LOG (a log of the same arm without contact) or "
                "--thresholds T1,...,TN (N·m)"
            )
        free = detect.read_log(args.calibrate, n)
        rate = args.false_alarms_per_hour or detect.FALSE_ALARMS_PER_HOUR
        thresholds = detect.calibrated(make_observer, friction, free, rate, args.min_on)
        how = thresholds.describe()
    monitor = detect.monitor_for(
        make_observer(log.h), thresholds, on, friction, args.min_on, args.min_off
    )
    tau, events = monitor.run(log.t, log.theta, log.dtheta, log.u)
    if monitor.ongoing is not None:
        # Still in contact at the log's end: reported, ending at its last sample.
        events = [*events, monitor.ongoing]
    if not args.quiet:
        print(f"friction: {friction_text}", file=sys.stderr)
        print(f"observer: {observer_kind}, c = {c:g}; {how}", file=sys.stderr)
        print(f"{len(events)} contact(s) in {log.name}", file=sys.stderr)
    rows = ["start,end,peak,joints,link"]
    for e in events:
        joints = " ".join(str(j) for j in e.joints)
        rows.append(
            f"{e.start!r},{e.end!r},{e.peak!r},{joints},{detect.link_of(arm, e.distal_joint)}"
        )
    with OutputTarget(args.events, inputs=[("input log", args.log)]) as output:
        output.write("\n".join(rows) + "\n")
        output.commit()
    if args.output is not None:
        columns = ["t", *(f"tau{i + 1}" for i in range(n))]
        data = [log.t, *tau.T]
        if args.frame is not None:
            # A URDF link name, or k: the body joint k moves (1-based, like the columns).
            frame = int(args.frame) - 1 if args.frame.isdigit() else args.frame
            try:
                wrench = arm.wrench(log.theta, tau, frame)
            except ndo.NdoError as err:
                raise OptionError(f"--frame {args.frame}: {err}") from None
            columns += ["fx", "fy", "fz", "mx", "my", "mz"]
            data += list(np.asarray(wrench).T)
        with OutputTarget(args.output, inputs=[("input log", args.log)]) as output:
            output.write(",".join(columns) + "\n")
            output.write(format_rows(data))
            output.commit()
    return 0


def _noise(args: argparse.Namespace) -> int:
    import numpy as np

    from ndo.logio import LogReader
    from ndo.noise import noise_level

    arm_file, _ = _load_arm(args)
    with LogReader(args.log, joints=joint_count(arm_file.arm)) as reader:
        chunks = list(reader.chunks())
        name = reader.name
    if not chunks:
        raise FileError(name, None, None, "no rows: the noise needs at least 16")
    t = np.concatenate([c.t for c in chunks])
    steps = np.diff(t)
    if steps.size and np.ptp(steps) > 1e-3 * float(np.mean(steps)):
        raise FileError(
            name,
            None,
            None,
            f"t steps from {number(float(steps.min()), 6)} s to {number(float(steps.max()), 6)} "
            "s: the noise estimate needs a uniform sample time",
        )
    try:
        level = noise_level(np.vstack([c.dtheta for c in chunks]))
    except ValueError as err:
        raise FileError(
            name, None, None, str(err).replace("dtheta", "the dtheta columns", 1)
        ) from None
    print(level)
    return 0


def _compare(args: argparse.Namespace) -> int:

    from ndo.compare import compare
    from ndo.logio import LogReader

    arm_file, _ = _load_arm(args)
    n = joint_count(arm_file.arm)
    with LogReader(args.log, joints=n) as reader:
        chunks = list(reader.chunks())
        name, names = reader.name, reader.names
    if not chunks:
        raise FileError(name, None, None, "no rows to compare")
    t, theta, dtheta, u = (
        np.concatenate([getattr(c, k) for c in chunks]) for k in ("t", "theta", "dtheta", "u")
    )
    steps = np.diff(t)
    h = float(np.median(steps)) if steps.size else ndo.DEFAULT_DT
    uniform = steps.size == 0 or np.ptp(steps) <= 1e-6 * h
    periods = None if uniform else np.diff(t, prepend=t[0])
    truth = None
    wanted = numbered("d", n)
    if all(w in names for w in wanted) and args.log != "-":
        table = np.genfromtxt(args.log, delimiter=",", names=True)
        truth = np.column_stack([table[w] for w in wanted])
    gains = tuple(args.c) if args.c else ()
    result = compare(
        arm_file.arm, t, theta, dtheta, u, h, periods=periods, truth=truth, gains=gains
    )
    for line in result.choice.explain().splitlines():
        print(line, file=sys.stderr)
    text = result.table() + "\n"
    if args.output:
        with open(args.output, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    if args.figure:
        result.figure(args.figure)
    return 0


def _certify(args: argparse.Namespace) -> int:
    from ndo.settings import ObserverSettings

    spec, arm_path = _load_arm(args)
    arm = spec.arm
    if isinstance(arm, ndo.SerialArm):
        return _certify_region(args, spec, arm_path)
    _two_link_only(
        arm,
        arm_path,
        spec.arm_at,
        "the certificate is the paper's bound (eqs. 17, 23-29) for a two-link arm or the "
        "region certificate of a SerialArm",
    )
    w = args.dtheta2_max
    if w is None:
        raise OptionError("--dtheta2-max is required for a two-link arm (the bound on |dtheta2|)")
    if args.rate is not None:
        c = ndo.design_gain(arm, w, args.rate)
        print(f"designed gain for a V decay rate of {number(args.rate)} 1/s: c = {number(c, 6)}")
        cert = ndo.certificate(arm, c, w)
    else:
        setting = ObserverSettings.resolve(args, spec).c
        if setting.path is None and setting.flag is None:
            raise FileError(
                args.arm, None, None, "no gain: pass --c or --rate, or set [observer] c"
            )
        c = setting.value
        try:
            cert = ndo.certificate(arm, c, w)
        except ndo.NdoError as err:
            raise setting.error(err) from err
    g = lambda x: number(x, 6)  # noqa: E731
    print(f"arm: j1 = {g(arm.j1)}, j2 = {g(arm.j2)}, j3 = {g(arm.j3)}, x = {g(arm.x)}")
    print(f"|dtheta2| <= {number(w)} rad/s, c = {g(c)}")
    print(f"  c_min = |x| dtheta2_max          = {g(cert.c_min)}   (eq. 17: c must exceed it)")
    print(f"  q1 = c - c_min                    = {g(cert.q1)}   (eq. 27)")
    print(f"  q2 = max eig J̄(θ)                 = {g(cert.q2)}")
    print(f"  q3 = min eig J̄(θ)                 = {g(cert.q3)}")
    if cert.holds:
        print(f"  V decays at least at q1/q2        = {g(cert.rate)} 1/s   (eq. 29)")
        print(
            f"  ‖e‖ decays at least at q1/(2 q2)  = {g(cert.error_rate)} 1/s, "
            f"with overshoot sqrt(q2/q3) = {number(cert.error_overshoot, 4)}"
        )
        print("  the bound holds: the observer is globally exponentially stable")
    else:
        print(
            "  the bound does NOT hold: c <= |x| dtheta2_max, no guarantee "
            "(the observer may still work, only slower; the paper's arm used c = 1)"
        )
    return 0


def _certify_region(args: argparse.Namespace, spec: ArmFile, arm_path: str) -> int:
    """ndo certify on a SerialArm: the region certificate of Y = c·I."""
    from ndo.settings import ObserverSettings

    arm = spec.arm
    n = arm.dof
    box = None
    if args.dtheta_max is not None:
        try:
            box = per_joint(args.dtheta_max, n)
        except ValueError as err:
            raise OptionError(f"--dtheta-max: {err}") from None
    try:
        if args.rate is not None:
            c_bound, c_sampled = ndo.gain_for_rate(arm, args.rate, box)
            print(
                f"designed gain for a V decay rate of {number(args.rate)} 1/s: "
                f"c = {number(c_bound, 6)} (rigorous), {number(c_sampled, 6)} (sampled)"
            )
            c = c_bound
        else:
            setting = ObserverSettings.resolve(args, spec).c
            if setting.path is None and setting.flag is None:
                raise FileError(
                    arm_path, None, None, "no gain: pass --c or --rate, or set [observer] c"
                )
            c = setting.value
        cert = ndo.region_certificate(arm, box, c=c)
    except ndo.NdoError as err:
        if err.argument == "dtheta_max":
            raise OptionError(f"--dtheta-max: {err}") from None
        raise
    g = lambda x: number(x, 6)  # noqa: E731
    names = arm.joint_names or [f"joint {i + 1}" for i in range(n)]
    print(f"arm: {n} joints ({', '.join(names)}), Y = c·I with c = {g(c)}")
    print(f"|dtheta_i| <= {', '.join(number(v) for v in cert.dtheta_max)} rad/s, within the limits")
    print(f"  {'':34} {'bound (every state)':>20} {'sampled (worst seen)':>21}")
    rows = [
        ("sup λmax(M)", cert.inertia_max_bound, cert.inertia_max_sampled),
        ("sup |λ(Ṁ)|", cert.inertia_rate_max_bound, cert.inertia_rate_max_sampled),
        (
            "c_min = sup λmax(Ṁ) / 2",
            cert.inertia_rate_max_bound / 2,
            cert.inertia_rate_max_sampled / 2,
        ),
        ("inf λmin(W + Wᵀ − Wᵀ Ṁ W)", cert.margin_bound, cert.margin_sampled),
        ("V decays at, 1/s", cert.rate_bound, cert.rate_sampled),
    ]
    for label, bound, sampled in rows:
        print(f"  {label:34} {g(bound):>20} {g(sampled):>21}")
    if cert.holds:
        print("  the bound holds: V decays at every state of the region (docs/theory.md §10)")
    elif cert.holds_sampled:
        print(
            "  the bound does NOT hold; V decays at every sampled state, which is evidence, "
            "not a proof (the rigorous bound is loose: it assumes every link at its worst)"
        )
    else:
        print("  V grows at some sampled state: raise c (try --rate 0 for the smallest c)")
    return 0


def simulation_columns(n: int) -> list[str]:
    """The columns of ndo simulate's CSV for an n-joint arm: the log ndo
    estimate reads, then the truth."""
    log = ["t", *numbered("theta", n), *numbered("dtheta", n), *numbered("u", n)]
    truth = [*numbered("d", n), *numbered("d", n, "_hat")]
    return [*log, *truth, *numbered("theta", n, "_ref"), *numbered("dtheta", n, "_true")]


#: ndo simulate's run length without --duration or --excitation, s.
DEFAULT_DURATION = 8.0

#: The default reference of ndo simulate: a square wave per joint, amplitude
#: (rad) and period (s), for the two joints of the paper's arm.
DEFAULT_AMPLITUDE = (0.5, 0.3)
DEFAULT_PERIOD = (4.0, 3.0)


def default_reference(values: tuple[float, ...], n: int) -> tuple[float, ...]:
    """The default amplitudes or periods for n joints: the two-link arm's,
    alternating over the joints, as ndo.simulate's default reference."""
    return tuple(values[i % len(values)] for i in range(n))


def _flat(given: list[tuple[float, ...]] | None) -> tuple[float, ...] | None:
    """An option's values, given as V1 V2 ..., V1,V2,... or both."""
    return None if given is None else tuple(v for group in given for v in group)


#: --friction's models; the paper's values (eqs. 31-34) are for two joints.
FRICTIONS = ("revised", "coulomb-viscous", "none")


def _friction(kind: str | None, arm: ndo.Arm, n: int) -> ndo.CoulombViscous | ndo.RevisedFriction:
    """The plant's friction: by default the paper's revised model on its
    two-link arm and none on other arms, as ndo.simulate's default."""
    if kind is None:
        kind = "revised" if isinstance(arm, ndo.TwoLinkArm) else "none"
    if kind == "none":
        return ndo.CoulombViscous((0.0,) * n, (0.0,) * n)
    if n != 2:
        raise OptionError(
            f"--friction {kind}: the paper's friction (eqs. 31-34) has values for two joints; "
            f"this arm has {joints_text(n)} (without --friction it has none)"
        )
    return ndo.RevisedFriction.paper() if kind == "revised" else ndo.CoulombViscous.paper()


def _two_link_only(
    arm: ndo.Arm, path: str, where: tuple[int | None, int | None], what: str
) -> None:
    """Refuses an arm that is not a two-link arm, for what only those have."""
    if not isinstance(arm, ndo.TwoLinkArm):
        raise FileError(path, *where, f"{what}; this arm has {joints_text(joint_count(arm))}")


def _per_joint_option(
    option: str, given: tuple[float, ...] | None, default: tuple[float, ...], n: int
) -> tuple[float, ...]:
    """A per-joint option's values for an n-joint arm (its default if not given)."""
    values = default if given is None else given
    try:
        return per_joint(values, n)
    except ValueError as err:
        source = "" if given is not None else " (the default)"
        text = " ".join(number(v) for v in values)
        raise OptionError(f"{option} {text}{source}: {err}") from None


def _two_outputs(
    stack: ExitStack,
    output: str | None,
    option: str,
    second: str | None,
    inputs: list[tuple[str, str]],
) -> tuple[OutputTarget, OutputTarget | None]:
    """-o's target (stdout by default) and the optional second output's,
    staged on the stack."""
    first = stack.enter_context(OutputTarget(output or STDOUT, inputs=inputs))
    if not second:
        return first, None
    return first, stack.enter_context(OutputTarget(second, option=option, inputs=inputs))


def _excitation_reference(
    args: argparse.Namespace, n: int
) -> tuple[list[ndo.Fourier], tuple[float, ...], tuple[float, ...], float]:
    """--excitation's references, one ndo.Fourier per joint, the state the
    run starts in and the period. The start is the trajectory's own state at
    t = 0 (at rest, for a design of ndo excite), so that it is followed from
    the first sample instead of being reached through a transient."""
    from ndo.excitation import FourierTrajectory

    path = args.excitation
    clash = [flag for flag in ("amplitude", "period") if getattr(args, flag) is not None]
    if clash:
        given = " and ".join(f"--{flag}" for flag in clash)
        raise OptionError(
            f"--excitation {path}: the references are the excitation's; {given} set the "
            "square waves, which it replaces"
        )
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise OptionError(f"--excitation {path}: cannot read it: {reason}") from None
    try:
        trajectory = FourierTrajectory.from_toml(text)
    except ValueError as err:  # tomllib.TOMLDecodeError is one
        raise OptionError(
            f"--excitation {path}: {err} (expected the [excitation] table that "
            "ndo excite --coefficients writes)"
        ) from None
    if trajectory.dof != n:
        raise OptionError(
            f"--excitation {path}: the excitation has {joints_text(trajectory.dof)} but the "
            f"arm has {joints_text(n)}"
        )
    try:
        reference = trajectory.references()
    except ndo.ParameterError as err:
        raise OptionError(f"--excitation {path}: {err}") from None
    q, dq, _ = trajectory.at(0.0)
    return reference, tuple(q[0].tolist()), tuple(dq[0].tolist()), trajectory.period


def _simulate(args: argparse.Namespace) -> int:
    from ndo.logio import format_rows

    arm: ndo.Arm = ndo.TwoLinkArm.default()
    inputs = []
    c, method = args.c, args.method
    settings = None
    if any(getattr(args, flag) is not None for flag in ("arm", "urdf", "base", "tip", "armature")):
        from ndo.settings import ObserverSettings

        spec, arm_path = _load_arm(args)
        arm = spec.arm
        inputs.append(("arm file", arm_path))
        # The flags override the file's [observer] c and method, as for ndo
        # estimate (its guard keys are for logs; a simulation has no faults).
        settings = ObserverSettings.resolve(args, spec)
        if not settings.is_chen:
            raise OptionError(
                f"{settings.observer.origin}: observer {settings.observer.value!r}: ndo simulate "
                "runs Chen's observer; the others run on logs (ndo estimate) and in Python "
                "(ndo.simulate(observer=ndo.Observer(..., observer='momentum')))"
            )
        c, method = settings.c.value, settings.method.value
    n = joint_count(arm)
    if args.excitation is not None:
        reference, theta0, dtheta0, cycle = _excitation_reference(args, n)
        inputs.append(("excitation file", args.excitation))
        # One whole period unless told: the log then covers the design.
        duration = cycle if args.duration is None else args.duration
    else:
        amplitude = _per_joint_option(
            "--amplitude", _flat(args.amplitude), default_reference(DEFAULT_AMPLITUDE, n), n
        )
        period = _per_joint_option(
            "--period", _flat(args.period), default_reference(DEFAULT_PERIOD, n), n
        )
        reference = [ndo.Square(a, p) for a, p in zip(amplitude, period, strict=True)]
        theta0 = dtheta0 = None
        duration = DEFAULT_DURATION if args.duration is None else args.duration
    noise = _per_joint_option("--noise", _flat(args.noise), (0.0,), n)
    load = args.load.step(n) if args.load is not None else None
    friction = _friction(args.friction, arm, n)
    plotting, figure_format = _figure_support(args) if args.figure else (None, "png")
    vf = (args.filter.kind, args.filter.cutoff_hz) if args.filter else None
    with ExitStack() as stack:
        # Both outputs are staged before the run, so that a bad path is
        # reported at once, and committed together once both are complete.
        csv, figure = _two_outputs(stack, args.output, "--figure", args.figure, inputs)
        try:
            sim = ndo.simulate(
                arm,
                friction=friction,
                c=c,
                method=method,
                compensation=args.compensation,
                dt=args.dt,
                plant_dt=args.plant_dt,
                duration=duration,
                load=load,
                velocity_noise=noise,
                seed=args.seed,
                velocity_filter=vf,
                reference=reference,
                theta0=theta0,
                dtheta0=dtheta0,
            )
        except ndo.NdoError as err:
            setting = settings.for_argument(err.argument) if settings else None
            if setting is None:
                raise
            raise setting.error(err) from err
        csv.write(",".join(simulation_columns(n)) + "\n")
        cols = [sim.t]
        for array in (sim.theta, sim.dtheta_measured, sim.u, sim.d, sim.d_hat):
            cols += list(array.T)
        for array in (sim.theta_ref, sim.dtheta):
            cols += list(array.T)
        csv.write(format_rows(cols))
        if figure is not None:
            _render_figure(plotting, sim, figure, figure_format)
            figure.commit()
        csv.commit()
    late = sim.t >= 0.5
    rms = np.sqrt(((sim.d - sim.d_hat)[late] ** 2).mean(axis=0)) if late.any() else np.zeros(n)
    sys.stderr.write(
        f"ndo simulate: {len(sim.t)} samples; RMS d - d̂ after 0.5 s: "
        f"{', '.join(number(r, 3) for r in rms)} N·m\n"
    )
    return 0


#: ValueError's subject in ndo.excitation → the option that set it.
_EXCITE_OPTIONS = {
    "period": "--period",
    "harmonics": "--harmonics",
    "margin": "--margin",
    "velocity_limits": "--dtheta-max",
    "acceleration_limits": "--ddtheta-max",
}
#: Fewest samples of --dt per cycle of the highest harmonic.
SAMPLES_PER_CYCLE = 10


def excitation_columns(n: int) -> list[str]:
    """The columns of ndo excite's CSV for an n-joint arm."""
    return [
        "t",
        *numbered("theta", n, "_ref"),
        *numbered("dtheta", n, "_ref"),
        *numbered("ddtheta", n, "_ref"),
    ]


def _excite(args: argparse.Namespace) -> int:
    from ndo.excitation import DEFAULT_ITERATIONS, design_excitation
    from ndo.logio import format_rows

    spec, arm_path = _load_arm(args)
    n = joint_count(spec.arm)
    finest = args.period / (SAMPLES_PER_CYCLE * args.harmonics)
    if args.dt > finest:
        raise OptionError(
            f"--dt {number(args.dt)}: at most {number(finest, 4)} s, {SAMPLES_PER_CYCLE} samples "
            f"per cycle of the highest harmonic ({args.harmonics} in {number(args.period)} s)"
        )
    given = {"--dtheta-max": args.dtheta_max, "--ddtheta-max": args.ddtheta_max}
    limits = {k: None if v is None else _per_joint_option(k, v, v, n) for k, v in given.items()}
    inputs = [("arm file", arm_path)]
    with ExitStack() as stack:
        # Both outputs are checked before the (seconds-long) design.
        csv, toml = _two_outputs(stack, args.output, "--coefficients", args.coefficients, inputs)
        try:
            design = design_excitation(
                spec.arm,
                period=args.period,
                harmonics=args.harmonics,
                velocity_limits=limits["--dtheta-max"],
                acceleration_limits=limits["--ddtheta-max"],
                margin=args.margin,
                seed=args.seed,
                iterations=DEFAULT_ITERATIONS if args.iterations is None else args.iterations,
            )
        except ValueError as err:
            # ndo.excitation says "name = value: problem"; the user gave the option.
            subject, _, problem = str(err).partition(": ")
            subject = subject.partition(" = ")[0]
            if subject not in _EXCITE_OPTIONS:
                raise
            option = _EXCITE_OPTIONS[subject]
            value = getattr(args, option.lstrip("-").replace("-", "_"))
            text = ",".join(number(v) for v in value) if isinstance(value, tuple) else value
            raise OptionError(f"{option} {text}: {problem}") from None
        t, q, dq, ddq = design.trajectory.samples(args.dt, args.periods)
        csv.write(",".join(excitation_columns(n)) + "\n")
        csv.write(format_rows([t, *q.T, *dq.T, *ddq.T]))
        if toml is not None:
            toml.write(design.trajectory.to_toml())
            toml.commit()
        csv.commit()
    sys.stderr.write(design.report() + "\n")
    return 0


def _figure_support(args: argparse.Namespace) -> tuple[Any, str]:
    """The plotting module and the figure's format, or an error before any
    work is done: matplotlib missing, an unknown format, -o and --figure the same."""
    try:
        from ndo import plotting
    except ImportError:
        raise OptionError(
            f"--figure {args.figure}: matplotlib is not installed; pip install 'ndo[plot]'"
        ) from None
    from matplotlib.figure import Figure

    extension = os.path.splitext(args.figure)[1].lstrip(".").lower()
    figure_format = extension or "png"
    supported = Figure().canvas.get_supported_filetypes()
    if figure_format not in supported:
        raise OptionError(
            f"--figure {args.figure}: matplotlib cannot write .{figure_format} files "
            f"(it writes {', '.join('.' + k for k in sorted(supported))})"
        )
    output = args.output or STDOUT
    if STDOUT == output == args.figure:
        raise OptionError("-o and --figure cannot both write to stdout")
    if STDOUT not in (output, args.figure) and _same_path(output, args.figure):
        raise OptionError(f"-o {output} and --figure {args.figure} are the same file")
    return plotting, figure_format


def _same_path(a: str, b: str) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _render_figure(plotting: Any, sim: ndo.SimResult, target: OutputTarget, fmt: str) -> None:
    import matplotlib

    try:
        # A plain Figure, never pyplot: saving it needs no backend, so the
        # command writes figures headless without selecting one.
        fig = plotting.simulation(sim)
        with matplotlib.rc_context(plotting.STYLE):
            fig.savefig(target.file, format=fmt)
    except OSError as err:
        raise OutputError(target.path, f"cannot write {target.path}: {err.strerror}") from err
    except (ValueError, RuntimeError) as err:
        raise OutputError(target.path, f"cannot write {target.path}: {err}") from err


def _demo(args: argparse.Namespace) -> int:
    arm = ndo.TwoLinkArm.default()
    for compensation in (False, True):
        sim = ndo.simulate(arm, duration=args.duration, compensation=compensation)
        rms, _ = ndo.estimate_error(sim.t, sim.d, sim.d_hat, t0=0.5)
        peak = np.abs(sim.d).max(axis=0)
        label = "with" if compensation else "without"
        print(f"{label} feed-forward compensation:")
        for i in range(len(peak)):
            print(
                f"  link {i + 1}: RMS estimation error {number(rms[i], 3)} N·m "
                f"= {100 * rms[i] / peak[i]:.2f} % of the peak friction"
            )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ndo",
        description="Nonlinear disturbance observer for robot arms (Chen et al., IEEE TIE 2000): "
        "unknown joint torques from angles, velocities and inputs.",
        epilog="Run 'ndo COMMAND --help' for each command's options and an example.",
    )
    parser.add_argument("--version", action="version", version=f"ndo {ndo.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    fmt = argparse.RawDescriptionHelpFormatter

    p = sub.add_parser(
        "paper",
        help="reproduce the paper's Section IV: figures and metrics",
        description="Reproduce the paper's Section IV in simulation on the default "
        "arm: Figs. 3-6, Figs. 8-11 and a comparison of the discretizations. Writes "
        "PNG figures (with matplotlib) and metrics.json, and prints a table.",
        epilog=EXAMPLES["paper"],
        formatter_class=fmt,
    )
    p.add_argument("--out", default="ndo-paper", help="output directory (default ndo-paper)")
    p.set_defaults(func=_paper)

    p = sub.add_parser(
        "estimate",
        help="estimate the disturbance over a recorded log",
        description="Run the observer over LOG.csv and write t, d1_hat, d2_hat, ... "
        "(one per joint).",
        epilog=EXAMPLES["estimate"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv", help="the log; - reads stdin")
    _arm_options(p, required=True, arm_help="the arm model ([arm], [links] or [serial])")
    p.add_argument(
        "--observer",
        choices=("chen", "momentum", "kalman", "auto"),
        help="chen (the default: Chen's NDO, p = Y dtheta), momentum (p = c M(q) dtheta: "
        "the error decays as exp(-c t) at any velocity), kalman (the disturbance Kalman "
        "filter, told the log's velocity noise, its disturbance rate per joint tuned on the "
        "log), or auto (every observer tuned on the log, the best kept; it prints what it "
        "picked and why). kalman and auto take no --c or --method",
    )
    p.add_argument("--c", type=_positive, help="observer gain (overrides [observer] c)")
    p.add_argument("--method", choices=ndo.METHODS, help="Chen's discretization")
    p.add_argument(
        "--subtract-friction",
        action="store_true",
        help="take the --arm file's [friction] model F(dtheta) out of the input (u - F, "
        "which is what the arm feels once friction is paid): d_hat is then what the "
        "friction model does not explain (contact, payload, model error)",
    )
    p.add_argument(
        "--filter",
        type=_filter,
        default=None,
        metavar="KIND[:HZ]",
        help="velocity filter before the NDO: none, lowpass:HZ or butterworth:HZ",
    )
    p.add_argument(
        "--dt",
        type=_positive,
        metavar="H",
        help="force the sample time, s, for every row (t is still checked)",
    )
    p.add_argument(
        "--u-max",
        type=_numbers,
        metavar="U[,U2,...]",
        help="reject a row with |u_i| above this (one for every joint, or one per joint; "
        "inf: none)",
    )
    p.add_argument(
        "--dtheta-max",
        type=_numbers,
        metavar="W[,W2,...]",
        help="reject a row with |dtheta_i| above this, rad/s (one for every joint, or one per "
        "joint; inf: none)",
    )
    p.add_argument(
        "--dt-ratio-max",
        type=_number,
        metavar="R",
        help="reject a step more than R (> 1) times away from the nominal h",
    )
    p.add_argument(
        "--on-fault",
        choices=ndo.FAULT_POLICIES,
        help="a rejected row is an error (raise, the default) or holds the estimate (hold)",
    )
    p.add_argument(
        "--chunk-rows",
        type=_count,
        default=65536,
        metavar="N",
        help="rows per observer call (default 65536; the result does not depend on it)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("-o", "--output", metavar="OUT.csv", help="output file (default or -: stdout)")
    p.set_defaults(func=_estimate)

    p = sub.add_parser(
        "certify",
        help="the stability certificate of a gain, or a gain for a rate",
        description="Print the stability certificate of a gain, or design c for a wanted "
        "rate. A two-link arm ([arm] or [links]) gets the paper's bound: c_min, q1, q2, q3 "
        "and the rates (eqs. 17, 27-29). A serial arm ([serial] or --urdf) gets the region "
        "certificate of Y = c·I over its limits and a velocity box, each figure as a rigorous "
        "bound and as the worst sampled value.",
        epilog=EXAMPLES["certify"],
        formatter_class=fmt,
    )
    _arm_options(p, required=True, arm_help="the arm model")
    p.add_argument(
        "--dtheta2-max",
        type=_non_negative,
        metavar="W",
        help="two-link arm: bound on |dtheta2|, rad/s (required)",
    )
    p.add_argument(
        "--dtheta-max",
        type=_numbers,
        metavar="W[,W2,...]",
        help="serial arm: the velocity box, rad/s, one for every joint or one per joint "
        "(default: the arm's velocity limits)",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--c", type=_positive, help="the gain to certify")
    g.add_argument("--rate", type=_positive, help="design c for this V decay rate, 1/s")
    p.set_defaults(func=_certify)

    p = sub.add_parser(
        "simulate",
        help="simulate the closed loop and write a log",
        description="Simulate the paper's closed loop (computed-torque control of a "
        "square-wave reference or an excitation, the NDO beside it) on the default arm or "
        "ARM.toml's, and write a CSV log.",
        epilog=EXAMPLES["simulate"],
        formatter_class=fmt,
    )
    p.add_argument("-o", "--output", metavar="OUT.csv", help="output file (default or -: stdout)")
    _arm_options(
        p,
        required=False,
        arm_help="plant and model arm, any of [arm], [links] or [serial] (default: the default "
        "arm)",
    )
    p.add_argument(
        "--duration",
        type=_positive,
        default=None,
        help="s (default 8, or one period of --excitation)",
    )
    p.add_argument(
        "--dt", type=_positive, default=None, help=f"sample time, s (default {ndo.DEFAULT_DT:g})"
    )
    p.add_argument(
        "--plant-dt", type=_positive, default=1e-4, help="RK4 plant step, s (default 1e-4)"
    )
    p.add_argument(
        "--c",
        type=_positive,
        default=None,
        help="observer gain (default: ARM.toml's [observer] c, else 50)",
    )
    p.add_argument(
        "--method",
        choices=ndo.METHODS,
        default=None,
        help="discretization (default: ARM.toml's [observer] method, else foh)",
    )
    p.add_argument("--compensation", action="store_true", help="feed the estimate forward (Fig. 7)")
    p.add_argument(
        "--friction",
        choices=FRICTIONS,
        default=None,
        help="the plant's friction, the paper's models (two joints) or none (default: revised "
        "on a two-link arm, none on a serial arm)",
    )
    p.add_argument(
        "--noise",
        type=_non_negative_numbers,
        nargs="+",
        default=None,
        metavar="S",
        help="tachometer noise standard deviation, rad/s: one for every joint, or one per joint "
        "(default 0)",
    )
    p.add_argument("--filter", type=_filter, default=None, metavar="KIND[:HZ]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--load",
        type=_load,
        default=None,
        metavar="START[:END]:TAU[,TAU2,...]",
        help="an external load torque from START to END s (default: to the end), N·m: one "
        "for every joint, or one per joint",
    )
    p.add_argument(
        "--amplitude",
        type=_numbers,
        nargs="+",
        default=None,
        metavar="A",
        help="square-wave reference amplitudes, rad: one for every joint, or one per joint "
        f"(default {' '.join(number(a) for a in DEFAULT_AMPLITUDE)}, alternating over the joints)",
    )
    p.add_argument(
        "--period",
        type=_positive_numbers,
        nargs="+",
        default=None,
        metavar="P",
        help="square-wave reference periods, s: one for every joint, or one per joint "
        f"(default {' '.join(number(p) for p in DEFAULT_PERIOD)}, alternating over the joints)",
    )
    p.add_argument(
        "--excitation",
        metavar="EXC.toml",
        help="follow this excitation (the file ndo excite --coefficients writes) instead of "
        "the square waves, starting at its t = 0 state; not with --amplitude or --period",
    )
    p.add_argument("--figure", metavar="FIG.png", help="also write a figure of the run")
    p.set_defaults(func=_simulate)

    p = sub.add_parser(
        "excite",
        help="design an excitation trajectory for identification",
        description="Design a periodic joint trajectory that excites the arm's base "
        "parameters and joint friction well (the smallest condition number found within "
        "the limits), and write its reference samples as CSV.",
        epilog=EXAMPLES["excite"],
        formatter_class=fmt,
    )
    _arm_options(p, required=True, arm_help="the arm model ([arm], [links] or [serial])")
    p.add_argument("--period", type=_positive, default=10.0, help="s (default 10)")
    p.add_argument(
        "--harmonics", type=_count, default=5, metavar="L", help="per joint (default 5, >= 2)"
    )
    p.add_argument(
        "--dt",
        type=_positive,
        default=ndo.DEFAULT_DT,
        metavar="H",
        help=f"sample time of the CSV, s (default {ndo.DEFAULT_DT:g})",
    )
    p.add_argument(
        "--periods", type=_count, default=1, metavar="K", help="periods to write (default 1)"
    )
    p.add_argument(
        "--dtheta-max",
        type=_positive_numbers,
        metavar="W[,W2,...]",
        help="speed limit, rad/s, one for every joint or one per joint (default: the arm's)",
    )
    p.add_argument(
        "--ddtheta-max",
        type=_positive_numbers,
        metavar="A[,A2,...]",
        help="acceleration limit, rad/s², one for every joint or one per joint (default 10)",
    )
    p.add_argument(
        "--margin",
        type=_non_negative,
        default=0.1,
        help="fraction of each limit left free (default 0.1)",
    )
    p.add_argument("--seed", type=int, default=0, help="of the search (default 0)")
    p.add_argument(
        "--iterations",
        type=_non_negative_count,
        default=None,
        metavar="N",
        help="steps of the search (default: ndo.excitation's)",
    )
    p.add_argument("-o", "--output", metavar="OUT.csv", help="output file (default or -: stdout)")
    p.add_argument("--coefficients", metavar="OUT.toml", help="also write the Fourier coefficients")
    p.set_defaults(func=_excite)

    p = sub.add_parser(
        "compare",
        help="every observer over a log, at auto's gains and yours, in one table",
        description="Run every observer over LOG.csv and tabulate how well each does.",
        epilog=EXAMPLES["compare"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv", help="the log")
    _arm_options(p, required=True, arm_help="the arm model ([arm], [links] or [serial])")
    p.add_argument(
        "--c",
        type=_positive_numbers,
        metavar="C[,C2,...]",
        help="also run Chen's observer and the momentum observer at each of these gains",
    )
    p.add_argument("-o", "--output", metavar="TABLE.md", help="write the table here")
    p.add_argument("--figure", metavar="FIG.png", help="also draw the estimates (and truth)")
    p.set_defaults(func=_compare)

    p = sub.add_parser(
        "identify",
        help="identify the arm's base parameters and joint friction from a log",
        description="Fit the arm's identifiable (base) inertial parameters and each joint's "
        "Coulomb, viscous and offset friction to LOG.csv (free motion: no contact, no "
        "unmodelled payload) by weighted least squares in the momentum-integral form, which "
        "needs no acceleration. Writes the identified arm as ARM.toml (with its [friction]) "
        "and prints the report: fit residual, standard errors, condition number, and the "
        "parameters this log does not excite (kept at the prior's values). "
        "docs/identification.md",
        epilog=EXAMPLES["identify"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv", help="the log; - reads stdin")
    _arm_options(
        p,
        required=True,
        arm_help="the prior model ([arm], [links] or [serial]): its kinematics are kept, and "
        "its parameters where the log cannot tell them",
    )
    p.add_argument(
        "--window",
        type=_positive,
        default=0.2,
        help="the momentum integral's window, s (default 0.2)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument(
        "-o", "--output", metavar="IDENTIFIED.toml", help="output file (default or -: stdout)"
    )
    p.set_defaults(func=_identify)

    p = sub.add_parser(
        "detect",
        help="contacts and collisions in a log, from the external-torque residual",
        description="Run the observer over LOG.csv, take the friction model out of its "
        "estimate (tau_ext = d_hat + F), and detect contacts: a joint's |tau_ext| above its "
        "threshold for --min-on starts one, every joint below half of it for --min-off ends "
        "it. Writes EVENTS.csv (start, end, peak, joints, link) and, with -o, the residuals "
        "(and with --frame the wrench). docs/contact.md",
        epilog=EXAMPLES["detect"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv", help="the log")
    _arm_options(p, required=True, arm_help="the arm model ([arm], [links] or [serial])")
    p.add_argument(
        "--observer",
        choices=("chen", "momentum", "kalman"),
        default="momentum",
        help="the observer (default momentum)",
    )
    p.add_argument("--c", type=_positive, help="its gain (default 50)")
    p.add_argument(
        "--friction",
        choices=("auto", "file", "urdf", "none"),
        default="auto",
        help="the friction model taken out: the arm file's [friction], the URDF's "
        "<dynamics>, none, or auto (the first that exists; the default)",
    )
    p.add_argument("--calibrate", metavar="FREE_LOG.csv", help="set the thresholds from it")
    p.add_argument(
        "--false-alarms-per-hour",
        type=_positive,
        help="with --calibrate: the false-alarm rate to aim at (default 1)",
    )
    p.add_argument(
        "--thresholds", type=_positive_numbers, metavar="T1,...,TN", help="on levels, N·m"
    )
    p.add_argument("--min-on", type=_non_negative, default=0.003, help="s (default 0.003)")
    p.add_argument("--min-off", type=_non_negative, default=0.05, help="s (default 0.05)")
    p.add_argument(
        "--frame",
        metavar="LINK",
        help="also the wrench [f; m] at this link's origin, in the base's axes (a URDF link "
        "name, or k for the body joint k moves)",
    )
    p.add_argument("--events", metavar="EVENTS.csv", required=True, help="the contacts")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("-o", "--output", metavar="RESIDUALS.csv", help="the residuals")
    p.set_defaults(func=_detect)

    p = sub.add_parser(
        "noise",
        help="how noisy a log's measured velocities are",
        description="Estimate the noise of LOG.csv's dtheta columns from the log itself.",
        epilog=EXAMPLES["noise"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv", help="the log; - reads stdin")
    _arm_options(p, required=True, arm_help="the arm model ([arm], [links] or [serial])")
    p.set_defaults(func=_noise)

    p = sub.add_parser(
        "demo",
        help="a short closed loop that prints the estimation error",
        description="A short closed loop on the default arm.",
        epilog="example:\n  ndo demo --duration 4",
        formatter_class=fmt,
    )
    p.add_argument("--duration", type=_positive, default=4.0)
    p.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    with terminate_as_exception():
        try:
            return int(args.func(args))
        except BrokenPipeError:
            # The reader of stdout has gone (`ndo estimate ... | head`): end
            # quietly, as other tools do.
            _discard_stdout()
            return EXIT_SIGPIPE
        except ndo.NdoError as err:
            print(f"ndo {args.command}: error: {err}", file=sys.stderr)
            return 2
        except OSError as err:
            where = f"{err.filename}: " if err.filename else ""
            print(f"ndo {args.command}: error: {where}{err.strerror or err}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            return EXIT_SIGINT
        except Terminated:
            return EXIT_SIGTERM


def _discard_stdout() -> None:
    """Points stdout at /dev/null, so that flushing what is left of its
    buffer at exit does not fail again and print an exception."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return  # not a real file (captured): nothing will be flushed to a pipe
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)

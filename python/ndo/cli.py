"""The `ndo` command line: `ndo paper`, `ndo estimate`, `ndo certify`,
`ndo simulate`. Exit status 0 on success, 2 on bad input."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import ndo
from ndo.errors import FileError

EXAMPLES = {
    "paper": "example:\n  ndo paper --out ndo-paper",
    "estimate": (
        "examples:\n"
        "  ndo estimate log.csv --arm arm.toml -o friction.csv\n"
        "  ndo estimate log.csv --arm arm.toml --c 5 --filter butterworth:30 > friction.csv\n\n"
        "LOG.csv has a header with at least t, theta1, theta2, dtheta1, dtheta2, u1, u2\n"
        "(s, rad, rad/s, input units); row k's u is the input applied from t_k to t_{k+1}.\n"
        "The output has columns t, d1_hat, d2_hat, one row per input row, in the\n"
        "convention J θ̈ + G = u + d (friction is negative when θ̇ > 0).\n"
        "Without --c or [observer] c the gain is c = 50 (the paper's simulation)."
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
        "  ndo simulate -o sim.csv --load 2.0:0.1,0.0   # a 0.1 N·m load on link 1 from t = 2 s\n\n"
        "The CSV is in the format ndo estimate reads, with the true disturbance\n"
        "(d1, d2), the estimate (d1_hat, d2_hat) and the references as extra columns."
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


def _filter(text: str):
    from ndo.estimate import FilterSpec

    try:
        return FilterSpec.parse(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _load(text: str) -> ndo.LoadStep:
    """START:TAU1,TAU2 or START:END:TAU1,TAU2."""
    parts = text.split(":")
    try:
        torque = tuple(float(x) for x in parts[-1].split(","))
        times = [float(x) for x in parts[:-1]]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--load {text!r}: expected START:TAU1,TAU2") from None
    if len(torque) != 2 or len(times) not in (1, 2):
        raise argparse.ArgumentTypeError(f"--load {text!r}: expected START[:END]:TAU1,TAU2")
    end = times[1] if len(times) == 2 else math.inf
    try:
        return ndo.LoadStep(torque, start=times[0], end=end)
    except ndo.NdoError as err:
        raise argparse.ArgumentTypeError(f"--load {text!r}: {err}") from None


def _paper(args: argparse.Namespace) -> int:
    from ndo import paper

    paper.run(args.out)
    return 0


def _estimate(args: argparse.Namespace) -> int:
    from ndo import armfile
    from ndo.estimate import DEFAULT_C, DEFAULT_METHOD, estimate

    spec = armfile.load(args.arm)
    c, c_from = (args.c, "--c") if args.c is not None else (spec.c, f"{args.arm} [observer]")
    if c is None:
        c, c_from = DEFAULT_C, "default (the paper's simulation gain)"
    method = args.method or spec.method
    m_from = "--method" if args.method else f"{args.arm} [observer]"
    if method is None:
        method, m_from = DEFAULT_METHOD, "default"
    sys.stderr.write(f"ndo estimate: c = {c:g} ({c_from}), method {method} ({m_from})\n")
    rows = estimate(args.log, spec.arm, c, method, args.filter, args.output)
    if args.output:
        sys.stderr.write(f"ndo estimate: wrote {rows} rows to {args.output}\n")
    return 0


def _certify(args: argparse.Namespace) -> int:
    from ndo import armfile

    spec = armfile.load(args.arm)
    arm = spec.arm
    w = args.dtheta2_max
    if args.rate is not None:
        c = ndo.design_gain(arm, w, args.rate)
        print(f"designed gain for a V decay rate of {args.rate:g} 1/s: c = {c:.6g}")
    else:
        c = args.c if args.c is not None else spec.c
        if c is None:
            raise FileError(
                args.arm, None, None, "no gain: pass --c or --rate, or set [observer] c"
            )
    cert = ndo.Observer(arm, c, 1e-3).certificate(w)
    print(f"arm: j1 = {arm.j1:.6g}, j2 = {arm.j2:.6g}, j3 = {arm.j3:.6g}, x = {arm.x:.6g}")
    print(f"|dtheta2| <= {w:g} rad/s, c = {c:.6g}")
    print(f"  c_min = |x| dtheta2_max          = {cert.c_min:.6g}   (eq. 17: c must exceed it)")
    print(f"  q1 = c - c_min                    = {cert.q1:.6g}   (eq. 27)")
    print(f"  q2 = max eig J̄(θ)                 = {cert.q2:.6g}")
    print(f"  q3 = min eig J̄(θ)                 = {cert.q3:.6g}")
    if cert.holds:
        print(f"  V decays at least at q1/q2        = {cert.rate:.6g} 1/s   (eq. 29)")
        print(
            f"  ‖e‖ decays at least at q1/(2 q2)  = {cert.error_rate:.6g} 1/s, "
            f"with overshoot sqrt(q2/q3) = {cert.error_overshoot:.4g}"
        )
        print("  the bound holds: the observer is globally exponentially stable")
    else:
        print(
            "  the bound does NOT hold: c <= |x| dtheta2_max, no guarantee "
            "(the observer may still work, only slower; the paper's arm used c = 1)"
        )
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from ndo.logio import AtomicOutput, format_rows

    arm = ndo.TwoLinkArm.default()
    if args.arm:
        from ndo import armfile

        arm = armfile.load(args.arm).arm
    friction = {
        "revised": ndo.RevisedFriction.paper(),
        "coulomb-viscous": ndo.CoulombViscous.paper(),
        "none": ndo.CoulombViscous((0.0, 0.0), (0.0, 0.0)),
    }[args.friction]
    vf = (args.filter.kind, args.filter.cutoff_hz) if args.filter else None
    sim = ndo.simulate(
        arm,
        friction=friction,
        c=args.c,
        method=args.method,
        compensation=args.compensation,
        dt=args.dt,
        plant_dt=args.plant_dt,
        duration=args.duration,
        load=args.load,
        velocity_noise=(args.noise, args.noise),
        seed=args.seed,
        velocity_filter=vf,
        reference=[
            ndo.Square(args.amplitude[0], args.period[0]),
            ndo.Square(args.amplitude[1], args.period[1]),
        ],
    )
    out = AtomicOutput(args.output)
    try:
        out.file.write(
            "t,theta1,theta2,dtheta1,dtheta2,u1,u2,d1,d2,d1_hat,d2_hat,"
            "theta1_ref,theta2_ref,dtheta1_true,dtheta2_true\n"
        )
        cols = [sim.t]
        for a in (
            sim.theta,
            sim.dtheta_measured,
            sim.u,
            sim.d,
            sim.d_hat,
            sim.theta_ref,
            sim.dtheta,
        ):
            cols += [a[:, 0], a[:, 1]]
        out.file.write(format_rows(cols))
    except BaseException:
        out.discard()
        raise
    out.commit(sys.stdout)
    if args.figure:
        try:
            from ndo import plotting
        except ImportError:
            sys.stderr.write("matplotlib is not installed: no figure. pip install 'ndo[plot]'\n")
        else:
            plotting.simulation(sim, args.figure)
    late = sim.t >= 0.5
    rms = np.sqrt(((sim.d - sim.d_hat)[late] ** 2).mean(axis=0)) if late.any() else np.zeros(2)
    sys.stderr.write(
        f"ndo simulate: {len(sim.t)} samples; RMS d - d̂ after 0.5 s: "
        f"{rms[0]:.3e}, {rms[1]:.3e} N·m\n"
    )
    return 0


def _demo(args: argparse.Namespace) -> int:
    arm = ndo.TwoLinkArm.default()
    for compensation in (False, True):
        sim = ndo.simulate(arm, duration=args.duration, compensation=compensation)
        rms, _ = ndo.estimate_error(sim.t, sim.d, sim.d_hat, t0=0.5)
        peak = np.abs(sim.d).max(axis=0)
        label = "with" if compensation else "without"
        print(f"{label} feed-forward compensation:")
        for i in range(2):
            print(
                f"  link {i + 1}: RMS estimation error {rms[i]:.2e} N·m "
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
        description="Run the observer over LOG.csv and write t, d1_hat, d2_hat.",
        epilog=EXAMPLES["estimate"],
        formatter_class=fmt,
    )
    p.add_argument("log", metavar="LOG.csv")
    p.add_argument(
        "--arm", required=True, metavar="ARM.toml", help="the arm model ([arm] or [links])"
    )
    p.add_argument("--c", type=_positive, help="observer gain (overrides [observer] c)")
    p.add_argument("--method", choices=("foh", "zoh", "rk4", "euler"), help="discretization")
    p.add_argument(
        "--filter",
        type=_filter,
        default=None,
        metavar="KIND[:HZ]",
        help="velocity filter before the NDO: none, lowpass:HZ or butterworth:HZ",
    )
    p.add_argument("-o", "--output", metavar="OUT.csv", help="output file (default stdout)")
    p.set_defaults(func=_estimate)

    p = sub.add_parser(
        "certify",
        help="the stability certificate of a gain, or a gain for a rate",
        description="Print c_min, q1, q2, q3 and the guaranteed rates (eqs. 17, "
        "27-29), or design c for a wanted rate.",
        epilog=EXAMPLES["certify"],
        formatter_class=fmt,
    )
    p.add_argument("--arm", required=True, metavar="ARM.toml")
    p.add_argument(
        "--dtheta2-max",
        required=True,
        type=_non_negative,
        metavar="W",
        help="bound on |dtheta2|, rad/s",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--c", type=_positive, help="the gain to certify")
    g.add_argument("--rate", type=_positive, help="design c for this V decay rate, 1/s")
    p.set_defaults(func=_certify)

    p = sub.add_parser(
        "simulate",
        help="simulate the closed loop and write a log",
        description="Simulate the paper's closed loop and write a CSV log.",
        epilog=EXAMPLES["simulate"],
        formatter_class=fmt,
    )
    p.add_argument("-o", "--output", metavar="OUT.csv", help="output file (default stdout)")
    p.add_argument(
        "--arm", metavar="ARM.toml", help="plant and model arm (default: the default arm)"
    )
    p.add_argument("--duration", type=_positive, default=8.0, help="s (default 8)")
    p.add_argument("--dt", type=_positive, default=None, help="sample time, s (default 1e-3)")
    p.add_argument(
        "--plant-dt", type=_positive, default=1e-4, help="RK4 plant step, s (default 1e-4)"
    )
    p.add_argument("--c", type=_positive, default=None, help="observer gain (default 50)")
    p.add_argument("--method", choices=("foh", "zoh", "rk4", "euler"), default=None)
    p.add_argument("--compensation", action="store_true", help="feed the estimate forward (Fig. 7)")
    p.add_argument("--friction", choices=("revised", "coulomb-viscous", "none"), default="revised")
    p.add_argument("--noise", type=_non_negative, default=0.0, help="tachometer noise std, rad/s")
    p.add_argument("--filter", type=_filter, default=None, metavar="KIND[:HZ]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--load", type=_load, default=None, metavar="START[:END]:TAU1,TAU2")
    p.add_argument("--amplitude", type=float, nargs=2, default=(0.5, 0.3), metavar=("A1", "A2"))
    p.add_argument("--period", type=_positive, nargs=2, default=(4.0, 3.0), metavar=("P1", "P2"))
    p.add_argument("--figure", metavar="FIG.png", help="also write a figure of the run")
    p.set_defaults(func=_simulate)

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
    try:
        return int(args.func(args))
    except FileError as err:
        print(f"ndo {args.command}: error: {err}", file=sys.stderr)
        return 2
    except ndo.NdoError as err:
        print(f"ndo {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"ndo {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130

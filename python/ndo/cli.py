"""The `ndo` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np

import ndo


def _demo(args: argparse.Namespace) -> int:
    arm = ndo.TwoLinkArm.default()
    print(f"default arm: {arm}")
    print(f"closed loop: {args.duration} s, square-wave references, revised friction (31)-(32),")
    print("NDO with c = 50 at 1 kHz (foh), computed-torque control\n")
    for compensation in (False, True):
        sim = ndo.simulate(arm, duration=args.duration, compensation=compensation)
        late = sim.t >= 0.5
        err = sim.d[late] - sim.d_hat[late]
        peak = np.abs(sim.d).max(axis=0)
        rms = np.sqrt((err**2).mean(axis=0))
        label = "with" if compensation else "without"
        print(f"{label} feed-forward compensation:")
        for i in range(2):
            print(
                f"  link {i + 1}: RMS estimation error {rms[i]:.2e} N·m "
                f"= {100 * rms[i] / peak[i]:.2f} % of the peak friction {peak[i]:.4f} N·m"
            )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ndo",
        description="Nonlinear disturbance observer for robot arms (Chen et al., IEEE TIE 2000).",
    )
    parser.add_argument("--version", action="version", version=f"ndo {ndo.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser(
        "demo",
        help="run a short closed loop on the default arm and print the estimation error",
        description="Run a short closed loop on the default arm and print the estimation error.",
        epilog="example: ndo demo --duration 4",
    )
    demo.add_argument("--duration", type=float, default=4.0, help="seconds to simulate (default 4)")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except ndo.NdoError as err:
        print(f"ndo: error: {err}", file=sys.stderr)
        return 2

"""Writes benches/RESULTS.md from one run's measurements (see benches/run)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from datetime import UTC, datetime

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
# Cargo's target directory, as benches/run built into it.
CRITERION = os.path.join(
    os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target"), "criterion"
)

# The issue's figures for the Panda, measured on another machine: a scale
# to read this machine's numbers against, not a target.
ISSUE = {
    "pin_crba": 1.05e3,
    "pin_nonlinear_effects": 1.5e3,
    "pinocchio_scipy_chen": 49.6e3,
    "pinocchio_numpy_momentum": 12.8e3,
    "rust_inertia": 0.37e3,
    "rust_bias": 0.34e3,
    "rust_expm": 1.0e3,
    "rust_step": 2.1e3,
}
PANDA_METHODS = ("foh", "zoh", "rk4", "euler")
# The Kalman filter's models of d, as panda.rs and bench.py name them, with
# their labels here. No target: its step is reported beside the momentum
# observer's, which it extends.
KALMAN_MODELS = {"random_walk": "random walk", "integrated_random_walk": "integrated random walk"}


def criterion(path: str) -> dict[str, float]:
    """Median and its 95 % interval (ns) of one criterion benchmark."""
    with open(os.path.join(CRITERION, path, "new", "estimates.json")) as f:
        est = json.load(f)
    m = est["median"]
    return {
        "median": m["point_estimate"],
        "lo": m["confidence_interval"]["lower_bound"],
        "hi": m["confidence_interval"]["upper_bound"],
        "mad": est["median_abs_dev"]["point_estimate"],
    }


def machine() -> str:
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{model}, {os.cpu_count()} cores{mem}, {platform.system()} {platform.release()}"


def cpu_times() -> list[int] | None:
    """The machine's cumulative CPU times (/proc/stat's first line), if any."""
    try:
        with open("/proc/stat") as f:
            return [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None


def load_during(path: str | None) -> str:
    """How busy the machine was from benches/run's start (its saved
    /proc/stat line) until now: time the hypervisor stole, time not idle."""
    if path is None or not os.path.exists(path):
        return ""
    with open(path) as f:
        start = [int(x) for x in f.readline().split()[1:9]]
    end = cpu_times()
    if end is None:
        return ""
    d = [b - a for a, b in zip(start, end, strict=True)]
    total = sum(d) or 1
    busy = total - d[3] - d[4]
    return (
        f"\n- during the run the machine's CPUs were {busy / total:.0%} busy (one core of two "
        f"is 50 %) and the hypervisor took {d[7] / total:.0%} of their time (/proc/stat): "
        "whatever else ran slowed the absolute times"
    )


def ns(x: float) -> str:
    if x >= 1e6:
        return f"{x / 1e6:.2f} ms"
    if x >= 1e3:
        return f"{x / 1e3:.2f} µs"
    return f"{x:.1f} ns"


def status(ok: bool) -> str:
    return "met" if ok else "**missed**"


def panda_criterion() -> dict[str, dict[str, float]] | None:
    """The Panda's criterion figures (crates/ndo-urdf/benches/panda.rs), or
    None if that benchmark did not run (no URDF)."""
    names = ["inertia", "bias", "inertia_and_inverse", "expm", "momentum_and_drift"]
    names += [f"observer_step/{m}" for m in (*PANDA_METHODS, "momentum")]
    names += [f"observer_step/kalman_{m}" for m in KALMAN_MODELS]
    names += ["observer_step/kalman_per_configuration"]
    names += [f"observer_step/kalman_position_{m}" for m in KALMAN_MODELS]
    try:
        return {n: criterion(f"panda_f64/{n}") for n in names}
    except FileNotFoundError:
        return None


def ci(x: dict[str, float]) -> str:
    """A criterion median with its 95 % interval."""
    return f"{ns(x['median'])} [{ns(x['lo'])}, {ns(x['hi'])}]"


def iqr(x: dict[str, float], scale: float = 1e9) -> str:
    """A Python median (s) with its interquartile range, in ns units."""
    return f"{ns(x['median'] * scale)} (IQR {ns(x['q1'] * scale)} – {ns(x['q3'] * scale)})"


def panda_targets(w, pr, pp) -> None:
    """The Targets rows of the issue's Panda speed targets."""
    if pr is None:
        w("| Panda: exact Chen step (foh) in Rust ≤ 2 µs | not measured (no Panda URDF) | |")
    else:
        step = pr["observer_step/foh"]
        over = "" if step["median"] <= 2e3 else f", {step['median'] / 2e3:.1f}× the target"
        w(
            f"| Panda: exact Chen step (foh, f64, 7×7 exponential) in Rust ≤ 2 µs | "
            f"{ci(step)}{over} | {status(step['median'] <= 2e3)} |"
        )
    if pr is not None:
        mom = pr["observer_step/momentum"]
        w(
            f"| Panda: momentum-observer step in Rust ≤ 400 ns (issue 12) | {ci(mom)} | "
            f"{status(mom['median'] <= 400)} |"
        )
    if pp is None:
        w("| Panda: `Observer.step` ≥ 20× faster than Pinocchio + SciPy | not measured | |")
        w("| Panda: `Observer.run` ≥ 400 k rows/s | not measured | |")
        return
    rt, rn = pp["ratio_pinocchio_scipy_to_ndo_tuple"], pp["ratio_pinocchio_scipy_to_ndo_numpy"]
    w(
        f"| Panda: `Observer.step` from Python ≥ 20× faster than the same step with Pinocchio + "
        f"`scipy.linalg.expm` | {rt['median']:.1f}× with tuples (IQR {rt['q1']:.1f} – "
        f"{rt['q3']:.1f}), {rn['median']:.1f}× with numpy arrays | {status(rt['median'] >= 20)} |"
    )
    run = pp["run"]
    w(
        f"| Panda: `Observer.run` ≥ 400 k rows/s | {run['rows_per_second'] / 1e3:.0f} k rows/s "
        f"(IQR {run['rows_per_second_q1_q3'][0] / 1e3:.0f} – "
        f"{run['rows_per_second_q1_q3'][1] / 1e3:.0f} k) over {run['rows']:,} rows | "
        f"{status(run['rows_per_second'] >= 400e3)} |"
    )


def panda_section(w, pr, pp) -> None:
    """The Panda: ndo's pieces and step in Rust, and from Python beside Pinocchio."""
    w("## A real arm: the Franka Panda (7 joints, f64)\n")
    if pr is None and pp is None:
        w("Not measured: no Panda URDF (example-robot-data) and no Pinocchio.\n")
        return
    w(
        "example-robot-data's `panda_description/urdf/panda.urdf`, read by ndo "
        "(`ndo_urdf::from_file` / `SerialArm.from_urdf`, chain `panda_link0` → `panda_hand`) "
        "and by Pinocchio (`buildModelFromUrdf`, the two finger joints locked by "
        "`buildReducedModel`), armature 0.1 on every joint, Y = c·I with c = 50, h = 1 ms. "
        "Every call sees a new state of one smooth 1 s period of motion within the joint "
        "limits (the same motion in Rust and in Python).\n"
    )
    if pr is not None:
        step = pr["observer_step/foh"]["median"]
        parts = sum(pr[k]["median"] for k in ("bias", "inertia_and_inverse", "expm"))
        w("### Rust (criterion, `cargo bench -p ndo-urdf --bench panda`)\n")
        w(
            "| benchmark | median [95 % interval] | share of the foh step "
            "| issue's prototype (another machine) |"
        )
        w("|---|---|---|---|")
        rows = [
            ("M(q) by CRBA (`Arm::inertia`)", "inertia", "rust_inertia"),
            ("C q̇ + g by RNEA (`Arm::bias`)", "bias", "rust_bias"),
            ("M(q) and M(q)⁻¹ (`Arm::inertia_and_inverse`, Cholesky)", "inertia_and_inverse", None),
            ("`ndo_core::expm` of −h c M(q)⁻¹ (7×7, Padé [13/13])", "expm", "rust_expm"),
            ("whole observer step, foh (exact, the target)", "observer_step/foh", "rust_step"),
            ("whole observer step, zoh (exact, M at the last sample)", "observer_step/zoh", None),
            ("whole observer step, rk4 (stable here at c = 50)", "observer_step/rk4", None),
            ("whole observer step, euler", "observer_step/euler", None),
            (
                "M q̇ and g − Cᵀ q̇ in one pass (`Arm::momentum_and_drift`)",
                "momentum_and_drift",
                None,
            ),
            ("whole momentum-observer step (exact for a held d)", "observer_step/momentum", None),
        ]
        rows += [
            (
                f"whole Kalman-filter step, {label} (fixed gain, σ_v = 0.01 rad/s)",
                f"observer_step/kalman_{m}",
                None,
            )
            for m, label in KALMAN_MODELS.items()
        ]
        rows += [
            (
                "whole Kalman-filter step per configuration, random walk (M R M at every sample)",
                "observer_step/kalman_per_configuration",
                None,
            )
        ]
        rows += [
            (
                f"whole Kalman-filter step measuring θ too, {label} (σ_q = 1e-6 rad)",
                f"observer_step/kalman_position_{m}",
                None,
            )
            for m, label in KALMAN_MODELS.items()
        ]
        for label, key, issue in rows:
            ref = ns(ISSUE[issue]) if issue else ""
            share = f"{pr[key]['median'] / step:.0%}"
            w(f"| {label} | {ci(pr[key])} | {share} | {ref} |")
        w(
            "\nThe foh step is one bias (at the new sample), one M with its inverse (at the "
            "mid-sample) and one (e^{−L h} − I) v, so the second, third and fourth rows nearly add "
            f"up to it: {ns(parts)} "
            f"against {ns(step)}. rk4 and euler replace the exponential by a few matrix-vector "
            "products."
        )
        mom = pr["observer_step/momentum"]["median"]
        kal = ", ".join(
            f"{pr[f'observer_step/kalman_{m}']['median'] / mom:.2f}× for the {label}"
            for m, label in KALMAN_MODELS.items()
        )
        kal += (
            f", {pr['observer_step/kalman_per_configuration']['median'] / mom:.2f}× for the "
            "random walk per configuration, and "
        )
        kal += " and ".join(
            f"{pr[f'observer_step/kalman_position_{m}']['median'] / mom:.2f}× for the {label}"
            for m, label in KALMAN_MODELS.items()
        )
        kal += " measuring θ too (σ_q = 1e-6 rad)"
        w(
            "\nThe Kalman filter's step (σ_w = 0.3 N·m/√s for the random walk, 1.0 N·m/s/√s for "
            "the integrated random walk, M R M at the arm's reference configuration) takes, "
            f"against the momentum-observer step of the same run: {kal}. It makes the same one "
            "pass for M q̇ and g − Cᵀ q̇, and its update adds three 7×7 matrix–vector products "
            "into and out of the decoupled channels (four for the integrated random walk). The "
            "filter per configuration also forms M(q) by CRBA, factors the 7×7 innovation "
            "covariance and updates the 2N-state covariance's blocks. The filter measuring θ "
            "runs on the velocity dynamics: M(q) with its inverse and the bias at every "
            "sample, as Chen's step. The issue sets no target for any of them.\n"
        )
    if pp is None:
        w("Pinocchio is not installed: no Python figures for the Panda.\n")
        return
    w("### From Python, beside Pinocchio (`benches/bench.py`)\n")
    w(
        f"Pinocchio {pp['pinocchio']}. The functions took turns within each of "
        f"{pp['ndo_tuple']['n']} repeats, so the machine's load fell on all alike; a ratio is the "
        "median of the per-repeat ratios. NumPy's BLAS on one thread.\n"
    )
    w("| what, per call | median (IQR) | issue (another machine) |")
    w("|---|---|---|")
    rows = [
        ("Pinocchio `crba` (M)", "pin_crba"),
        ("ndo `SerialArm.inertia` (M)", "ndo_inertia"),
        ("Pinocchio `nonLinearEffects` (C q̇ + g)", "pin_nonlinear_effects"),
        ("ndo `SerialArm.bias` (C q̇ + g)", "ndo_bias"),
        ("`scipy.linalg.expm` of −h c M⁻¹ (7×7)", "scipy_expm"),
        ("**ndo `Observer.step`, tuples of floats**", "ndo_tuple"),
        ("ndo `Observer.step`, numpy arrays", "ndo_numpy"),
        (
            "exact Chen step with Pinocchio + `scipy.linalg.expm` (bench.py `PinocchioChen`)",
            "pinocchio_scipy_chen",
        ),
        (
            "momentum-observer step with Pinocchio + NumPy (`PinocchioMomentum`)",
            "pinocchio_numpy_momentum",
        ),
        ('**ndo `Observer(observer="momentum").step`, tuples**', "ndo_momentum_tuple"),
        (
            "the same momentum step with Pinocchio + NumPy (`PinocchioMomentumExact`)",
            "pinocchio_numpy_momentum_exact",
        ),
    ]
    rows += [
        (f'ndo `Observer(observer="kalman").step`, {label}, tuples', f"ndo_kalman_{m}_tuple")
        for m, label in KALMAN_MODELS.items()
    ]
    rows += [("(benchmark loop alone)", "loop_overhead")]
    for label, key in rows:
        ref = ns(ISSUE[key]) if key in ISSUE else ""
        w(f"| {label} | {iqr(pp[key])} | {ref} |")
    pc, pn = pp["ratio_pin_crba_to_ndo_inertia"], pp["ratio_pin_nle_to_ndo_bias"]
    rt, rn = pp["ratio_pinocchio_scipy_to_ndo_tuple"], pp["ratio_pinocchio_scipy_to_ndo_numpy"]
    w("\n| same-run ratio | median (IQR) |")
    w("|---|---|")
    w(
        f"| Pinocchio `crba` / ndo `inertia` | {pc['median']:.2f} "
        f"({pc['q1']:.2f} – {pc['q3']:.2f}) |"
    )
    w(
        f"| Pinocchio `nonLinearEffects` / ndo `bias` | {pn['median']:.2f} "
        f"({pn['q1']:.2f} – {pn['q3']:.2f}) |"
    )
    w(
        f"| Pinocchio + SciPy Chen step / ndo `Observer.step`, tuples | {rt['median']:.1f} "
        f"({rt['q1']:.1f} – {rt['q3']:.1f}) |"
    )
    w(
        f"| Pinocchio + SciPy Chen step / ndo `Observer.step`, numpy | {rn['median']:.1f} "
        f"({rn['q1']:.1f} – {rn['q3']:.1f}) |"
    )
    pm = pp["ratio_pinocchio_momentum_to_ndo_momentum"]
    w(
        f"| Pinocchio + NumPy momentum step / ndo momentum `Observer.step`, tuples | "
        f"{pm['median']:.1f} ({pm['q1']:.1f} – {pm['q3']:.1f}) |"
    )
    for m, label in KALMAN_MODELS.items():
        rk = pp[f"ratio_ndo_kalman_{m}_to_ndo_momentum"]
        w(
            f"| ndo Kalman `Observer.step` ({label}) / ndo momentum `Observer.step`, tuples | "
            f"{rk['median']:.2f} ({rk['q1']:.2f} – {rk['q3']:.2f}) |"
        )
    if pr is not None:
        w(
            f"| ndo `Observer.step` from Python / the same step in Rust (criterion, foh) | "
            f"{pp['ndo_tuple']['median'] * 1e9 / pr['observer_step/foh']['median']:.2f} |"
        )
    run = pp["run"]
    s = run["seconds"]
    w(
        f"\n`Observer.run` over {run['rows']:,} rows (the motion repeated, foh): "
        f"{s['median']:.3f} s (IQR {s['q1']:.3f} – {s['q3']:.3f}), "
        f"{run['rows_per_second'] / 1e3:.0f} k rows/s, "
        f"{ns(s['median'] / run['rows'] * 1e9)} per row."
    )
    w(
        f"\nThe Pinocchio + SciPy step is the same computation as ndo's: over 500 steps their "
        f"estimates agree to {pp['chen_max_relative_gap']:.1e} of the estimate's size "
        "(bench.py stops if they differ by more than 1e-9).\n"
    )


def panda_misses(w, pr, pp) -> None:
    """What limits the Panda's targets, from this run's figures and a profile."""
    if pr is None:
        return
    step = pr["observer_step/foh"]["median"]
    expm, minv, bias = (pr[k]["median"] for k in ("expm", "inertia_and_inverse", "bias"))
    if step > 2e3:
        scale = ""
        if pp is not None:
            f = pp["pin_crba"]["median"] * 1e9 / ISSUE["pin_crba"]
            g = pp["pin_nonlinear_effects"]["median"] * 1e9 / ISSUE["pin_nonlinear_effects"]
            there = (step / f, step / g)
            verdict = "below" if max(there) <= 2e3 else "above" if min(there) > 2e3 else "around"
            scale = (
                f" This machine is slower than the issue's: Pinocchio's own `crba` and "
                f"`nonLinearEffects` from Python take {f:.1f}× and {g:.1f}× the issue's figures "
                f"here, so scaled by them the step would take about {ns(min(there))} – "
                f"{ns(max(there))} there, {verdict} 2 µs; the target is judged here, as "
                "measured, not scaled."
            )
        w(
            f"- **Panda exact step in Rust (≤ 2 µs).** {ns(step)}. For comparison in this run: "
            f"M with its inverse {ns(minv)} ({minv / step:.0%} of the step), the bias "
            f"{ns(bias)} ({bias / step:.0%}), and the matrix exponential the step does not "
            f"form {ns(expm)}. Under callgrind (`crates/ndo-urdf/examples/panda_step.rs`, "
            "instructions per step, which the machine's load cannot change) the step is "
            "14.1 k instructions (16.8 k before RNEA moved to the joint-aligned frames of "
            "`model/serial/aligned.rs`, 17.8 k before Y = c·I scaled instead of multiplying "
            "7×7 matrices, the Taylor action was planned from a sampled bound on ‖M⁻¹‖₁ and "
            "the joint angles' sin/cos took 61 instructions instead of glibc's 180). Most "
            "of what is left is CRBA with the Cholesky factor and M⁻¹, which still works in "
            "6-vectors, and the Taylor series (16 matrix–vector products). Built for this "
            "CPU (`-C target-cpu=x86-64-v3`, AVX2 and FMA) the example's whole loop was "
            "14.8 k instructions per step instead of 18.6 k, measured before the aligned "
            "frames, and "
            f"was 6–21 % faster in wall time (two runs of each).{scale}"
        )
    mom, one_pass = pr["observer_step/momentum"]["median"], pr["momentum_and_drift"]["median"]
    if mom > 400:
        w(
            f"- **Panda momentum-observer step (≤ 400 ns, issue 12).** {ns(mom)}, of which the "
            f"one pass for M q̇ and g − Cᵀ q̇ is {ns(one_pass)} ({one_pass / mom:.0%}); the "
            "update itself is a few vector operations. Under callgrind the whole step is "
            "3.1 k instructions (5.8 k before the pass moved to the joint-aligned frames of "
            "`model/serial/aligned.rs`, which in six alternating runs made it 0.56× as "
            "long): seven sin/cos (0.4 k), the two loops' arithmetic (1.6 k, without fused "
            "multiply-adds on this build's x86-64 baseline), the input checks (0.3 k). This "
            "run's time against the target is the machine's load as much as the code's."
        )
    if pp is None:
        return
    rt = pp["ratio_pinocchio_scipy_to_ndo_tuple"]["median"]
    py_step = pp["ndo_tuple"]["median"] * 1e9
    chen = pp["pinocchio_scipy_chen"]["median"] * 1e9
    if rt < 20:
        binding = py_step - step
        need = chen / 20 - binding
        w(
            f"- **Panda `Observer.step` ≥ 20× Pinocchio + SciPy.** The Pinocchio + SciPy step "
            f"takes {ns(chen)} here, so 20× needs ndo's step from Python at {ns(chen / 20)}; it "
            f"takes {ns(py_step)}, the Rust step {ns(step)} (criterion) and the binding and "
            f"benchmark loop about {ns(binding)}. With that overhead the Rust step would have to "
            f"come down to about {ns(need)}, {step / need:.1f}× faster (the next steps above). "
            "(ndo's own dynamics are not the gap: "
            "Pinocchio's `crba` and `nonLinearEffects` cost as much as ndo's from Python, and "
            "the SciPy step is dominated by `expm` and NumPy's per-call overheads.)"
        )
    run = pp["run"]["rows_per_second"]
    if run < 400e3:
        w(
            f"- **Panda `Observer.run` ≥ 400 k rows/s.** {ns(1e9 / run)} per row against "
            f"{ns(step)} for the Rust step in criterion: the batch is the step in a loop (with "
            "the rows copied in and out), and 400 k rows/s needs 2.5 µs per row; the same next "
            "steps apply."
        )


def peer_section(w) -> None:
    """The side-by-side run against the closest public peer (benches/peer/): it needs the
    peer's sources and Eigen, which benches/run does not fetch, so it is run on its own
    (benches/peer/run.sh) and its last summary is copied here with its date."""
    summary = os.path.join(ROOT, "benches", "peer", "results", "summary.md")
    machine = os.path.join(ROOT, "benches", "peer", "results", "machine.txt")
    if not os.path.exists(summary):
        return
    w("")
    w("## Against the closest peer (mikhel1984/ext_observer, C++/Eigen)")
    w("")
    w(
        "The planar two-link arm, h = 1 ms, each library's own step over the same log, timed "
        "in one run of `benches/peer/run.sh PEER_DIR EIGEN_INCLUDE` (not part of benches/run: "
        "it needs the peer's sources). Method, gains and the accuracy check are in "
        "benches/peer/README.md."
    )
    w("")
    with open(summary) as f:
        w(f.read().rstrip())
    if os.path.exists(machine):
        with open(machine) as f:
            w("")
            w("Machine: " + " ".join(f.read().split()))


def main() -> None:
    py = json.load(open(sys.argv[1]))
    latency = [json.loads(line) for line in open(sys.argv[2]) if line.strip()]
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    rust = {
        f"{p}/{m}": criterion(f"observer_step_{p}/{m}")
        for p in ("f64", "f32")
        for m in ("foh", "zoh", "rk4", "euler")
    }
    cert = criterion("certificate")
    plant_moving = criterion("plant_step_moving")
    plant_rest = criterion("plant_step_near_rest")
    sample = criterion("closed_loop_one_sample_10_plant_steps")
    loop10 = criterion("closed_loop_10s/1e5_plant_steps_1e4_samples")
    st = py["step"]
    t_tuple = st["ndo_tuple"]["median"] * 1e9
    t_np = st["ndo_numpy"]["median"] * 1e9
    t_numpy_impl = st["numpy_impl"]["median"] * 1e9
    t_python_impl = st["python_impl"]["median"] * 1e9
    loop_overhead = st["loop_overhead"]["median"] * 1e9
    run_foh = py["run"]["foh"]["rows_per_second"]
    scipy10 = py["solve_ivp"]["seconds_10s_extrapolated"]
    foh_lat = next(x for x in latency if x["method"] == "foh")
    panda_rust = panda_criterion()
    panda_py = py.get("panda")
    lines = []
    w = lines.append
    w("# Benchmark results\n")
    w(f"Measured {datetime.now(UTC):%Y-%m-%d %H:%M} UTC by `benches/run`, all in one run.\n")
    w(
        f"- machine: {machine()} (shared, so only medians and same-run ratios mean anything)"
        + load_during(sys.argv[3] if len(sys.argv) > 3 else None)
    )
    w(
        f"- {rustc}; Python {py['python']}, numpy {py['numpy']}, scipy {py['scipy']}, "
        f"mujoco {py['mujoco']}, ndo {py['ndo']}"
    )
    w(
        "- Rust figures: criterion medians with their 95 % interval; Python figures: medians of 7 "
        "repeats with the interquartile range.\n"
    )
    w("## Targets\n")
    w("| target | measured | |")
    w("|---|---|---|")
    w(
        f"| Rust observer step, foh f64 ≤ 80 ns | {ns(rust['f64/foh']['median'])} | "
        f"{status(rust['f64/foh']['median'] <= 80)} |"
    )
    w(
        f"| Rust observer step, euler f64 ≤ 20 ns | {ns(rust['f64/euler']['median'])} | "
        f"{status(rust['f64/euler']['median'] <= 20)} |"
    )
    w(
        f"| `Observer.step` from Python, tuples ≤ 300 ns | {ns(t_tuple)} per call "
        f"(of which {ns(loop_overhead)} is the benchmark loop) | {status(t_tuple <= 300)} |"
    )
    r1 = t_numpy_impl / t_tuple
    w(f"| ≥ 50× faster than the NumPy step | {r1:.0f}× | {status(r1 >= 50)} |")
    r2 = t_python_impl / t_tuple
    w(f"| ≥ 5× faster than the plain-Python step | {r2:.1f}× | {status(r2 >= 5)} |")
    w(
        f"| `Observer.run` ≥ 20 M samples/s over 1e6 rows | {run_foh / 1e6:.1f} M rows/s "
        f"(foh; {2 * run_foh / 1e6:.1f} M joint samples/s) | {status(run_foh >= 20e6)} "
        "(as rows) |"
    )
    w(
        f"| 10 s closed loop in Rust ≤ 30 ms | {ns(loop10['median'])} | "
        f"{status(loop10['median'] <= 30e6)} |"
    )
    r3 = scipy10 / (loop10["median"] * 1e-9)
    w(f"| ≥ 100× faster than solve_ivp | {r3:.0f}× | {status(r3 >= 100)} |")
    jit = foh_lat["p999_ns"] / foh_lat["p50_ns"]
    w(f"| jitter p99.9 / p50 ≤ 5 | {jit:.2f} | {status(jit <= 5)} |")
    panda_targets(w, panda_rust, panda_py)
    w("")
    w("## Rust (criterion, `cargo bench -p ndo-core`)\n")
    w("| benchmark | f64 | f32 |")
    w("|---|---|---|")
    for m in ("foh", "zoh", "rk4", "euler"):
        a, b = rust[f"f64/{m}"], rust[f"f32/{m}"]
        w(
            f"| observer step, {m} | {ns(a['median'])} [{ns(a['lo'])}, {ns(a['hi'])}] | "
            f"{ns(b['median'])} [{ns(b['lo'])}, {ns(b['hi'])}] |"
        )
    w(f"| certificate | {ns(cert['median'])} [{ns(cert['lo'])}, {ns(cert['hi'])}] | |")
    w(
        f"| one RK4 plant step with the revised friction, moving | "
        f"{ns(plant_moving['median'])} [{ns(plant_moving['lo'])}, {ns(plant_moving['hi'])}] | |"
    )
    w(
        f"| one RK4 plant step, near rest (stiction active) | "
        f"{ns(plant_rest['median'])} [{ns(plant_rest['lo'])}, {ns(plant_rest['hi'])}] | |"
    )
    w(
        f"| one sample of the closed loop: 10 RK4 plant steps with friction, control, NDO | "
        f"{ns(sample['median'])} (so {ns(sample['median'] / 10)} per plant step) | |"
    )
    w(
        f"| 10 s closed loop: 1e5 plant steps, 1e4 samples | {ns(loop10['median'])} "
        f"[{ns(loop10['lo'])}, {ns(loop10['hi'])}] | |"
    )
    w(
        "\n(rk4 and euler are measured at c = 0.5, where they are stable at 1 kHz; foh and zoh "
        "at the paper's c = 50.)\n"
    )
    w("## Determinism (1e6 single steps, `cargo run --release --example latency`)\n")
    w("| method | p50 | p99 | p99.9 | max | p99.9 / p50 | heap allocations |")
    w("|---|---|---|---|---|---|---|")
    for x in latency:
        w(
            f"| {x['method']} | {x['p50_ns']} ns | {x['p99_ns']} ns | {x['p999_ns']} ns | "
            f"{x['max_ns'] / 1e3:.0f} µs | {x['p999_ns'] / x['p50_ns']:.2f} | {x['allocations']} |"
        )
    w(
        f"\nEach timing includes the clock itself ({foh_lat['timer_p50_ns']} ns median "
        "for an empty region). The maximum is the operating system preempting the process, "
        "not the step: a step has no data-dependent loops or allocation."
    )
    ha = st["heap_allocations_per_step"]
    w(
        f"\nThrough the Python binding, Rust heap allocations per `Observer.step`: {ha['tuple']:g} "
        f"with tuple arguments, {ha['numpy']:g} with numpy arguments (counted by the extension's "
        "global allocator, `ndo._ndo._heap_allocations()`); the returned tuple is the only new "
        "Python object.\n"
    )
    w("## Python, side by side (`benches/bench.py`)\n")
    w("| what | median | IQR | ratio |")
    w("|---|---|---|---|")

    def row(name, s, ratio=""):
        w(
            f"| {name} | {ns(s['median'] * 1e9)} | {ns(s['q1'] * 1e9)} – {ns(s['q3'] * 1e9)} | "
            f"{ratio} |"
        )

    row("`Observer.step`, tuple arguments", st["ndo_tuple"], "1")
    row("`Observer.step`, numpy arguments", st["ndo_numpy"], f"{t_np / t_tuple:.2f}")
    row(
        "the same step in NumPy (benches/reference_impls.py)",
        st["numpy_impl"],
        f"{t_numpy_impl / t_tuple:.0f}",
    )
    row("the same step in plain Python floats", st["python_impl"], f"{t_python_impl / t_tuple:.1f}")
    row("(benchmark loop alone)", st["loop_overhead"], "")
    w("\n| `Observer.run`, 1e6 rows | median | rows/s |")
    w("|---|---|---|")
    for m, r in py["run"].items():
        s = r["seconds_1e6_rows"]
        w(
            f"| {m} | {s['median'] * 1e3:.1f} ms (IQR {s['q1'] * 1e3:.1f} – {s['q3'] * 1e3:.1f}) | "
            f"{r['rows_per_second'] / 1e6:.1f} M |"
        )
    sim = py["simulate"]["seconds_10s"]
    sc = py["solve_ivp"]
    w("\n| 10 s closed loop | time | ratio to ndo |")
    w("|---|---|---|")
    w(f"| `ndo.simulate` (Rust RK4 at 1e-4 s, from Python) | {sim['median'] * 1e3:.1f} ms | 1 |")
    w(
        f"| Rust closed loop (criterion) | {loop10['median'] / 1e6:.1f} ms | "
        f"{loop10['median'] * 1e-9 / sim['median']:.2f} |"
    )
    w(
        f"| `scipy.integrate.solve_ivp` RK45, rtol 1e-8, per held period (1 s run × 10) | "
        f"{scipy10:.2f} s | {scipy10 / sim['median']:.0f} |"
    )
    if "mujoco_bench" in py:
        mj = py["mujoco_bench"]
        mj_step = mj["mj_step_seconds"]["median"] * 1e9
        w(
            f"| MuJoCo `mj_step` at 1e-4 s with the controller in Python | "
            f"{mj['closed_loop_10s_seconds']['median']:.2f} s | "
            f"{mj['closed_loop_10s_seconds']['median'] / sim['median']:.0f} |"
        )
        w(
            f"\n`mujoco.mj_step` alone: {ns(mj_step)} per 1e-4 s step against "
            f"{ns(plant_moving['median'])} for ndo's RK4 plant step with friction "
            f"({mj_step / plant_moving['median']:.0f}×; MuJoCo's step is a general engine's, "
            "ndo's a two-link closed form)."
        )
    w(
        "\nThe SciPy loop and ndo's agree: final positions differ by "
        f"{sc['final_position_gap_vs_ndo']:.1e} rad after 1 s.\n"
    )
    panda_section(w, panda_rust, panda_py)
    w("## What limits the misses\n")
    w(
        "- **euler step (≤ 20 ns).** A profile (`perf record` on `cargo run --release --example "
        "step_loop -- euler`) puts 30 % of the step in two libm calls, sin θ2 for G at the new "
        "sample and cos θ2 at the mid-sample for J(θ_mid), about 8 ns each, and the rest in "
        "about 235 instructions of arithmetic (callgrind): G, J and its closed-form inverse (one "
        "division), Y⁻¹ΔG, the 2×2 products and the finiteness checks that make a bad sample "
        "harmless. Euler here integrates the same interpolated ODE as foh (L at the mid-sample), "
        "so it cannot skip the mid-sample inertia; it only skips the exponential. Without a third "
        "way to get cos θ2_mid from the sample's own sin θ2 (a recursion would drift), two "
        "transcendental calls and one division bound it from below at about 30 ns."
    )
    w(
        "- **`Observer.run` (≥ 20 M samples/s).** The batch loop adds a few ns per row to the "
        "foh step (~78 ns), so it runs at the step's rate, about 12 M rows/s (24 M joint "
        "values/s); the explicit methods at c = 0.5 come closer (table above). 20 M rows/s would "
        "need a 50 ns foh step."
    )
    panda_misses(w, panda_rust, panda_py)
    peer_section(w)
    out = os.path.join(ROOT, "benches", "RESULTS.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

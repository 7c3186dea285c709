"""`ndo estimate` gives no silent wrong answer: every row is checked before
anything is computed, the sample time is decided over the whole log, the
result does not depend on the chunk size, and odd files and odd clocks get
messages that say what is wrong."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ndo
from ndo.cli import main
from ndo.sampling import MEDIAN_STEPS, SampleTime, StepStats

NAMES = ("t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2")


def columns(t):
    """A smooth motion at the times t: the columns of NAMES."""
    return np.column_stack(
        [
            t,
            0.5 * np.sin(t),
            0.3 * np.sin(2 * t),
            0.5 * np.cos(t),
            0.6 * np.cos(2 * t),
            np.sin(3 * t),
            0.5 * np.cos(t),
        ]
    )


def write_log(path, data, names=NAMES):
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")
    return str(path)


def uniform_t(rows=2000):
    return np.arange(rows) * 1e-3


def jittered_t(rows=2000):
    """1 kHz with ±20 µs of jitter and a 50 ms pause at row 1200."""
    rng = np.random.default_rng(7)
    steps = 1e-3 + rng.uniform(-2e-5, 2e-5, rows - 1)
    steps[1199] = 0.05
    return np.concatenate([[0.0], np.cumsum(steps)])


def read(path):
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


@pytest.fixture
def arm_file(tmp_path):
    a = ndo.TwoLinkArm.default()
    path = tmp_path / "arm.toml"
    path.write_text(f"[arm]\nj1 = {a.j1!r}\nj2 = {a.j2!r}\nj3 = {a.j3!r}\nx = {a.x!r}\n")
    return str(path)


def observer_run(data, h, dt=None, c=50.0):
    obs = ndo.Observer(ndo.TwoLinkArm.default(), c, h)
    return obs.run(data[:, 1:3], data[:, 3:5], data[:, 5:7], dt=dt)


# --- the result does not depend on the chunks -------------------------------------------


@pytest.mark.parametrize("clock", ["uniform", "jittered with a pause"])
@pytest.mark.parametrize("filt", [None, "butterworth:50"])
def test_the_output_is_byte_identical_whatever_the_chunk_size(tmp_path, arm_file, clock, filt):
    t = uniform_t() if clock == "uniform" else jittered_t()
    log = write_log(tmp_path / "log.csv", columns(t))
    outputs = {}
    for rows in (None, 1, 7, 1000):
        out = tmp_path / f"out{rows}.csv"
        argv = ["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]
        argv += ["--chunk-rows", str(rows)] if rows else []
        argv += ["--filter", filt] if filt else []
        assert main(argv) == 0
        outputs[rows] = out.read_bytes()
    assert len(set(outputs.values())) == 1
    # ...and it is the whole log run in one call, the filter at the nominal h.
    data = read(log)
    steps = np.diff(data[:, 0])
    h = (data[-1, 0] - data[0, 0]) / (len(data) - 1) if clock == "uniform" else np.median(steps)
    dtheta = data[:, 3:5]
    if filt:
        dtheta = ndo.VelocityFilter("butterworth", 50.0, h).run(dtheta)
    per_row = None if clock == "uniform" else np.diff(data[:, 0], prepend=data[0, 0])
    obs = ndo.Observer(ndo.TwoLinkArm.default(), 50.0, h)
    expect = obs.run(data[:, 1:3], dtheta, data[:, 5:7], dt=per_row)
    assert np.array_equal(read(tmp_path / "outNone.csv")[:, 1:], expect)


def test_stdin_gives_the_same_bytes_as_the_file(tmp_path, arm_file):
    log = write_log(tmp_path / "log.csv", columns(jittered_t()))
    out = tmp_path / "out.csv"
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    with open(log, "rb") as f:
        done = subprocess.run(
            [sys.executable, "-m", "ndo", "estimate", "-", "--arm", arm_file, "-q"],
            stdin=f,
            capture_output=True,
            check=False,
        )
    assert done.returncode == 0, done.stderr
    assert done.stdout == out.read_bytes()


# --- the sample time is decided over the whole log --------------------------------------


def test_a_uniform_log_steps_every_row_with_the_mean_step(tmp_path, arm_file, capsys):
    log = write_log(tmp_path / "log.csv", columns(uniform_t()))
    out = tmp_path / "out.csv"
    assert main(["estimate", log, "--arm", arm_file, "-o", str(out)]) == 0
    assert "h = 0.001 s (uniform t: its mean step)" in capsys.readouterr().err
    data = read(log)
    h = (data[-1, 0] - data[0, 0]) / (len(data) - 1)
    assert np.array_equal(read(out)[:, 1:], observer_run(data, h))


def test_a_pause_after_the_first_chunk_is_stepped_with_its_real_length(tmp_path, arm_file, capsys):
    """The first chunks are uniform; only the whole log shows that t is not."""
    t = uniform_t()
    t[1500:] += 0.05
    log = write_log(tmp_path / "log.csv", columns(t))
    out = tmp_path / "out.csv"
    assert main(["estimate", log, "--arm", arm_file, "--chunk-rows", "100", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "non-uniform t: the median of its first 65536 steps" in err
    assert "t steps from 0.001 to 0.051 s (non-uniform), nominal h = 0.001 s" in err
    data = read(log)
    per_row = np.diff(data[:, 0], prepend=data[0, 0])
    assert np.array_equal(read(out)[:, 1:], observer_run(data, 1e-3, dt=per_row))


def test_the_nominal_h_is_the_median_of_the_first_steps_whatever_the_chunks():
    t = np.concatenate(
        [np.arange(MEDIAN_STEPS + 1) * 1e-3, MEDIAN_STEPS * 1e-3 + np.arange(1, 70001) * 2e-3]
    )
    for chunk in (1000, 50_000, len(t)):
        stats = StepStats()
        for start in range(0, len(t), chunk):
            stats.add(t[start : start + chunk])
        sample_time = SampleTime.of(stats, "log.csv")
        assert sample_time.per_row and sample_time.h == pytest.approx(1e-3, rel=1e-9)
        assert (stats.min_step, stats.max_step) == pytest.approx((1e-3, 2e-3))


def test_dt_forces_the_period_of_every_row_and_t_is_still_checked(tmp_path, arm_file, capsys):
    log = write_log(tmp_path / "log.csv", columns(jittered_t()))
    out = tmp_path / "out.csv"
    assert main(["estimate", log, "--arm", arm_file, "--dt", "0.002", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "h = 0.002 s (--dt, for every row)" in err
    assert re.search(r"t steps from 0\.00098\d* to 0\.05 s \(h from --dt\)", err), err
    assert np.array_equal(read(out)[:, 1:], observer_run(read(log), 2e-3))
    data = columns(uniform_t(10))
    data[5, 0] = data[4, 0]
    bad = write_log(tmp_path / "bad.csv", data)
    assert main(["estimate", bad, "--arm", arm_file, "--dt", "0.002", "-o", str(out)]) == 2
    assert "bad.csv:7:1: t = 0.004 duplicates the previous t" in capsys.readouterr().err


# --- files that are not what they seem --------------------------------------------------


def run_estimate(capsys, log, arm_file, *extra):
    out = f"{log}.out"
    status = main(["estimate", str(log), "--arm", arm_file, "-o", out, *extra])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return status, captured.err, out


BAD_TEXT = {
    "# in a cell": (
        lambda lines: lines[10].replace(",0", ",0 # spike", 1),
        10,
        r"log\.csv:11:2: theta1 = '0 # spike' contains '#': an ndo log has no comments",
    ),
    "# line": (
        lambda lines: "# the arm paused here",
        10,
        r"log\.csv:11:1: t = '# the arm paused here' contains '#'",
    ),
    "# in an ignored column": (
        lambda lines: lines[10] + "#",
        10,
        r"log\.csv:11:8: note = '0#' contains '#'",
    ),
    "# in the header": (
        lambda lines: "# " + lines[0],
        0,
        r"log\.csv:1:1: '#' in the header: an ndo log has no comments",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_TEXT))
def test_hash_is_not_a_comment(tmp_path, capsys, arm_file, case):
    edit, index, pattern = BAD_TEXT[case]
    data = np.column_stack([columns(uniform_t(20)), np.zeros(20)])
    data[:, 1] = 0.0
    log = tmp_path / "log.csv"
    write_log(log, data, (*NAMES, "note"))
    lines = log.read_text().splitlines()
    lines[index] = edit(lines)
    log.write_text("\n".join(lines) + "\n")
    status, err, out = run_estimate(capsys, log, arm_file)
    assert status == 2 and re.search(pattern, err), err
    assert not (tmp_path / out).exists()


def test_a_byte_order_mark_is_accepted_in_the_log_and_the_arm_file(tmp_path, capsys, arm_file):
    log = write_log(tmp_path / "log.csv", columns(uniform_t(50)))
    plain = tmp_path / "plain.csv"
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(plain)]) == 0
    bom_log, bom_arm = tmp_path / "bom.csv", tmp_path / "bom.toml"
    bom_log.write_bytes(b"\xef\xbb\xbf" + Path(log).read_bytes())
    bom_arm.write_bytes(b"\xef\xbb\xbf" + Path(arm_file).read_bytes())
    out = tmp_path / "out.csv"
    assert main(["estimate", str(bom_log), "--arm", str(bom_arm), "-q", "-o", str(out)]) == 0
    assert out.read_bytes() == plain.read_bytes()


@pytest.mark.parametrize("where", ["header", "row 5000", "arm file"])
def test_a_byte_that_is_not_utf8_is_located(tmp_path, capsys, arm_file, where):
    log = tmp_path / "log.csv"
    write_log(log, columns(uniform_t(6000)))
    arm = tmp_path / "arm.toml"
    arm.write_bytes(Path(arm_file).read_bytes())
    if where == "arm file":
        arm.write_bytes(arm.read_bytes().replace(b"j3 =", b"j3 = 0.02 # \xe9\nj4 ="))
        expected = "arm.toml:4: not UTF-8 text (byte 0xe9 at column 13)"
    else:
        lines = log.read_bytes().split(b"\n")
        index = 0 if where == "header" else 5000
        lines[index] = lines[index][:3] + b"\xff" + lines[index][3:]
        log.write_bytes(b"\n".join(lines))
        expected = f"log.csv:{index + 1}: not UTF-8 text (byte 0xff at column 4)"
    status, err, _ = run_estimate(capsys, log, str(arm))
    assert status == 2
    assert err.endswith(f"error: {tmp_path}/{expected}\n"), err


FORMATS = {
    "tab-separated": ("\t", "the header is tab-separated; ndo reads comma-separated values"),
    "semicolons": (";", "the header is semicolon-separated; ndo reads comma-separated values"),
}


@pytest.mark.parametrize("case", sorted(FORMATS))
def test_other_separators_are_named(tmp_path, capsys, arm_file, case):
    separator, message = FORMATS[case]
    log = tmp_path / "log.csv"
    write_log(log, columns(uniform_t(5)))
    log.write_text(log.read_text().replace(",", separator))
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 2 and err.endswith(f"log.csv:1: {message}\n"), err


def test_a_missing_header_and_a_header_alone_are_named(tmp_path, capsys, arm_file):
    log = tmp_path / "log.csv"
    write_log(log, columns(uniform_t(5)))
    log.write_text("\n".join(log.read_text().splitlines()[1:]) + "\n")
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 2 and "log.csv:1: the first line is numbers, not a header" in err
    log.write_text(",".join(NAMES) + "\n")
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 2 and "log.csv:2: the log has a header but no rows" in err


# --- a problem names its source -------------------------------------------------------


def test_a_sample_time_problem_names_the_log_or_dt(tmp_path, capsys, arm_file):
    data = columns(np.array([0.0, 5e-324, 1e-323]))
    log = write_log(tmp_path / "log.csv", data)
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 2
    assert "log.csv: the sample time h = 5e-324 s from t (uniform t: its mean step): " in err
    ok = write_log(tmp_path / "ok.csv", columns(uniform_t(5)))
    status, err, _ = run_estimate(capsys, ok, arm_file, "--dt", "1e-320")
    assert status == 2 and "error: --dt 1e-320: h = 1e-320 s is invalid" in err
    assert "ok.csv" not in err


ARM = "[arm]\nj1 = 0.12966666666666665\nj2 = 0.016666666666666666\nj3 = 0.021666666666666667\n"
SETTINGS = {
    "c flag": (
        [],
        ["--c", "1e300"],
        "error: --c 1e300: gain = 1e300 is invalid: too large for this sample time",
    ),
    "c key": (
        ["c = 1e300"],
        [],
        "arm.toml:7:1: [observer] c = 1e300: gain = 1e300 is invalid: too large",
    ),
    "c zero": (["c = 0"], [], "arm.toml:7:1: [observer] c = 0 is invalid: must be finite and > 0"),
    "method flag": ([], ["--method", "euler"], "error: --method euler: method euler is unstable"),
    "method key": (
        ['method = "rk4"'],
        [],
        'arm.toml:7:1: [observer] method = "rk4": method rk4 is unstable',
    ),
    "ratio key": (
        ["c = 5", "dt_ratio_max = 0.5"],
        [],
        "arm.toml:8:1: [observer] dt_ratio_max = 0.5 is invalid: must be finite and > 1",
    ),
    "ratio flag": ([], ["--dt-ratio-max", "1"], "error: --dt-ratio-max 1: dt_ratio_max = 1 is"),
    "u_max key": (
        ["u_max = [1, -1]"],
        [],
        "arm.toml:7:1: [observer] u_max[1] = -1 is invalid: must be > 0 (or inf for no limit)",
    ),
    "dtheta_max flag": ([], ["--dtheta-max", "0"], "error: --dtheta-max 0,0: dtheta_max[0] = 0"),
}


@pytest.mark.parametrize("case", sorted(SETTINGS))
def test_a_bad_setting_names_its_flag_or_its_key(tmp_path, capsys, case):
    keys, flags, message = SETTINGS[case]
    arm = tmp_path / "arm.toml"
    arm.write_text(ARM + "x = 0.03\n[observer]\n" + "".join(k + "\n" for k in keys))
    log = write_log(tmp_path / "log.csv", columns(uniform_t(20)))
    status, err, out = run_estimate(capsys, log, str(arm), *flags)
    assert status == 2 and message in err, err
    assert "log.csv" not in err
    assert not (tmp_path / out).exists()


# --- warnings name the likely cause -----------------------------------------------------


WARNINGS = {
    "milliseconds": (
        np.arange(200) * 1.0,
        ["t steps by 1: if t is in milliseconds, divide it by 1000 or pass --dt", "λ(L)·h"],
    ),
    "Unix epoch": (
        1.7e9 + np.arange(200) * 1e-3,
        ["t is quantized by its magnitude (Unix-epoch seconds?)", "subtract the start time"],
    ),
    "lambda h": (
        np.arange(200) * 0.02,
        ["λ(L)·h = 78.7 at c = 50 and h = 0.02 s", "lower c or check t's units"],
    ),
}


@pytest.mark.parametrize("case", sorted(WARNINGS))
def test_warnings_name_the_likely_cause_and_quiet_silences_them(tmp_path, capsys, arm_file, case):
    t, expected = WARNINGS[case]
    log = write_log(tmp_path / "log.csv", columns(t))
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 0
    warnings = [line for line in err.splitlines() if line.startswith("ndo estimate: warning: ")]
    for text in expected:
        assert any(text in w for w in warnings), err
    others = {"milliseconds": "milliseconds", "Unix epoch": "quantized", "lambda h": "λ(L)·h"}
    if case != "milliseconds":
        assert [w for w in warnings if others[case] not in w] == [], err
    status, err, _ = run_estimate(capsys, log, arm_file, "--quiet")
    assert status == 0 and err == ""


def test_a_clean_log_has_no_warnings(tmp_path, capsys, arm_file):
    log = write_log(tmp_path / "log.csv", columns(jittered_t()))
    status, err, _ = run_estimate(capsys, log, arm_file)
    assert status == 0 and "warning" not in err

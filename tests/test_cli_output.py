"""The command line never loses or changes what the user has: where -o,
--figure and --out write, how, and what is left after an error, a signal or
a closed pipe."""

import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import ndo
from ndo import output
from ndo.cli import main

NAMES = "t,theta1,theta2,dtheta1,dtheta2,u1,u2"


def write_log(path, rows=2000):
    t = np.arange(rows) * 1e-3
    cols = [t, 0.5 * np.sin(t), 0.3 * np.sin(2 * t), 0.5 * np.cos(t), 0.6 * np.cos(2 * t)]
    cols += [np.sin(3 * t), 0.5 * np.cos(t)]
    with open(path, "w") as f:
        f.write(NAMES + "\n")
        np.savetxt(f, np.column_stack(cols), delimiter=",", fmt="%.17g")
    return str(path)


@pytest.fixture
def arm_file(tmp_path):
    a = ndo.TwoLinkArm.default()
    path = tmp_path / "arm.toml"
    path.write_text(f"[arm]\nj1 = {a.j1!r}\nj2 = {a.j2!r}\nj3 = {a.j3!r}\nx = {a.x!r}\n")
    return str(path)


@pytest.fixture
def log(tmp_path):
    return write_log(tmp_path / "log.csv")


@pytest.fixture
def expected(tmp_path, log, arm_file):
    """The output of a plain run to a new file."""
    out = tmp_path / "expected.csv"
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    return out.read_bytes()


def temp_files(*directories):
    return [
        name for d in directories for name in os.listdir(d) if name.startswith(output.TEMP_PREFIX)
    ]


def run_cli(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "ndo", *args], capture_output=True, check=False, **kwargs
    )


# --- the output is never an input -------------------------------------------------------


@pytest.mark.parametrize("spelling", ["same", "dot", "symlink", "hard link", "arm", "arm link"])
def test_an_output_that_is_an_input_is_refused(
    tmp_path, monkeypatch, capsys, log, arm_file, spelling
):
    monkeypatch.chdir(tmp_path)
    if spelling in ("symlink", "arm link"):
        os.symlink(log if spelling == "symlink" else arm_file, "link")
    if spelling == "hard link":
        os.link(log, "link")
    out = {
        "same": log,
        "dot": "./log.csv",
        "symlink": "link",
        "hard link": "link",
        "arm": arm_file,
        "arm link": "link",
    }[spelling]
    before = {p: Path(p).read_bytes() for p in (log, arm_file)}
    assert main(["estimate", "log.csv", "--arm", arm_file, "-o", out]) == 2
    err = capsys.readouterr().err
    assert f"-o {out} is the " in err and "does not overwrite its input" in err
    assert {p: Path(p).read_bytes() for p in (log, arm_file)} == before
    assert not temp_files(tmp_path)


def test_simulate_refuses_to_overwrite_its_arm_file(tmp_path, capsys, arm_file):
    before = Path(arm_file).read_bytes()
    assert main(["simulate", "--arm", arm_file, "--duration", "0.1", "-o", arm_file]) == 2
    assert "is the arm file" in capsys.readouterr().err
    assert Path(arm_file).read_bytes() == before


# --- the output goes where the user pointed -----------------------------------------------


def test_a_symlink_is_followed_and_stays_a_link(tmp_path, log, arm_file, expected):
    real = tmp_path / "real.csv"
    real.write_text("old\n")
    real.chmod(0o640)
    link = tmp_path / "link.csv"
    link.symlink_to(real.name)
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == real.name
    assert real.read_bytes() == expected
    assert stat.S_IMODE(real.stat().st_mode) == 0o640


def test_a_dangling_symlink_creates_its_target(tmp_path, log, arm_file, expected):
    link = tmp_path / "link.csv"
    link.symlink_to("new.csv")
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(link)]) == 0
    assert link.is_symlink() and (tmp_path / "new.csv").read_bytes() == expected


def test_an_existing_file_is_replaced_atomically_keeping_mode_and_owner(
    tmp_path, log, arm_file, expected
):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    out.chmod(0o604)
    if os.geteuid() == 0:
        os.chown(out, 12345, 23456)
    before = out.stat()
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    after = out.stat()
    assert out.read_bytes() == expected
    assert after.st_ino != before.st_ino  # a new file renamed over the old one
    assert stat.S_IMODE(after.st_mode) == 0o604
    assert (after.st_uid, after.st_gid) == (before.st_uid, before.st_gid)
    assert not temp_files(tmp_path)


def test_a_new_file_gets_the_usual_mode(tmp_path, log, arm_file):
    old = os.umask(0o027)
    try:
        out = tmp_path / "new.csv"
        assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o640


def test_a_file_with_hard_links_is_rewritten_in_place(tmp_path, log, arm_file, expected):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    other = tmp_path / "other.csv"
    os.link(out, other)
    inode = out.stat().st_ino
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    assert out.stat().st_ino == inode and out.stat().st_nlink == 2
    assert other.read_bytes() == expected


@pytest.mark.skipif(os.geteuid() != 0, reason="needs a file owned by someone else")
def test_an_owner_a_rename_cannot_keep_means_an_in_place_rewrite(
    tmp_path, monkeypatch, log, arm_file, expected
):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    os.chown(out, 12345, 23456)
    inode = out.stat().st_ino

    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(output.os, "fchown", refuse)
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(out)]) == 0
    assert out.stat().st_ino == inode
    assert (out.stat().st_uid, out.stat().st_gid) == (12345, 23456)
    assert out.read_bytes() == expected
    assert not temp_files(tmp_path)


def test_a_fifo_is_written_not_replaced(tmp_path, log, arm_file, expected):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(fifo)]) == 0
    reader.join(timeout=60)
    assert received == [expected]
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    assert not temp_files(tmp_path)


def test_dev_null_is_written_not_replaced(log, arm_file):
    # Checked without writing first: replacing the real /dev/null would break the machine.
    with output.OutputTarget("/dev/null") as target:
        assert target.how == "direct"
    assert main(["estimate", log, "--arm", arm_file, "-q", "-o", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)


def test_anything_under_dev_or_proc_is_written_in_place(tmp_path, monkeypatch, log, arm_file):
    fake_dev = tmp_path / "dev"
    fake_dev.mkdir()
    monkeypatch.setattr(output, "_SPECIAL_DIRS", (str(fake_dev),))
    node = fake_dev / "node"
    node.write_text("old\n")
    inode = node.stat().st_ino
    link = tmp_path / "link"
    link.symlink_to(node)
    for path in (node, link):
        assert main(["estimate", log, "--arm", arm_file, "-q", "-o", str(path)]) == 0
        assert node.stat().st_ino == inode and node.read_text().startswith("t,d1_hat")
    assert not temp_files(fake_dev)


def test_dev_stdout_writes_to_stdout_whatever_it_is(tmp_path, log, arm_file, expected):
    piped = run_cli("estimate", log, "--arm", arm_file, "-q", "-o", "/dev/stdout")
    assert piped.returncode == 0, piped.stderr
    assert piped.stdout == expected
    # stdout a regular file: it is written through the link, not replaced.
    target = tmp_path / "redirected.csv"
    to_stdout = ["-o", "/dev/stdout"]
    with open(target, "wb") as f:
        inode = os.fstat(f.fileno()).st_ino
        done = subprocess.run(
            [sys.executable, "-m", "ndo", "estimate", log, "--arm", arm_file, "-q", *to_stdout],
            stdout=f,
            check=False,
        )
    assert done.returncode == 0
    assert target.stat().st_ino == inode and target.read_bytes() == expected
    assert not temp_files(tmp_path)


def test_dash_writes_stdout_and_reads_stdin(tmp_path, log, arm_file, expected):
    with open(log, "rb") as f:
        done = subprocess.run(
            [sys.executable, "-m", "ndo", "estimate", "-", "--arm", arm_file, "-o", "-"],
            stdin=f,
            capture_output=True,
            check=False,
        )
    assert done.returncode == 0, done.stderr
    assert done.stdout == expected
    assert b"<stdin>: 2000 rows" in done.stderr


def test_stdout_gets_nothing_unless_the_result_is_complete(tmp_path, capsys, arm_file):
    log = tmp_path / "log.csv"
    write_log(log)
    lines = log.read_text().splitlines()
    lines[1990] = lines[1990].replace(",", ",x", 1)  # near the end: most rows are computed
    log.write_text("\n".join(lines) + "\n")
    assert main(["estimate", str(log), "--arm", arm_file]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "log.csv:1991:2: theta1 = 'x" in captured.err


# --- an error names the user's path -----------------------------------------------------


def test_an_unwritable_output_is_named_by_the_users_path(
    tmp_path, monkeypatch, capsys, log, arm_file
):
    monkeypatch.chdir(tmp_path)
    os.mkdir("adir")
    open("afile", "w").close()
    for out, reason in (
        ("adir", "Is a directory"),
        ("afile/out.csv", "Not a directory"),
        ("missing/out.csv", "No such file or directory"),
    ):
        assert main(["estimate", log, "--arm", arm_file, "-o", out]) == 2
        err = capsys.readouterr().err
        assert err == f"ndo estimate: error: cannot write {out}: {reason}\n"
    assert not temp_files(tmp_path, tmp_path / "adir")


# --- a closed pipe and signals ---------------------------------------------------------


def test_a_closed_pipe_ends_quietly_with_status_141(tmp_path, arm_file):
    log = write_log(tmp_path / "long.csv", rows=20_000)  # far more than a pipe holds
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = dict(os.environ, TMPDIR=str(scratch))
    with subprocess.Popen(
        [sys.executable, "-m", "ndo", "estimate", log, "--arm", arm_file],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    ) as child:
        assert child.stdout.readline() == b"t,d1_hat,d2_hat\n"
        child.stdout.close()  # as `| head -1` does
        status = child.wait(timeout=120)
        err = child.stderr.read().decode()
    assert status == 141, err
    assert "Traceback" not in err and "Exception" not in err and "error" not in err
    assert os.listdir(scratch) == []
    assert not temp_files(tmp_path)


def _wait_for_temp_file(directory, child):
    while not temp_files(directory):
        assert child.poll() is None, child.stderr.read()
        time.sleep(0.01)


@pytest.mark.parametrize(
    "signum, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["TERM", "INT"]
)
def test_a_signal_leaves_the_old_output_and_no_temp_file(tmp_path, log, arm_file, signum, status):
    """The command is stopped while it works: it reads a log from a pipe that
    is kept open, so that it waits for more rows for as long as the test
    wants, with its output's temporary file already made."""
    out = tmp_path / "out.csv"
    out.write_text("old output\n")
    # Python only turns SIGINT into KeyboardInterrupt where it is not ignored,
    # and a test runner may have started this process with it ignored.
    code = (
        "import signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "from ndo.cli import main\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    with subprocess.Popen(
        [sys.executable, "-c", code, "estimate", "-", "--arm", arm_file, "-o", str(out)],
        stdin=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as child:
        with open(log, "rb") as f:
            child.stdin.write(f.read(50_000))  # the header and some rows; more may come
        child.stdin.flush()
        _wait_for_temp_file(tmp_path, child)
        child.send_signal(signum)
        assert child.wait(timeout=60) == status
        child.stdin.close()
        err = child.stderr.read().decode()
    assert "Traceback" not in err and "error" not in err
    assert out.read_text() == "old output\n"
    assert not temp_files(tmp_path)


def test_sigterm_is_handled_by_the_entry_point(tmp_path, log, arm_file):
    out = tmp_path / "out.csv"
    with subprocess.Popen(
        [sys.executable, "-m", "ndo", "estimate", "-", "--arm", arm_file, "-o", str(out)],
        stdin=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as child:
        child.stdin.write(b"t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n")
        child.stdin.flush()
        _wait_for_temp_file(tmp_path, child)
        child.terminate()
        assert child.wait(timeout=60) == 143
        child.stdin.close()
    assert not out.exists() and not temp_files(tmp_path)


# --- ndo simulate --figure and ndo paper --out ------------------------------------------


def test_simulate_writes_the_log_and_the_figure_together(tmp_path):
    out, fig = tmp_path / "sim.csv", tmp_path / "sim.png"
    assert main(["simulate", "-o", str(out), "--duration", "0.2", "--figure", str(fig)]) == 0
    assert out.stat().st_size > 0 and fig.read_bytes().startswith(b"\x89PNG")
    assert not temp_files(tmp_path)


@pytest.mark.parametrize("case", ["bad directory", "bad format", "render fails"])
def test_a_failed_figure_writes_nothing_at_all(tmp_path, monkeypatch, capsys, case):
    out = tmp_path / "sim.csv"
    out.write_text("old log\n")
    fig = {
        "bad directory": tmp_path / "missing" / "sim.png",
        "bad format": tmp_path / "sim.xyz",
        "render fails": tmp_path / "sim.png",
    }[case]
    if case == "render fails":
        from ndo import plotting

        def broken(*args, **kwargs):
            raise RuntimeError("the renderer failed")

        monkeypatch.setattr(plotting, "simulation", broken)
    argv = ["simulate", "-o", str(out), "--duration", "0.2", "--figure", str(fig)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "ndo simulate: error: " in err and output.TEMP_PREFIX not in err
    assert out.read_text() == "old log\n"
    assert not fig.exists()
    assert not temp_files(tmp_path)


def test_the_log_and_the_figure_cannot_be_the_same_file(tmp_path, capsys):
    path = tmp_path / "sim.png"
    assert main(["simulate", "-o", str(path), "--duration", "0.2", "--figure", str(path)]) == 2
    assert "are the same file" in capsys.readouterr().err
    assert not path.exists() and not temp_files(tmp_path)
    assert main(["simulate", "--duration", "0.2", "--figure", "-"]) == 2
    captured = capsys.readouterr()
    assert "cannot both write to stdout" in captured.err and captured.out == ""


def test_the_figure_names_the_simulated_run(tmp_path, monkeypatch):
    from ndo import plotting

    seen = []
    draw = plotting.simulation

    def spy(sim, **kwargs):
        seen.append(plotting.describe(sim))
        return draw(sim, **kwargs)

    monkeypatch.setattr(plotting, "simulation", spy)
    argv = ["simulate", "-o", str(tmp_path / "s.csv"), "--figure", str(tmp_path / "s.svg")]
    argv += ["--duration", "0.2", "--c", "2", "--method", "zoh", "--compensation"]
    argv += ["--noise", "0.01", "--filter", "lowpass:40"]
    assert main(argv) == 0
    assert seen == [
        "c = 2 (zoh), h = 1 ms, velocity noise 0.01 rad/s RMS, first-order low-pass velocity "
        "filter at 40 Hz, compensation on"
    ]
    assert (tmp_path / "s.svg").read_text().lstrip().startswith("<?xml")


def test_a_figure_without_matplotlib_is_an_error_naming_the_extra(tmp_path):
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "from ndo.cli import main\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    out, fig = tmp_path / "sim.csv", tmp_path / "sim.png"
    done = subprocess.run(
        [sys.executable, "-c", code, "simulate", "-o", str(out), "--figure", str(fig)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert "pip install 'ndo[plot]'" in done.stderr
    assert not out.exists() and not fig.exists()


def test_paper_puts_nothing_in_place_when_it_fails(tmp_path, monkeypatch, capsys):
    from ndo import paper

    out = tmp_path / "paper"
    out.mkdir()
    (out / "metrics.json").write_text("old metrics\n")

    def half_done(directory, **kwargs):
        (tmp_path / "scratch").write_text(directory)
        with open(os.path.join(directory, "metrics.json"), "w") as f:
            f.write("{}\n")
        with open(os.path.join(directory, "fig08_position.png"), "wb") as f:
            f.write(b"\x89PNG partial")
        raise ndo.SimulationError("the plant diverged")

    monkeypatch.setattr(paper, "run", half_done)
    assert main(["paper", "--out", str(out)]) == 2
    assert "the plant diverged" in capsys.readouterr().err
    assert sorted(os.listdir(out)) == ["metrics.json"]
    assert (out / "metrics.json").read_text() == "old metrics\n"
    assert not os.path.exists((tmp_path / "scratch").read_text())  # the scratch is gone


def test_paper_puts_each_file_in_place_once_all_are_made(tmp_path, monkeypatch, capsys):
    from ndo import paper

    committed = []
    real_commit = output.OutputTarget.commit

    def commit(self):
        # Every file is staged before the first is put in place.
        assert len(temp_files(out)) == 2 - len(committed)
        committed.append(os.path.basename(self.path))
        real_commit(self)

    def run(directory, **kwargs):
        for name in ("metrics.json", "fig08_position.png"):
            with open(os.path.join(directory, name), "w") as f:
                f.write(name)
        return "the metrics"

    monkeypatch.setattr(output.OutputTarget, "commit", commit)
    monkeypatch.setattr(paper, "run", run)
    monkeypatch.setattr(paper, "print_table", lambda metrics, out: out.write(metrics + "\n"))
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out)]) == 0
    assert committed == ["fig08_position.png", "metrics.json"]
    assert (out / "metrics.json").read_text() == "metrics.json"
    stdout = capsys.readouterr().out
    assert stdout == f"the metrics\n\nmetrics: {out / 'metrics.json'}\n"
    assert not temp_files(out)


def test_paper_stopped_before_the_end_puts_nothing_in_place(tmp_path, monkeypatch):
    from ndo import paper

    def run(directory, **kwargs):
        with open(os.path.join(directory, "metrics.json"), "w") as f:
            f.write("{}\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(paper, "run", run)
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out)]) == 130
    assert os.listdir(out) == []

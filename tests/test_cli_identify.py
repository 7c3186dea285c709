"""ndo identify and ndo estimate --subtract-friction, on a MuJoCo log of the two-link arm."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mujoco_arm
import ndo
from identification_logs import DAMPING, EXCITATION, FRICTIONLOSS, LINKS
from identification_logs import run as _run
from ndo import armfile
from ndo.cli import main

PRIOR = """\
[arm]
j1 = {0!r}
j2 = {1!r}
j3 = {2!r}
x = {3!r}
g1 = {4!r}
g2 = {5!r}
"""


def _write_log(path, run) -> None:
    n = run.theta.shape[1]
    header = ["t", *(f"theta{i + 1}" for i in range(n)), *(f"dtheta{i + 1}" for i in range(n))]
    header += [f"u{i + 1}" for i in range(n)]
    data = np.column_stack([run.t, run.theta, run.dtheta, run.u])
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("identify")
    run = _run(EXCITATION, 12.0)
    log = tmp / "excitation.csv"
    _write_log(log, run)
    prior = tmp / "prior.toml"
    prior.write_text(PRIOR.format(*(float(v) for v in LINKS.ndo_arm().parameters * 1.05)))
    return run, str(log), str(prior), tmp


def test_identify_writes_the_arm_that_python_identifies(files, capsys):
    run, log, prior, tmp = files
    out = tmp / "identified.toml"
    assert main(["identify", log, "--arm", prior, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "condition number" in err and f"wrote {out}" in err
    text = out.read_text()
    assert text.startswith("# identified by ndo identify from")
    loaded = armfile.load(str(out))
    # The same numbers as ndo.identify on the same rows, bit for bit (repr round trip).
    python = ndo.identify(
        armfile.load(prior).arm, run.theta, run.dtheta, run.u, t=run.t, window=0.2
    )
    assert loaded.arm == python.arm
    assert np.array_equal(loaded.friction.parameters(), python.friction.parameters())
    # And close to MuJoCo's friction.
    assert np.allclose(loaded.friction.coulomb, FRICTIONLOSS, rtol=0.02)
    assert np.allclose(loaded.friction.viscous, DAMPING, rtol=0.02)


def test_subtract_friction_feeds_u_minus_the_friction_model(files, capsys):
    run, log, prior, tmp = files
    identified = tmp / "identified2.toml"
    assert main(["identify", log, "--arm", prior, "-q", "-o", str(identified)]) == 0
    plain, rest = tmp / "plain.csv", tmp / "rest.csv"
    assert main(["estimate", log, "--arm", str(identified), "-q", "-o", str(plain)]) == 0
    assert (
        main(
            [
                "estimate",
                log,
                "--arm",
                str(identified),
                "--subtract-friction",
                "-q",
                "-o",
                str(rest),
            ]
        )
        == 0
    )
    spec = armfile.load(str(identified))
    expected = ndo.Observer(spec.arm, c=ndo.DEFAULT_C, dt=1e-3).run(
        run.theta, run.dtheta, run.u - spec.friction.torque(run.dtheta)
    )
    got = np.genfromtxt(rest, delimiter=",", names=True)
    d_hat = np.column_stack([got["d1_hat"], got["d2_hat"]])
    np.testing.assert_allclose(d_hat, expected, rtol=1e-12, atol=1e-12)
    # Without the friction the estimate is the friction (d = −F) plus a little;
    # with it, a fraction of that.
    whole = np.genfromtxt(plain, delimiter=",", names=True)
    whole_rms = np.sqrt(np.mean(whole["d1_hat"][100:] ** 2))
    rest_rms = np.sqrt(np.mean(d_hat[100:, 0] ** 2))
    assert rest_rms < 0.2 * whole_rms, (rest_rms, whole_rms)


def test_subtract_friction_needs_a_friction_table(files, capsys):
    _, log, prior, tmp = files
    code = main(["estimate", log, "--arm", prior, "--subtract-friction", "-o", str(tmp / "x.csv")])
    assert code == 2
    assert "--subtract-friction" in capsys.readouterr().err
    assert not (tmp / "x.csv").exists()


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("[friction]\ncoulomb = [0.1]\n", "must list 2 numbers"),
        ("[friction]\nviscous = -0.1\n", "viscous of joint 1 = -0.1 must be finite and >= 0"),
        ("[friction]\nstiction = 0.1\n", "unknown key 'stiction'"),
    ],
)
def test_bad_friction_tables_name_the_key(files, tmp_path, capsys, table, message):
    _, log, prior, _ = files
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(prior).read_text() + table)
    assert main(["estimate", log, "--arm", str(bad), "-o", str(tmp_path / "x.csv")]) == 2
    assert message in capsys.readouterr().err


def test_a_log_too_short_to_identify_exits_2(files, tmp_path, capsys):
    run, _, prior, _ = files
    short = tmp_path / "short.csv"
    cut = mujoco_arm.Run(
        run.t[:100],
        run.theta[:100],
        run.dtheta[:100],
        run.theta_ref[:100],
        run.u[:100],
        run.d[:100],
        run.d_mean[:100],
        run.load[:100],
    )
    _write_log(short, cut)
    assert main(["identify", str(short), "--arm", prior, "-o", str(tmp_path / "i.toml")]) == 2
    assert "at least twice as long" in capsys.readouterr().err
    assert not (tmp_path / "i.toml").exists()

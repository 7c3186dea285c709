"""SerialArm.from_urdf on bad files and bad chain choices: each error names the element,
its line and the problem, and fixed links are merged by the parallel-axis theorem."""

from __future__ import annotations

import numpy as np
import pytest

import ndo


def _link(name: str, mass: float = 1.0, inertia: str = 'ixx="0.01" iyy="0.01" izz="0.01"') -> str:
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="{mass}"/>'
        f'<inertia {inertia} ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )


def _joint(name: str, parent: str, child: str, kind: str = "revolute", extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>{extra}</joint>'
    )


def _robot(*parts: str) -> str:
    return '<robot name="test">\n' + "\n".join(parts) + "\n</robot>"


TWO = [
    '<link name="base"/>',
    _link("a"),
    _link("b"),
    _joint("j1", "base", "a"),
    _joint("j2", "a", "b"),
]


def _error(text: str, **kw) -> ndo.UrdfError:
    with pytest.raises(ndo.UrdfError) as info:
        ndo.SerialArm.from_urdf_string(text, **kw)
    return info.value


def test_a_plain_chain_reads():
    arm = ndo.SerialArm.from_urdf_string(_robot(*TWO))
    assert arm.joint_names == ["j1", "j2"]
    assert arm.links == ("base", "b")
    assert arm.body_links == [["a"], ["b"]]


def test_a_fixed_link_merges_by_the_parallel_axis_theorem():
    """A 2 kg point 0.3 m out along x, fixed to b, shifts b's centre of mass and adds its
    m·d² to the inertia about the new centre."""
    extra = '<link name="tool"><inertial><mass value="2"/>'
    extra += '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    fixed = (
        '<joint name="f" type="fixed"><parent link="b"/><child link="tool"/>'
        '<origin xyz="0.3 0 0"/></joint>'
    )
    arm = ndo.SerialArm.from_urdf_string(_robot(*TWO, extra, fixed))
    assert arm.body_links == [["a"], ["b", "tool"]]
    assert arm.mass[1] == pytest.approx(3.0)
    com = np.array([0.0, 0.0, 0.1]) * 1 / 3 + np.array([0.3, 0.0, 0.0]) * 2 / 3
    np.testing.assert_allclose(arm.com[1], com, atol=1e-15)
    # Two points, 1 kg at c1 and 2 kg at c2, about their common centre.
    c1, c2 = np.array([0.0, 0.0, 0.1]), np.array([0.3, 0.0, 0.0])
    expected = np.diag([0.01, 0.01, 0.01])
    for m, c in ((1.0, c1), (2.0, c2)):
        d = c - com
        expected = expected + m * (d @ d * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(arm.body_inertia[1], expected, atol=1e-15)


def test_a_branch_without_a_tip_names_the_link_and_branches():
    text = _robot(*TWO, _link("c"), _joint("j3", "a", "c"))
    err = _error(text)
    assert 'link "a"' in str(err) and "b, c" in str(err) and "line" in str(err)
    assert err.argument == "tip"
    arm = ndo.SerialArm.from_urdf_string(text, tip="c")
    assert arm.joint_names == ["j1", "j3"]
    assert arm.locked_joints == ["j2"]


def test_a_moving_body_without_inertial_is_an_error():
    text = _robot('<link name="base"/>', _link("a"), '<link name="b"/>', *TWO[3:])
    err = _error(text)
    assert 'joint "j2"' in str(err) and "<inertial>" in str(err)


def test_a_mimic_joint_on_the_chain_is_an_error():
    mimic = _joint("j2", "a", "b", extra='<mimic joint="j1"/>')
    err = _error(_robot(*TWO[:4], mimic))
    assert 'joint "j2"' in str(err) and "mimics" in str(err)


def test_a_floating_joint_on_the_chain_is_an_error():
    err = _error(_robot(*TWO[:4], _joint("j2", "a", "b", kind="floating")))
    assert 'joint "j2"' in str(err) and "floating" in str(err)


def test_an_unphysical_inertia_is_an_error():
    bad = _link("b", inertia='ixx="0.01" iyy="0.01" izz="0.05"')
    err = _error(_robot(*TWO[:2], bad, *TWO[3:]))
    assert 'link "b"' in str(err) and "triangle" in str(err)
    negative = _link("b", inertia='ixx="-0.01" iyy="0.01" izz="0.01"')
    err = _error(_robot(*TWO[:2], negative, *TWO[3:]))
    assert "positive semi-definite" in str(err)


def test_unknown_base_or_tip_is_an_error_naming_it():
    err = _error(_robot(*TWO), tip="nowhere")
    assert err.argument == "tip" and '"nowhere"' in str(err)
    err = _error(_robot(*TWO), base="nowhere")
    assert err.argument == "base"
    err = _error(_robot(*TWO), base="b", tip="a")
    assert "not below" in str(err)


def test_bad_numbers_and_xml_name_the_place():
    bad = _robot(*TWO).replace('xyz="0 0 0.2"', 'xyz="0 zero 0.2"', 1)
    err = _error(bad)
    assert 'joint "j1"' in str(err) and "zero" in str(err) and "line" in str(err)
    assert "XML" in str(_error("<robot><link></robot>"))
    assert "<robot>" in str(_error("<model/>"))
    missing_mass = _robot(*TWO).replace('<mass value="1.0"/>', "", 1)
    assert "<mass>" in str(_error(missing_mass))


def test_a_missing_file_is_an_os_error():
    with pytest.raises(OSError, match=r"nowhere\.urdf"):
        ndo.SerialArm.from_urdf("/nonexistent/nowhere.urdf")


def test_too_many_joints_are_refused_with_the_count():
    n = ndo.MAX_JOINTS + 1
    parts = ['<link name="l0"/>']
    for i in range(1, n + 1):
        parts += [_link(f"l{i}"), _joint(f"j{i}", f"l{i - 1}", f"l{i}")]
    err = _error(_robot(*parts))
    assert f"{n} moving joints" in str(err)

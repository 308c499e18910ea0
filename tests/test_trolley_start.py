"""``initial.trolley_position``: the trolley starting anywhere on the rail, on both cranes.

The crane is translation-invariant along the rail (the rail profile aside: off by default), so a start at
Y must be the start at the MJCF's position moved by Y: the same cable tensions, the spreader under the
trolley, the belt drive's angles taking up the travel (no belt starts stretched), and the same (absence
of) motion when released. Moves and checks must count from the new start.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

import quaycrane_mj as qc
from quaycrane_mj.model import load
from quaycrane_mj.simulate import prepare
from quaycrane_mj.statics import travel_chain, travel_chain_pose

from .conftest import ROOT, SCENE

STS = ROOT / "mjcf" / "sts_65t" / "scene.xml"
#: (scene, the MJCF's trolley Y, starts to test): 0.5 m on the scaled crane (rail -0.9 .. 0.9 m); on the STS
#: crane (parked at y = 30 m, rail -55 .. 65 m) a few metres waterside, over the quay lane and both rail ends.
CASES = [(SCENE, 0.0, [0.5, -0.9, 0.9]), (STS, 30.0, [33.0, -15.0, 65.0, -55.0])]
IDS = ["scaled", "sts_65t"]


def _prepared(base, y):
    crane = dataclasses.replace(base, model=copy.copy(base.model))
    return prepare(crane, trolley_position=y)


def _belt_lengths(run):
    """Length minus MJCF length (m) of every fixed tendon of the trolley's drive chain."""
    m, d = run.model, run.data
    _, tendons = travel_chain(m, int(m.jnt_dofadr[m.joint("trolley_travel").id]))
    return np.array([d.ten_length[t] - m.tendon_length0[t] for t in tendons])


@pytest.mark.parametrize("scene,y_mjcf,starts", CASES, ids=IDS)
def test_statics_at_any_rail_position_is_the_mjcf_start_moved_along_the_rail(scene, y_mjcf, starts):
    base = load(scene)
    ref = _prepared(base, None)
    m = ref.model
    tb, sp = m.body("trolley").id, base.spreader_body
    ref_belts = _belt_lengths(ref)
    assert ref.data.xpos[tb, 1] == pytest.approx(y_mjcf, abs=1e-6)
    for y in starts:
        run = _prepared(base, y)
        d = run.data
        # the statics' tensions are translation-invariant: equal to 1e-9 relative (float64 rounding: ~1e-15)
        np.testing.assert_allclose(run.init.tension, ref.init.tension, rtol=1e-9, atol=0)
        np.testing.assert_allclose(run.init.motor_torque, ref.init.motor_torque, rtol=1e-9,
                                   atol=1e-9 * np.abs(ref.init.motor_torque).max())
        # the trolley where asked (the belts' static stretch under the load's horizontal force moves it by what
        # it moves at the MJCF's start: 2.3e-7 m on the STS crane, 0 on the scaled one) and the spreader under it
        assert d.xpos[tb, 1] - y == pytest.approx(ref.data.xpos[tb, 1] - y_mjcf, abs=1e-9)
        assert d.xipos[sp, 1] == pytest.approx(y, abs=1e-9)
        assert d.xipos[sp, 0] == pytest.approx(ref.data.xipos[sp, 0], abs=1e-12)
        assert d.xipos[sp, 2] == pytest.approx(ref.data.xipos[sp, 2], abs=1e-12)
        # every belt of the trolley's drive at the length it has at the MJCF's start (not stretched by the travel)
        np.testing.assert_allclose(_belt_lengths(run), ref_belts, rtol=0, atol=1e-12)


@pytest.mark.parametrize("scene,y_mjcf,starts", CASES, ids=IDS)
def test_belt_drive_angles_keep_every_belt_at_its_mjcf_length(scene, y_mjcf, starts):
    """The least-squares solve over the fixed tendons' coefficients, before the statics: exact."""
    m = load(scene).model
    dof = int(m.jnt_dofadr[m.joint("trolley_travel").id])
    dofs, tendons = travel_chain(m, dof)
    assert len(tendons) >= 1 and len(dofs) >= 2  # the belts and the pulleys / drive wheels of the MJCF
    motor_dof = int(m.jnt_dofadr[m.actuator_trnid[m.actuator("motor_trolley").id, 0]])
    assert motor_dof in dofs  # the motor's shaft turns with the trolley
    for y in starts:
        others, q, stretch = travel_chain_pose(m, dof, y - y_mjcf)
        assert np.abs(stretch).max() < 1e-12
        # the motor's shaft turned by travel / (the belt's radius ratio): closed form from its belt coefficient
        for t in tendons:
            coefs = {int(m.jnt_dofadr[m.wrap_objid[k]]): float(m.wrap_prm[k])
                     for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t])}
            if set(coefs) == {dof, motor_dof}:
                want = -coefs[dof] * (y - y_mjcf) / coefs[motor_dof]
                assert q[list(others).index(motor_dof)] == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("scene,y", [(SCENE, 0.5), (STS, 33.0), (STS, -50.0)], ids=["scaled", "sts_33", "sts_-50"])
@pytest.mark.parametrize("driven", [False, True], ids=["braked", "motor_at_0"])
def test_released_at_a_rail_position_the_crane_stays_at_rest(scene, y, driven):
    """0.5 s parked (brake on) or with the trolley motor at speed 0 (brake off): the trolley stays within
    1e-6 m; the spreader's sway relative to the trolley is the one at the MJCF's start (1e-9 m: translation
    invariance) and, on the scaled crane, below 1e-6 m. On the STS crane the spreader creeps 6.7e-6 m in
    0.5 s at the MJCF's own start already (a property of that model, not of the start position), so the
    bound there is the MJCF start's motion."""
    motors = {"motor_trolley": qc.MotorCommand(speed=((0.0, 0.0),), brake=False)} if driven else {}
    kw = dict(duration=0.5, motors=motors, record_rate=100)

    def motion(res):
        ty, sy = res["trolley_y"], res["spreader_y"]
        return np.abs(ty - ty[0]).max(), np.abs((sy - ty) - (sy[0] - ty[0])).max()

    res = qc.simulate(scene, trolley_position=y, **kw)
    assert res.info["trolley_position"] == y
    assert res["trolley_y"][0] == pytest.approx(y, abs=1e-6)
    dy, sway = motion(res)
    dy0, sway0 = motion(qc.simulate(scene, **kw))
    assert dy < 1e-6
    assert abs(dy - dy0) < 1e-9 and abs(sway - sway0) < 1e-9
    if scene == SCENE:
        assert sway < 1e-6


def test_rail_profile_is_read_under_the_start_position():
    """With a rail profile on, the wheel springs' rest lengths at t = 0 are the rail heights under the
    wheels at the start: Z(y) = A sin(2 pi (y + y_w) / lambda), y_w = +/-0.2 m (the wheels' pitch coefficient)."""
    A, lam, y = 1e-4, 0.5, 0.3
    base = load(SCENE)
    crane = dataclasses.replace(base, model=copy.copy(base.model))
    run = prepare(crane, params={"rail.amplitude": A, "rail.wavelength": lam}, trolley_position=y)
    m = run.model
    for name, yw in (("wheel_front", 0.2), ("wheel_rear", -0.2)):
        want = A * np.sin(2 * np.pi * (y + yw) / lam)
        assert m.tendon_lengthspring[m.tendon(name).id, 0] == pytest.approx(want, abs=1e-15)
    # the cables' tensions do not depend on the rail under the trolley (they carry the spreader)
    ref = prepare(dataclasses.replace(base, model=copy.copy(base.model)))
    np.testing.assert_allclose(run.init.tension, ref.init.tension, rtol=1e-9)

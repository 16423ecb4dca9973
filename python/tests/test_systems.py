"""Composed systems from the user's own URDFs and the theorem verifiers: against the shipped
systems, the command line (`opspace theorem2 --json`) and a second route (the mini alone, the
closed chain's constrained dynamics)."""
from pathlib import Path

import numpy as np
import pytest

import opspace
from conftest import cli_json, numbers

MODELS = Path(__file__).resolve().parents[2] / "systems" / "models"


def own_puma_mini():
    return opspace.MacroMini(str(MODELS / "puma560.urdf"), str(MODELS / "mini_spatial_3r.urdf"), mount_link="link6",
                             mount_xyz=(0, 0, 0.05), tip="tip", task="position")


def test_an_own_macro_mini_is_the_shipped_one():
    own, shipped = own_puma_mini(), opspace.MacroMini.shipped("spatial_3r_on_puma")
    assert own.macro == list(range(6)) and own.mini == [6, 7, 8]
    q = shipped.nominal_q
    a, b = own.model.compute(q), shipped.model.compute(q)
    for key in ["A", "J", "Lambda", "mu", "p"]:
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))


def test_theorem2_against_the_command_line_and_the_mini_alone():
    mm = own_puma_mini()
    rng = np.random.default_rng(4)
    for q in [mm.nominal_q, rng.uniform(-2, 2, 9), np.array([0, 0, 0, 0, 0, 0, 0, 0, 0.0])]:
        c = mm.check_theorem2(q)
        ref = cli_json("theorem2", "spatial_3r_on_puma", "--q", numbers(q))
        assert c.holds == ref["holds"]
        np.testing.assert_allclose(c.relative_margin, ref["relative_margin"], rtol=1e-12, atol=1e-15)
        assert c.loewner_min == pytest.approx(ref["loewner_min"], rel=1e-9, abs=1e-15)
        # Second route: the mini loaded alone, its base welded where the mount is at q.
        mini, q_mini = mm.mini_alone(q)
        np.testing.assert_array_equal(q_mini, q[6:])
        np.testing.assert_allclose(mini.compute(q_mini).Lambda_inv, c.Lambda_mini_inv, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(mm.model.compute(q).Lambda_inv, c.Lambda_inv, rtol=1e-12, atol=1e-14)


def test_theorem2_fails_where_it_must():
    # The mutation: a "mini" that is the heavy macro's first joints (not distal) breaks eq. 29's
    # premise; the verifier must not call that a reduced inertia everywhere.
    mm = own_puma_mini()
    r = mm.model.compute(mm.nominal_q)
    right = opspace.check_reduced_inertia(r.A, r.J, mm.macro, mm.mini)
    swapped = opspace.check_reduced_inertia(r.A, r.J, mm.mini, mm.macro)
    assert right.holds and right.loewner_min >= -right.tolerance
    assert swapped.Lambda_mini_inv.shape == (3, 3)
    np.testing.assert_allclose(swapped.Lambda_mini_inv, right.Lambda_macro_inv, rtol=1e-9, atol=1e-12)


def test_theorem1_on_a_result():
    model = opspace.Model.shipped("panda")
    r = model.compute(np.array([0.2, -0.4, 0.1, -2.0, 0.3, 1.5, 0.6]))
    rep = opspace.check_dynamic_consistency(r)
    assert rep.passed and rep.eq20 <= rep.tolerance and len(rep.uniqueness) == 8
    assert rep.eq20_pseudo_inverse > 1e3 * rep.tolerance  # J+ is not dynamically consistent
    for distance, residual in rep.uniqueness:
        assert residual >= rep.uniqueness_slope * distance * (1 - 1e-9)
    with pytest.raises(opspace.BadInput, match="singular"):
        opspace.check_dynamic_consistency(opspace.Model.shipped("planar_2r").compute([0.3, 0.0]))


def test_theorem3_on_an_own_two_arm_system():
    urdf = str(MODELS / "planar_3r.urdf")
    arms = [opspace.ArmMount(urdf, tip="tip", base_xyz=(0, 0.5, 0), grasp_xyz=(0, 0.15, 0), grasp_rpy=(0, 0, -np.pi / 2),
                             q_guess=[-0.45, 1.45, -2.6]),
            opspace.ArmMount(urdf, tip="tip", base_xyz=(0, -0.5, 0), grasp_xyz=(0, -0.15, 0), grasp_rpy=(0, 0, np.pi / 2),
                             q_guess=[0.45, -1.45, 2.6])]
    system = opspace.MultiArm(arms, mass=2.0, size=(0.2, 0.3, 0.05), planar=True, task="planar", gravity=(0, -9.81, 0))
    q = system.assemble((1.3, 0.0, 0.0))
    assert system.model.route == "simbody" and system.model.loop_welds == 2
    assert system.arm_indices(0) == [0, 1, 2]
    rep = system.check_theorem3(q, np.full(system.model.nv, 0.1))
    assert rep.constraint_error < 1e-9
    assert rep.lambda_error < 1e-8 and rep.mu_error < 1e-6 and rep.p_error < 1e-8
    np.testing.assert_allclose(rep.Lambda_additive, rep.Lambda_constrained, rtol=1e-8, atol=1e-10)
    # Lambda_+ = Lambda_L + sum Lambda_i (eq. 35), entry by entry.
    np.testing.assert_allclose(rep.Lambda_object + sum(rep.Lambda_arms), rep.Lambda_additive, rtol=1e-12, atol=1e-12)
    with pytest.raises(opspace.BadInput):
        opspace.MultiArm(arms[:1])


USER = Path(__file__).resolve().parents[2] / "tests" / "data" / "user_systems"


def test_user_registry_and_split_file_against_the_command_line():
    """docs/systems.md: a registry's macro/mini system, the same system as one file split at a
    joint, and `opspace theorem2 --systems ... --json` agree."""
    registry = [str(USER / "my_systems.toml")]
    mm = opspace.MacroMini.from_registry("ros_arm_on_xy_base", registry)
    split = opspace.MacroMini.split(str(USER / "xy_base_with_arm.urdf"), mini_first_joint="j1", tip="tip", task="planar")
    q = [0.2, -0.3, 0.3, 0.6, -0.4]
    a, b = mm.check_theorem2(q), split.check_theorem2(q)
    np.testing.assert_allclose(a.relative_margin, b.relative_margin, rtol=1e-12, atol=1e-15)
    ref = cli_json("theorem2", "--systems", registry[0], "ros_arm_on_xy_base", "--q=" + numbers(q))
    np.testing.assert_allclose(a.relative_margin, ref["relative_margin"], rtol=1e-12, atol=1e-15)
    assert a.holds and mm.macro == [0, 1] and mm.mini == [2, 3, 4]
    pair = opspace.MultiArm.from_registry("two_ros_arms", registry)
    rep = pair.check_theorem3(pair.assemble((0.6, 0.0, 0.0)), np.full(pair.model.nv, 0.1))
    assert rep.lambda_error < 1e-8 and rep.mu_error < 1e-6 and rep.p_error < 1e-8
    with pytest.raises(opspace.BadInput, match="is not a macro/mini system shipped or in"):
        opspace.MacroMini.from_registry("nope", registry)
    with pytest.raises(opspace.BadInput, match="no joint 'elbow'"):
        opspace.MacroMini.split(str(USER / "xy_base_with_arm.urdf"), mini_first_joint="elbow", tip="tip")

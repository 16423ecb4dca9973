"""Model.compute against the command line (`opspace inspect --json`, the C++ route printed as
JSON) on every shipped robot, at seeded configurations, at the limits and at q = 0."""
import numpy as np
import pytest

import opspace
from conftest import cli_json, configurations, numbers

ROBOTS = ["panda", "planar_2r", "planar_3r", "puma560", "stanford_arm"]
MATRICES = ["A", "J", "Lambda_inv", "Lambda", "Jbar", "N_T"]
VECTORS = ["b", "g", "Jdot_qdot", "mu", "p", "Lambda_inv_eigenvalues", "Lambda_eigenvalues"]


def inspect(model, q, qdot, extra=()):
    pt = model.points[0]
    return cli_json("inspect", model.source, "--tip", pt.link, "--point", numbers(pt.point), "--task", pt.task,
                    "--q", numbers(q), "--qdot", numbers(qdot), *extra)


@pytest.mark.parametrize("name", ROBOTS)
def test_every_quantity_matches_the_command_line(name):
    model = opspace.Model.shipped(name)
    assert set(ROBOTS) <= set(opspace.Model.shipped_names())
    rng = np.random.default_rng(7)
    for q in configurations(model, 4, seed=len(name)):
        qdot = rng.uniform(-1, 1, model.nv)
        r = model.compute(q, qdot)
        ref = inspect(model, q, qdot)
        assert ref["joint_names"] == model.joint_names
        for key in MATRICES + VECTORS:
            mine = getattr(r, key)
            if ref[key] is None:
                assert mine is None, key
                continue
            expected = np.array(ref[key], dtype=float)
            assert mine.shape == expected.shape, key
            # The same C++ code printed with round-trip precision: equal to the last bit.
            np.testing.assert_array_equal(mine, expected, err_msg=f"{name} {key}")
        assert r.rank == ref["rank"] and r.singular == ref["singular"]
        assert r.det_JJT == ref["det_JJT"]
        assert r.cond_Lambda_inv == ref["cond_Lambda_inv"] or not np.isfinite(r.cond_Lambda_inv)


def test_the_simbody_route_agrees_with_the_kernel_and_the_command_line():
    kernel = opspace.Model.shipped("puma560")
    simbody = kernel.with_route("simbody")
    assert kernel.route == "kernel" and simbody.route == "simbody"
    q = np.array([0.3, -0.5, 0.8, 0.2, 0.7, -0.4])
    qdot = np.array([0.5, -0.2, 0.3, 0.1, -0.6, 0.2])
    a, b = kernel.compute(q, qdot), simbody.compute(q, qdot)
    ref = inspect(simbody, q, qdot, ("--route", "simbody"))
    for key in ["A", "Lambda", "mu", "p", "Jbar"]:
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(getattr(b, key), np.array(ref[key]))


def test_a_singular_configuration_under_each_policy():
    model = opspace.Model.shipped("planar_2r")
    q = np.array([0.4, 0.0])  # the elbow stretched: rank 1
    exact = model.compute(q)
    assert exact.singular and exact.rank == 1
    for key in ["Lambda", "Jbar", "N_T", "mu", "p", "Lambda_eigenvalues"]:
        assert getattr(exact, key) is None
    ref = inspect(model, q, np.zeros(2))
    assert ref["singular"] and ref["Lambda"] is None
    for policy in ["truncate", "damp:1e-3"]:
        r = model.compute(q, policy=policy)
        ref = inspect(model, q, np.zeros(2), ("--singular-policy", policy))
        np.testing.assert_array_equal(r.Lambda, np.array(ref["Lambda"]))
        assert np.all(np.isfinite(r.Lambda))


def test_several_points_and_an_own_urdf(tmp_path):
    panda = opspace.Model.shipped("panda")
    points = [opspace.OperationalPoint("panda_link8", point=(0, 0, 0.1)),
              opspace.OperationalPoint("panda_link6", task="position")]
    model = opspace.Model.from_urdf(panda.source, points=points)
    q = np.array([0.2, -0.4, 0.1, -2.0, 0.3, 1.5, 0.6])
    rs = model.compute_all(q)
    assert [r.link for r in rs] == ["panda_link8", "panda_link6"]
    assert rs[1].Lambda.shape == (3, 3) and rs[1].task == "vx,vy,vz"
    np.testing.assert_array_equal(rs[1].Lambda, model.compute(q, point=1).Lambda)
    # The same robot loaded from its text: the same numbers.
    text = open(panda.source).read()
    again = opspace.Model.from_urdf_string(text, "panda text", points=points)
    np.testing.assert_array_equal(again.compute(q, point=1).Lambda, rs[1].Lambda)
    assert again.source == "panda text"
    # Data: the Pinocchio-style call fills one per thread.
    data = model.create_data()
    opspace.compute(model, data, q)
    np.testing.assert_array_equal(data.result(1).Lambda, rs[1].Lambda)
    assert data.compute_count == 1


def test_model_properties():
    m = opspace.Model.shipped("panda")
    assert m.nq == m.nv == m.dof == 7
    assert m.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    assert m.lower_limits.shape == (7,) and np.all(m.lower_limits < m.upper_limits)
    assert np.all(m.velocity_limits > 0) and np.all(np.isfinite(m.effort_limits))
    np.testing.assert_array_equal(m.gravity, [0, 0, -9.81])
    assert "panda_link8" in m.link_names
    assert m.route == "kernel" and m.fallback_reason == ""
    pair = opspace.Model.shipped("two_panda")
    assert pair.route == "simbody" and "closed chain" in pair.fallback_reason
    assert pair.loop_welds == 2


def test_inertial_edit_scales_the_dynamics_exactly():
    m = opspace.Model.shipped("puma560")
    q = np.array([0.3, -0.5, 0.8, 0.2, 0.7, -0.4])
    base, heavy = m.compute(q), m.with_inertial_edit(scale=2.0).compute(q)
    np.testing.assert_allclose(heavy.A, 2 * base.A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(heavy.Lambda, 2 * base.Lambda, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(heavy.Jbar, base.Jbar, rtol=1e-9, atol=1e-9)
    # A point mass adds its weight through J_v^T m g.
    pm = m.with_inertial_edit(point_masses=[("link6", 1.5, (0, 0, 0))]).compute(q)
    Jv = m.with_points([opspace.OperationalPoint("link6", task="position")]).compute(q).J
    np.testing.assert_allclose(pm.g - base.g, Jv.T @ np.array([0, 0, 1.5 * 9.81]), rtol=1e-9, atol=1e-9)


def test_the_condition_number_of_A():
    m = opspace.Model.shipped("panda")
    r = m.compute(np.array([0.2, -0.4, 0.1, -2.0, 0.3, 1.5, 0.6]))
    ev = np.linalg.eigvalsh(r.A)
    assert r.cond_A == pytest.approx(ev.max() / ev.min(), rel=1e-9)
    ev = np.linalg.eigvalsh(r.Lambda_inv)
    assert r.cond_Lambda_inv == pytest.approx(ev.max() / ev.min(), rel=1e-6)


@pytest.mark.parametrize("name", ["planar_3r_on_3r", "planar_3r_on_xy", "xy_on_xy", "spatial_3r_on_puma"])
def test_shipped_macro_mini_systems_match_the_command_line(name, tmp_path):
    """The composed system's URDF, given to the command line as a file of its own."""
    mm = opspace.MacroMini.shipped(name)
    path = tmp_path / f"{name}.urdf"
    path.write_text(mm.urdf_xml)
    pt = mm.model.points[0]
    rng = np.random.default_rng(3)
    for q in [mm.nominal_q, rng.uniform(-1, 1, mm.model.nq)]:
        qdot = rng.uniform(-1, 1, mm.model.nv)
        r = mm.model.compute(q, qdot)
        ref = cli_json("inspect", path, "--tip", pt.link, "--point", numbers(pt.point), "--task", pt.task,
                       "--q", numbers(q), "--qdot", numbers(qdot))
        for key in ["A", "b", "g", "J", "Lambda_inv", "Lambda", "mu", "p", "Jbar"]:
            np.testing.assert_array_equal(getattr(r, key), np.array(ref[key]), err_msg=f"{name} {key}")

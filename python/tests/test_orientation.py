"""Orientation representations, the task in x-coordinates, singularity measures and factors,
and the force distribution: against the command line and closed forms."""
import numpy as np
import pytest

import opspace
from conftest import cli_json, numbers


def test_representations_round_trip_and_E_against_finite_differences():
    rng = np.random.default_rng(11)
    for name in opspace.OrientationRepresentation.all():
        rep = opspace.OrientationRepresentation(name)
        for _ in range(5):
            w = rng.normal(size=3)
            R = opspace.OrientationRepresentation("rotvec").to_rotation(rng.normal(size=3))
            x = rep.from_rotation(R)
            np.testing.assert_allclose(rep.to_rotation(x), R, atol=1e-12)
            # x_dot = E(x) w: moving R by w dt changes x by E w dt (central differences).
            h = 1e-6
            Rp = opspace.OrientationRepresentation("rotvec").to_rotation(w * h) @ R
            Rm = opspace.OrientationRepresentation("rotvec").to_rotation(-w * h) @ R
            fd = (rep.from_rotation(Rp, reference=x) - rep.from_rotation(Rm, reference=x)) / (2 * h)
            np.testing.assert_allclose(rep.E(x) @ w, fd, atol=1e-6)
            np.testing.assert_allclose(rep.E_plus(x) @ rep.E(x), np.eye(3), atol=1e-9)


def test_a_representation_singularity_raises():
    rep = opspace.OrientationRepresentation("euler-zyz")
    with pytest.raises(opspace.RepresentationSingularity):
        rep.E([0.1, 0.0, 0.2])  # beta = 0: gimbal lock
    assert rep.margin([0.1, 0.0, 0.2]) == 0.0


@pytest.mark.parametrize("representation", ["quaternion", "euler-zyx", "dcm"])
def test_task_coordinates_against_the_command_line(representation):
    model = opspace.Model.shipped("panda")
    q = np.array([0.2, -0.4, 0.1, -2.0, 0.3, 1.5, 0.6])
    qdot = np.array([0.1, 0.2, -0.1, 0.3, 0.0, -0.2, 0.1])
    tc = model.task_coordinates(q, qdot, representation)
    pt = model.points[0]
    ref = cli_json("inspect", "panda", "--tip", pt.link, "--point", numbers(pt.point), "--q", numbers(q), "--qdot",
                   numbers(qdot), "--orientation", representation)["coordinates"]
    assert tc.names == ref["names"]
    for key in ["x", "xdot", "E_plus", "E", "E_dot", "J", "Jdot_qdot", "Lambda", "mu", "p"]:
        np.testing.assert_array_equal(getattr(tc, key), np.array(ref[key]), err_msg=key)


def test_singularity_measures_and_the_puma_factors():
    puma = opspace.Model.shipped("puma560")
    q = np.array([0.3, -0.5, 0.8, 0.2, 0.7, -0.4])
    r = puma.compute(q)
    svd = opspace.analyze_jacobian(r.J)
    np.testing.assert_allclose(svd.sigma, np.linalg.svd(r.J, compute_uv=False), rtol=1e-12)
    assert svd.measure == pytest.approx(np.linalg.det(r.J), rel=1e-9)
    f = puma.singularity_factors(q)
    assert [x.name for x in f.factors] == ["elbow", "shoulder", "wrist", "sigma_min"]
    closed = [x.value for x in f.factors if x.name != "sigma_min"]
    assert f.constant * np.prod(closed) == pytest.approx(np.linalg.det(r.J), rel=1e-9)
    # The numeric factor: sigma_min of J from numpy, signed by det J.
    s = f["sigma_min"]
    assert abs(s.value) == pytest.approx(np.linalg.svd(r.J, compute_uv=False)[-1], rel=1e-12)
    assert np.sign(s.value) == np.sign(np.linalg.det(r.J))
    assert s.value == pytest.approx(f.u @ r.J @ f.v, abs=1e-12)
    # Each factor's analytic gradient against central differences.
    for k, factor in enumerate(f.factors):
        fd = np.zeros(6)
        for j in range(6):
            e = np.zeros(6)
            e[j] = 1e-6
            fd[j] = (puma.singularity_factors(q + e).factors[k].value - puma.singularity_factors(q - e).factors[k].value) / 2e-6
        np.testing.assert_allclose(factor.gradient, fd, atol=1e-6)
    panda = opspace.Model.shipped("panda")  # its closed form is the wrist point's, not the flange's
    flange = panda.singularity_factors(np.zeros(7))
    assert [x.name for x in flange.factors] == ["sigma_min"] and flange.constant == 0.0
    # Followed along the stretched elbow (q4* = -0.4670), the redundant task's factor changes sign.
    q = np.array([0.0, -0.785, 0.0, -0.767, 0.0, 1.571, 0.785])
    prev, values = None, []
    for q4 in np.linspace(-0.767, -0.167, 31):
        q[3] = q4
        prev = panda.singularity_factors(q, previous=prev)
        values.append(prev["sigma_min"].value)
    assert values[0] > 0.03 and values[-1] < -0.03
    assert panda.singularity_factors(q).factors[0].value > 0  # no path: unsigned, at q4 = -0.167
    with pytest.raises(opspace.BadInput):
        panda.singularity_factors(q, previous="not factors")
    with pytest.raises(opspace.BadInput):
        panda.singularity_factors(q, eta=-1.0)
    with pytest.raises(KeyError):
        flange["wrist"]
    wrist = panda.with_points([opspace.OperationalPoint("panda_link5", task="position")])
    assert "wrist" in wrist.singularity_factors(np.zeros(7)).task


def test_force_distribution():
    grasps = np.array([[0.0, -0.2, 0.0], [0.0, 0.2, 0.0]])
    P = np.zeros(3)
    pair = opspace.internal_wrenches(grasps, P, [(0, 1, 5.0)], "full")
    np.testing.assert_allclose(pair[0] + pair[1], np.zeros(6), atol=1e-12)
    link = opspace.VirtualLinkage(grasps, P, "full")
    np.testing.assert_allclose(link.tensions(pair), [5.0], atol=1e-12)
    rng = np.random.default_rng(2)
    J = [rng.normal(size=(6, 7)), rng.normal(size=(6, 7))]
    F = rng.normal(size=6)
    Fi = opspace.minimum_effort_distribution(J, F)
    np.testing.assert_allclose(Fi[0] + Fi[1], F, atol=1e-10)
    # Minimum effort: the closed form W_i^-1 (sum W_j^-1)^-1 F, W_i = J_i J_i^T.
    Winv = [np.linalg.inv(j @ j.T) for j in J]
    np.testing.assert_allclose(Fi[0], Winv[0] @ np.linalg.solve(Winv[0] + Winv[1], F), atol=1e-9)
    squeezed = opspace.minimum_effort_distribution(J, F, link, [(0, 1, 3.0)])
    np.testing.assert_allclose(squeezed[0] + squeezed[1], F, atol=1e-9)
    np.testing.assert_allclose(link.tensions(squeezed), [3.0], atol=1e-9)

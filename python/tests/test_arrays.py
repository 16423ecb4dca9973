"""Shapes, dtypes, memory order and read-only flags of what goes in and comes out, and bad
input: every case a clear opspace.BadInput (a ValueError) naming the argument, never a crash."""
import os

import numpy as np
import pytest

import opspace

SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "studies", "scenarios")


@pytest.fixture(scope="module")
def panda():
    return opspace.Model.shipped("panda")


Q = np.array([0.2, -0.4, 0.1, -2.0, 0.3, 1.5, 0.6])


def test_outputs_are_fresh_c_contiguous_float64(panda):
    r = panda.compute(Q)
    for key, shape in {"A": (7, 7), "b": (7,), "g": (7,), "J": (6, 7), "J_o": (6, 7), "Jdot_qdot": (6,),
                       "Lambda_inv": (6, 6), "Lambda": (6, 6), "Jbar": (7, 6), "N_T": (7, 7), "mu": (6,),
                       "p": (6,), "position": (3,), "R_BL": (3, 3)}.items():
        a = getattr(r, key)
        assert a.shape == shape and a.dtype == np.float64 and a.flags.c_contiguous and a.flags.owndata, key
        assert a.flags.writeable
    # A fresh copy each time: writing into one never changes the result.
    original = r.Lambda.copy()
    a = r.Lambda
    a[:] = 0
    np.testing.assert_array_equal(r.Lambda, original)
    assert not np.shares_memory(r.Lambda, r.Lambda)


def test_inputs_of_any_order_stride_dtype_and_flag(panda):
    ref = panda.compute(Q).Lambda
    wide = np.zeros(14)
    wide[::2] = Q
    ro = Q.copy()
    ro.flags.writeable = False
    for q in [Q.tolist(), tuple(Q), wide[::2], ro, np.asfortranarray(Q), Q.astype(np.longdouble)]:
        np.testing.assert_array_equal(panda.compute(q).Lambda, ref)
    # numpy integers are indices and rows too
    r = opspace.check_reduced_inertia(np.eye(3), np.ones((2, 3)), np.array([0]), np.arange(1, 3))
    assert r.Lambda_inv.shape == (2, 2)
    assert opspace.Model.from_urdf(panda.source, tip="panda_link8", task=np.array([0, 1, 5])).points[0].task == "vx,vy,wz"
    # integer arrays are exact numbers: accepted
    np.testing.assert_array_equal(panda.compute(np.zeros(7, dtype=np.int64)).Lambda, panda.compute(np.zeros(7)).Lambda)
    # Batch: a Fortran-ordered or strided Q gives the same numbers.
    QQ = np.random.default_rng(2).uniform(-1, 1, (6, 7))
    B = panda.compute_batch(QQ)
    np.testing.assert_array_equal(panda.compute_batch(np.asfortranarray(QQ)).Lambda, B.Lambda)
    big = np.zeros((6, 14))
    big[:, 1::2] = QQ
    np.testing.assert_array_equal(panda.compute_batch(big[:, 1::2]).Lambda, B.Lambda)


BAD_Q = [
    (np.zeros(6), r"q: expected 7 entries, got 6"),
    (np.zeros(8), r"q: expected 7 entries, got 8"),
    (np.zeros((7, 1)), r"q: expected a 1-D array, got shape \(7, 1\)"),
    (np.zeros(()), r"q: expected a 1-D array"),
    ([0, 0, np.nan, 0, 0, 0, 0], r"q\[2\] is NaN"),
    ([0, 0, 0, np.inf, 0, 0, 0], r"q\[3\] is infinite"),
    (np.zeros(7, dtype=complex), r"q: expected real numbers, got an array of dtype complex128"),
    (np.zeros(7, dtype=bool), r"q: expected real numbers, got an array of dtype bool"),
    (np.array(["a"] * 7), r"q: expected real numbers"),
    (np.array([object()] * 7), r"q: expected real numbers, got an array of dtype object"),
    ("0,0,0,0,0,0,0", r"q: expected an array of numbers, got a str"),
    (None, r"q: expected an array of numbers, got None"),
    ([[0, 1], [2]], r"q: (not an array of numbers|expected an array of numbers, got a list)"),
    ({"a": 1}, r"q: expected"),
]


@pytest.mark.parametrize("q,message", BAD_Q, ids=[m for _, m in BAD_Q])
def test_bad_q(panda, q, message):
    with pytest.raises(opspace.BadInput, match=message):
        panda.compute(q)
    with pytest.raises(ValueError):
        panda.compute(q)


def test_other_bad_arguments(panda, tmp_path):
    cases = [
        (lambda: panda.compute(Q, np.zeros(3)), r"qdot: expected 7 entries, got 3"),
        (lambda: panda.compute(Q, point=1), r"point 1: the model 'panda' has 1 operational point"),
        (lambda: panda.compute(Q, policy="sometimes"), r"sometimes"),
        (lambda: panda.compute(Q, relative_tolerance=0.0), r"relative_tolerance must be in \(0, 1\)"),
        (lambda: panda.compute(Q, relative_tolerance=float("nan")), r"relative_tolerance"),
        (lambda: panda.compute_batch(np.zeros((3, 6))), r"Q: expected shape \(any, 7\), got \(3, 6\)"),
        (lambda: panda.compute_batch(np.zeros(7)), r"Q: expected a 2-D array"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), np.zeros((2, 7))), r"Qdot: expected shape \(3, 7\)"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), threads=-1), r"threads must be in \[0, 256\]"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), quantities=["Lambda", "lambda"]), r"unknown quantity 'lambda'"),
        (lambda: opspace.compute(panda, opspace.Model.shipped("puma560").create_data(), Q), r"made for another Model"),
        (lambda: opspace.Model.from_urdf(str(tmp_path / "missing.urdf"), tip="x"), r"missing.urdf"),
        (lambda: opspace.Model.from_urdf(panda.source, tip="no_such_link"), r"no_such_link"),
        (lambda: opspace.Model.from_urdf(panda.source), r"give tip="),
        (lambda: opspace.Model.from_urdf(panda.source, tip="panda_link8", task="vq"), r"vq"),
        (lambda: opspace.Model.from_urdf(panda.source, tip="panda_link8", task=[0, 0]), r"repeated|0"),
        (lambda: opspace.Model.from_urdf(panda.source, tip="panda_link8", gravity=(0, 0)), r"gravity: expected 3 entries"),
        (lambda: opspace.Model.from_urdf(panda.source, tip="panda_link8", fixed_joints="glue"), r"fixed_joints"),
        (lambda: opspace.Model.from_urdf(panda.source, tip="panda_link8", route="fast"), r"fast"),
        (lambda: opspace.Model.from_urdf(panda.source, points=[]), r"the list is empty"),
        (lambda: opspace.Model.shipped("nobody"), r"panda"),
        (lambda: opspace.OperationalPoint("panda_link8", R_BT=np.eye(3) * 2), r"R_BT: not a rotation"),
        (lambda: opspace.OperationalPoint("", point=(0, 0, 0)), r"link name is empty"),
        (lambda: panda.with_inertial_edit(scale=0.0), r"scale|factor"),
        (lambda: panda.with_inertial_edit(link_scales={"nowhere": 2.0}), r"nowhere"),
        (lambda: panda.with_inertial_edit(point_masses=[("panda_link7", -1.0, (0, 0, 0))]), r"mass"),
        (lambda: panda.task_coordinates(Q, representation="euler-xyz"), r"euler-xyz"),
        (lambda: opspace.OrientationRepresentation("quaternion").E([1, 0, 0]), r"x: expected 4 entries"),
        (lambda: opspace.check_reduced_inertia(np.eye(3), np.ones((2, 3)), [0], [5]), r"mini: index 5"),
        (lambda: opspace.check_reduced_inertia(np.eye(3), np.ones((2, 3)), [True], [1, 2]), r"macro: expected integer"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), quantities=["A", "A"]), r"'A' is listed twice"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), quantities="Lambda"), r"expected a list of names, got a str"),
        (lambda: panda.compute_batch(np.zeros((3, 7)), threads=100000), r"threads must be in \[0, 256\]"),
        (lambda: panda.create_data().result(), r"nothing computed yet"),
        (lambda: opspace.effective_mass(np.ones((2, 5)), [1, 0]), r"square"),
        (lambda: opspace.Model.from_urdf(panda.source, tip=5), r"tip: cannot use a int"),
        (lambda: panda.with_inertial_edit(link_scales={"panda_link3": "big"}), r"link_scales factor"),
        (lambda: panda.with_inertial_edit(point_masses=["panda_link3"]), r"point_masses"),
        (lambda: opspace.minimum_effort_distribution([np.ones((6, 7))] * 2, np.zeros(3)), r"J\[0\] has 6 rows"),
        (lambda: opspace.minimum_effort_distribution([np.random.default_rng(1).normal(size=(3, 7))] * 2, np.zeros(3),
                                                     opspace.VirtualLinkage([[0, -1, 0], [0, 1, 0]], [0, 0, 0], "full"),
                                                     [(0, 1, 1.0)]), r"linkage's task has 6 rows"),
        (lambda: opspace.internal_wrenches([[0, -1, 0], [0, 1, 0]], [0, 0, 0], [(0, 1)]), r"triples"),
        (lambda: opspace.simulate(os.path.join(SCENARIOS, "panda_joint_pd.toml"), duration="long"), r"duration"),
    ]
    for call, message in cases:
        with pytest.raises(opspace.BadInput, match=message):
            call()


BAD_URDF = [
    ("<robot name='x'><link name='a'/>", r"x.urdf"),  # not well-formed
    ("<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
     "<child link='b'/><axis xyz='0 0 1'/></joint></robot>", r"limit|j"),
    ("<robot name='x'><link name='a'/><link name='b'><inertial><mass value='-1'/>"
     "<inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
     "<joint name='j' type='continuous'><parent link='a'/><child link='b'/></joint></robot>", r"mass"),
    ("not xml at all", r"x.urdf"),
]


@pytest.mark.parametrize("xml,message", BAD_URDF)
def test_bad_urdf_is_a_model_error_naming_the_file(tmp_path, xml, message):
    path = tmp_path / "x.urdf"
    path.write_text(xml)
    with pytest.raises(opspace.ModelError, match=message) as e:
        opspace.Model.from_urdf(str(path), tip="b")
    assert str(path) in str(e.value) or "x.urdf" in str(e.value)
    assert isinstance(e.value, opspace.BadInput) and isinstance(e.value, ValueError)


def test_the_error_hierarchy():
    assert issubclass(opspace.BadInput, opspace.Error) and issubclass(opspace.BadInput, ValueError)
    assert issubclass(opspace.ModelError, opspace.BadInput)
    assert issubclass(opspace.Singular, RuntimeError) and issubclass(opspace.IoError, OSError)
    assert issubclass(opspace.Unsupported, opspace.Error)
    assert issubclass(opspace.RepresentationSingularity, opspace.Error)


def test_a_result_never_changes_after_later_calls(panda):
    q1, q2 = Q, Q + 0.3
    r1 = panda.compute(q1)
    before = {k: getattr(r1, k) for k in ["A", "Lambda", "mu", "p", "Jbar"]}
    kept = [panda.compute(q2) for _ in range(10)]  # more live results than the model's pool
    r3 = panda.compute(q1)
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(r1, k), v, err_msg=k)
        np.testing.assert_array_equal(getattr(r3, k), v, err_msg=k)
    assert not np.array_equal(kept[-1].Lambda, r1.Lambda)
    np.testing.assert_array_equal(kept[0].Lambda, kept[-1].Lambda)

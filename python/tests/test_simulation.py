"""Simulation from Python: a controller written in Python closing the loop gives the same
trajectory as the same law in C++; scenario files run as `opspace simulate` runs them."""
import csv
import os

import numpy as np
import pytest

import opspace
from conftest import run_cli

Q_D = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
KP = np.array([184.5, 578.1, 351.7, 315.5, 11.14, 13.02, 1.96])
KD = KP / 10
Q0 = Q_D + 0.1


def simulate(model, controller, duration=0.3):
    sim = opspace.Simulation(model, Q0, duration=duration, output_rate=100, integrator="cvode-bdf", servo_rate=1000)
    sim.set_controller(controller)
    return sim.run()


def test_a_python_controller_gives_the_cpp_trajectory():
    model = opspace.Model.shipped("panda")
    data = model.create_data()
    calls = []

    def joint_pd(t, q, qdot, wrench):
        calls.append(t)
        opspace.compute(model, data, q)  # g(q): the kernel's, the C++ law uses Simbody's
        return KP * (Q_D - q) - KD * qdot + data.result().g

    py = simulate(model, joint_pd)
    cpp = simulate(model, opspace.JointPdController(model, Q_D, KP, KD, gravity_compensation=True))
    assert py.completed and cpp.completed, (py.message, cpp.message)
    assert len(calls) == 300 and len(py) == len(cpp) == 31
    np.testing.assert_array_equal(py.t, cpp.t)
    np.testing.assert_allclose(py.q, cpp.q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(py.tau, cpp.tau, rtol=1e-8, atol=1e-8)
    # It closes the loop: the arm moves towards q_d, and without the controller it falls.
    assert np.abs(py.q[-1] - Q_D).max() < np.abs(Q0 - Q_D).max()
    falling = simulate(model, None)
    assert np.abs(falling.q[-1] - py.q[-1]).max() > 0.05
    # The mutation: the same law without gravity compensation is a different trajectory.
    wrong = simulate(model, lambda t, q, qdot, w: KP * (Q_D - q) - KD * qdot)
    assert np.abs(wrong.q - py.q).max() > 1e-3


def test_an_object_controller_with_two_layers():
    model = opspace.Model.shipped("planar_2r")

    class Hold:
        def __init__(self):
            self.updates = 0
            self.g = np.zeros(2)

        def update_parameters(self, t, q, qdot, wrench):
            self.updates += 1
            self.g = model.compute(q).g

        def servo(self, t, q, qdot, wrench):
            return 50 * (np.array([0.3, 1.0]) - q) - 5 * qdot + self.g

    c = Hold()
    sim = opspace.Simulation(model, [0.3, 1.0], duration=0.1, servo_rate=1000, parameter_rate=100)
    sim.set_controller(c)
    tr = sim.run()
    assert tr.completed and c.updates == 10
    assert tr.stats["servo_ticks"] == 100 and tr.stats["parameter_ticks"] == 10


def test_errors_in_a_python_controller():
    model = opspace.Model.shipped("planar_2r")

    def broken(t, q, qdot, w):
        if t > 0.05:
            raise KeyError("my controller broke")
        return np.zeros(2)

    sim = opspace.Simulation(model, [0.3, 1.0], duration=0.1)
    sim.set_controller(broken)
    with pytest.raises(KeyError, match="my controller broke"):
        sim.run()
    with pytest.raises(opspace.BadInput, match="already run"):
        sim.run()
    sim = opspace.Simulation(model, [0.3, 1.0], duration=0.1)
    sim.set_controller(lambda t, q, qdot, w: np.zeros(3) if t > 0.03 else np.zeros(2))
    tr = sim.run()  # as for a C++ controller: the run ends there, the partial trajectory kept
    assert not tr.completed and "wrong-size" in tr.message and 0.03 <= tr.t_end < 0.1 and len(tr) >= 4
    sim = opspace.Simulation(model, [0.3, 1.0], duration=0.1)
    sim.set_controller(lambda t, q, qdot, w: "torque")
    with pytest.raises(opspace.BadInput, match="torque"):
        sim.run()
    sim = opspace.Simulation(model, [0.3, 1.0], duration=0.1)
    sim.set_controller(lambda t, q, qdot, w: np.array([np.nan, 0.0]) if t > 0.02 else np.zeros(2))
    tr = sim.run()
    assert not tr.completed and "non-finite" in tr.message and 0.02 <= tr.t_end < 0.1
    with pytest.raises(opspace.BadInput):
        opspace.Simulation(model, [0.3, 1.0], duration=-1)
    with pytest.raises(opspace.BadInput, match="integrator|euler"):
        opspace.Simulation(model, [0.3, 1.0], integrator="euler")
    with pytest.raises(opspace.BadInput, match="callable"):
        opspace.Simulation(model, [0.3, 1.0]).set_controller(42)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_a_scenario_file_as_the_command_line_runs_it(tmp_path):
    scenarios = os.path.join(os.path.dirname(__file__), "..", "..", "studies", "scenarios")
    path = os.path.join(scenarios, "panda_joint_pd.toml")
    run = opspace.simulate(path, duration=0.2, as_frame=False)
    run_cli("simulate", path, "--duration", "0.2", "--out", tmp_path / "cli", "--quiet")
    header, values = read_csv(tmp_path / "cli" / "trajectory.csv")
    assert run.completed and list(run.data) == header
    for j, name in enumerate(header):
        np.testing.assert_array_equal(run.data[name], values[:, j], err_msg=name)
    assert run.manifest["scenario"]["name"] == "panda_joint_pd" and run.folder is None
    # The same scenario built in Python.
    import tomllib
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    doc["run"]["duration"] = 0.2
    again = opspace.simulate(doc, out=str(tmp_path / "py"), as_frame=False)
    np.testing.assert_array_equal(again.data["q_panda_joint4"], run.data["q_panda_joint4"])
    assert os.path.isfile(tmp_path / "py" / "trajectory.csv")
    with pytest.raises(opspace.BadInput, match="unknown override 'speed'"):
        opspace.simulate(path, speed=2)
    with pytest.raises(opspace.BadInput, match="nowhere.toml"):
        opspace.simulate(str(tmp_path / "nowhere.toml"))


def test_the_two_rate_settings_are_overrides_as_on_the_command_line(tmp_path):
    scenarios = os.path.join(os.path.dirname(__file__), "..", "..", "studies", "scenarios")
    path = os.path.join(scenarios, "panda_track_circle.toml")
    run = opspace.simulate(path, duration=0.05, parameter_rate=50.0, velocity_terms="held", as_frame=False)
    run_cli("simulate", path, "--duration", "0.05", "--parameter-rate", "50", "--velocity-terms", "held", "--out",
            tmp_path / "cli", "--quiet")
    header, values = read_csv(tmp_path / "cli" / "trajectory.csv")
    np.testing.assert_array_equal(run.data["q_panda_joint2"], values[:, header.index("q_panda_joint2")])
    assert run.manifest["controller"]["parameter_rate_hz"] == 50.0
    assert run.manifest["controller"]["velocity_terms"] == "held"
    with pytest.raises(opspace.BadInput, match="--velocity-terms: expected factored or held"):
        opspace.simulate(path, duration=0.05, velocity_terms="sometimes")
    with pytest.raises(opspace.BadInput, match="--parameter-rate must be finite and >= 0"):
        opspace.simulate(path, duration=0.05, parameter_rate=-1.0)


def test_the_cpp_operational_space_controller_takes_its_velocity_terms():
    model = opspace.Model.shipped("panda")
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    r = model.compute(q0)
    point = model.points[0]
    runs = {}
    for terms in ("factored", "held"):
        sim = opspace.Simulation(model, q0, qdot0=np.full(7, 0.8), duration=0.3, servo_rate=1000, parameter_rate=20)
        sim.set_controller(opspace.OperationalSpaceController(point, r.position, r.R_BL, kp_posture=10, kd_posture=5,
                                                              velocity_terms=terms))
        tr = sim.run()
        assert tr.completed, tr.message
        runs[terms] = tr.q
    # Between the 20 Hz updates the factored mu follows qdot, the held one does not: different runs.
    assert np.abs(runs["factored"] - runs["held"]).max() > 1e-7
    with pytest.raises(opspace.BadInput, match="velocity_terms must be 'factored' or 'held', got 'both'"):
        opspace.OperationalSpaceController(point, r.position, r.R_BL, velocity_terms="both")


def test_a_cpp_controller_for_another_robot_is_refused():
    panda, puma = opspace.Model.shipped("panda"), opspace.Model.shipped("puma560")
    pd = opspace.JointPdController(panda, Q_D, KP, KD)
    with pytest.raises(opspace.BadInput, match="made for 'panda'"):
        opspace.Simulation(puma, np.zeros(6)).set_controller(pd)
    # The same robot loaded again is another object with the same joints: accepted, same numbers.
    again = opspace.Model.from_urdf(panda.source, tip="panda_link8")
    a, b = simulate(panda, pd, 0.05), simulate(again, opspace.JointPdController(again, Q_D, KP, KD), 0.05)
    np.testing.assert_array_equal(a.q, b.q)


def test_a_multi_arm_model_outlives_its_system():
    import gc
    model = opspace.MultiArm.shipped("two_planar_3r").model
    gc.collect()
    data = model.create_data()
    q = opspace.MultiArm.shipped("two_planar_3r").assemble((1.3, 0.0, 0.0))
    data.compute(q)
    assert data.result().Lambda.shape == (3, 3)
    sim = opspace.Simulation(model, q, duration=0.02)
    assert sim.run().completed


def test_the_work_bounds_are_the_commands_and_raised_by_keywords(tmp_path):
    scenarios = os.path.join(os.path.dirname(__file__), "..", "..", "studies", "scenarios")
    path = os.path.join(scenarios, "panda_joint_pd.toml")
    # 0.05 s at the scenario's output rate gives a handful of rows: a bound of 2 refuses it before
    # anything is written, the message names the keyword; raising it runs the same scenario.
    with pytest.raises(opspace.BadInput, match=r"more than --max-output-rows = 2; give --max-output-rows \(Python: max_output_rows=\)"):
        opspace.simulate(path, out=str(tmp_path / "r"), duration=0.05, max_output_rows=2)
    assert not os.path.exists(tmp_path / "r")
    with pytest.raises(opspace.BadInput, match="servo ticks"):
        opspace.simulate(path, duration=0.05, max_servo_ticks=3)
    with pytest.raises(opspace.BadInput, match=r"--max-output-bytes must be a number in \[1, 1e15\]"):
        opspace.simulate(path, duration=0.05, max_output_bytes=1e300)
    run = opspace.simulate(path, duration=0.05, max_output_rows=1e4, max_servo_ticks=1e4, as_frame=False)
    assert run.completed and len(run.data["t"]) > 2

"""compute_batch against single calls, bit for bit, for any thread count."""
import numpy as np
import pytest

import opspace
from conftest import configurations

QUANTITIES = ["A", "b", "g", "J_o", "Jdot_qdot_o", "J", "Jdot_qdot", "position", "Lambda_inv",
              "Lambda_inv_eigenvalues", "Lambda", "Lambda_eigenvalues", "Jbar", "N_T", "mu", "p"]


def single(model, q, qdot, key, **kw):
    r = model.compute(q, qdot, **kw)
    v = getattr(r, key)
    return v


@pytest.mark.parametrize("name", ["panda", "puma560", "planar_2r"])
def test_batch_equals_single_calls_for_any_thread_count(name):
    model = opspace.Model.shipped(name)
    qs = configurations(model, 37, seed=3)
    if name == "planar_2r":
        qs.append(np.array([0.3, 0.0]))  # singular: NaN rows in the batch, None in a single call
    Q = np.array(qs)
    Qdot = np.random.default_rng(5).uniform(-1, 1, (len(qs), model.nv))
    batches = {t: model.compute_batch(Q, Qdot, threads=t) for t in (1, 2, 3, 8)}
    for t, B in batches.items():
        assert len(B) == len(qs)
        assert B.threads == min(t, len(qs))
        for k in QUANTITIES + ["singular", "rank", "cond_Lambda_inv", "det_JJT"]:
            np.testing.assert_array_equal(B[k], batches[1][k], err_msg=f"{k} with {t} threads")
    B = batches[2]
    for i, (q, qdot) in enumerate(zip(Q, Qdot)):
        r = model.compute(q, qdot)
        assert B.singular[i] == r.singular and B.rank[i] == r.rank
        for k in QUANTITIES:
            v = getattr(r, k)
            if v is None:
                assert np.all(np.isnan(B[k][i])), k
            else:
                np.testing.assert_array_equal(B[k][i], v, err_msg=f"{name} sample {i} {k}")


def test_shapes_of_the_stacked_arrays():
    model = opspace.Model.from_urdf(opspace.Model.shipped("panda").source, tip="panda_link8", task="position")
    B = model.compute_batch(np.zeros((4, 7)))
    n, m = 7, 3
    expected = {"A": (4, n, n), "b": (4, n), "J_o": (4, 6, n), "Jdot_qdot_o": (4, 6), "J": (4, m, n),
                "position": (4, 3), "Lambda": (4, m, m), "Jbar": (4, n, m), "N_T": (4, n, n), "mu": (4, m),
                "singular": (4,), "rank": (4,)}
    for k, shape in expected.items():
        assert B[k].shape == shape, k
        assert B[k].flags.c_contiguous
    assert B.A.dtype == np.float64 and B.singular.dtype == np.bool_


def test_a_subset_of_quantities_and_the_policies():
    model = opspace.Model.shipped("planar_2r")
    Q = np.array([[0.3, 0.0], [0.3, 1.0]])
    B = model.compute_batch(Q, quantities=["Lambda", "mu"], policy="damp:1e-3")
    assert set(B.keys()) == {"Lambda", "mu", "singular", "rank", "cond_Lambda_inv", "det_JJT"}
    assert np.all(np.isfinite(B.Lambda))
    np.testing.assert_array_equal(B.Lambda[0], model.compute(Q[0], policy="damp:1e-3").Lambda)
    with pytest.raises(AttributeError, match="no quantity 'Jbar'"):
        B.Jbar


def test_a_failing_sample_is_named():
    model = opspace.Model.shipped("panda")
    Q = np.zeros((5, 7))
    Q[3, 2] = np.nan
    with pytest.raises(opspace.BadInput, match=r"Q\[3, 2\] is NaN"):
        model.compute_batch(Q)


def test_the_gil_is_released_while_the_threads_run():
    import threading
    import time
    model = opspace.Model.shipped("panda")
    Q = np.random.default_rng(1).uniform(-1, 1, (20000, 7))
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    th = threading.Thread(target=ticker)
    th.start()
    t0 = time.perf_counter()
    model.compute_batch(Q, threads=1, quantities=["Lambda"])
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [t for t in ticks if t0 < t < t1]
    # With the GIL held through the call the ticker could not run inside it at all (C++ code is
    # never preempted for Python threads); released, it ticks every millisecond or so.
    assert len(during) >= 3, (len(during), t1 - t0)

"""No leak: a million calls keep the process memory flat. The detector is shown to catch a leak
of the same size (results kept alive), so it is not a test that cannot fail."""
import numpy as np

import opspace


def rss_kib():
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import resource
    return pages * resource.getpagesize() // 1024


def grow(calls, step, keep=None):
    model = opspace.Model.shipped("planar_2r")
    q = np.array([0.3, 1.1])
    qdot = np.array([0.2, -0.1])
    data = model.create_data()
    for _ in range(20000):  # warm-up: allocator pools, caches
        model.compute(q, qdot)
    before = rss_kib()
    for i in range(calls):
        step(model, data, q, qdot, keep)
    return rss_kib() - before


def calls(model, data, q, qdot, keep):
    r = model.compute(q, qdot)
    r.Lambda
    opspace.compute(model, data, q, qdot)
    if keep is not None:
        keep.append(r)


def test_a_million_calls_keep_the_memory_flat():
    growth = grow(1_000_000, calls)
    assert growth < 4096, f"{growth} KiB more after a million calls"
    B = opspace.Model.shipped("planar_2r").compute_batch(np.zeros((1000, 2)))
    del B


def test_the_detector_sees_a_leak_of_results():
    kept = []
    growth = grow(100_000, calls, kept)
    assert growth > 4096, f"keeping 100 000 results grew only {growth} KiB"

#!/usr/bin/env python3
"""The cost of calling opspace from Python, measured against the C++ library in the same run.

    PYTHONPATH=build/python python3 python/benchmarks/bench_python.py [--rounds 7] [--out bench.json]

  * call overhead: opspace.compute(model, data, q, qdot) and model.compute(q, qdot) in a Python
    loop against compute() in a C++ loop (the module's _benchmark_compute, the same compiled
    code), for the Panda's flange (6-D task, kernel route);
  * batch throughput: model.compute_batch(Q) (stacked arrays) against the C++ loop over the same
    rows without stacking (_benchmark_batch), 1 and 2 threads;
  * Pinocchio's Python bindings, when `import pinocchio` works (not a dependency; not in Debian 12):
    CRBA, the frame Jacobian and Lambda = (J A^-1 J^T)^-1 with numpy at the same q.

Rounds are interleaved (C++, then Python, in every round) and the medians reported, because the
machine is shared: only ratios measured in one run mean anything.
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np

import opspace
from opspace import _opspace

Q_PANDA = np.array([0.1, -0.685, 0.1, -2.256, 0.1, 1.671, 0.885])


def per_call(fn, iterations):
    t0 = time.perf_counter()
    for _ in range(iterations):
        fn()
    return (time.perf_counter() - t0) / iterations


def data_loop(model, data, q, qdot, iterations):
    """opspace.compute(model, data, q, qdot) as a user's loop calls it (no lambda in between)."""
    compute = opspace.compute
    t0 = time.perf_counter()
    for _ in range(iterations):
        compute(model, data, q, qdot)
    return (time.perf_counter() - t0) / iterations


def method_loop(data, q, qdot, iterations):
    compute = data.compute
    t0 = time.perf_counter()
    for _ in range(iterations):
        compute(q, qdot)
    return (time.perf_counter() - t0) / iterations


def noop_loop(model, data, q, qdot, iterations):
    noop = _opspace._benchmark_noop
    t0 = time.perf_counter()
    for _ in range(iterations):
        noop(model, data, q, qdot)
    return (time.perf_counter() - t0) / iterations


def model_loop(model, q, qdot, iterations):
    compute = model.compute
    t0 = time.perf_counter()
    for _ in range(iterations):
        r = compute(q, qdot)
    del r
    return (time.perf_counter() - t0) / iterations


def pinocchio_per_call(iterations):
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin.buildModelFromUrdf(opspace.Model.shipped("panda").source)
    data = model.createData()
    frame = model.getFrameId("panda_link8")

    def call():
        pin.computeAllTerms(model, data, Q_PANDA, np.zeros(7))
        J = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.linalg.inv(J @ np.linalg.solve(data.M, J.T))

    return per_call(call, iterations)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--iterations", type=int, default=20000)
    ap.add_argument("--batch", type=int, default=20000, help="configurations per batch")
    ap.add_argument("--out", help="write the results as JSON here")
    args = ap.parse_args()
    if args.rounds < 1 or args.iterations < 1 or args.batch < 1:
        sys.exit("bench_python: --rounds, --iterations and --batch must be >= 1")

    model = opspace.Model.shipped("panda")
    data = model.create_data()
    q, qdot = Q_PANDA.copy(), np.zeros(7)
    Q = np.random.default_rng(20261217).uniform(model.lower_limits, model.upper_limits, (args.batch, 7))
    rows = {k: [] for k in ["cpp", "py_data", "py_method", "py_model", "py_noop", "batch_cpp_1", "batch_store_1", "batch_py_1",
                            "batch_cpp_2", "batch_store_2", "batch_py_2"]}
    for r in range(args.rounds):
        rows["cpp"].append(_opspace._benchmark_compute(model, q, qdot, args.iterations))
        rows["py_data"].append(data_loop(model, data, q, qdot, args.iterations))
        rows["py_method"].append(method_loop(data, q, qdot, args.iterations))
        rows["py_model"].append(model_loop(model, q, qdot, args.iterations))
        rows["py_noop"].append(noop_loop(model, data, q, qdot, args.iterations))
        for t in (1, 2):
            rows[f"batch_cpp_{t}"].append(_opspace._benchmark_batch(model, Q, t, False))
            rows[f"batch_store_{t}"].append(_opspace._benchmark_batch(model, Q, t, True))
            t0 = time.perf_counter()
            model.compute_batch(Q, threads=t)
            rows[f"batch_py_{t}"].append(time.perf_counter() - t0)
        print(f"round {r + 1}/{args.rounds}", file=sys.stderr)
    med = {k: statistics.median(v) for k, v in rows.items()}
    pin = pinocchio_per_call(args.iterations)
    result = {
        "machine": platform.node(), "cpus": os.cpu_count(), "python": platform.python_version(),
        "opspace": opspace.__version__, "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "rounds": args.rounds, "iterations": args.iterations, "batch": args.batch,
        "medians_s": med,
        "overhead_us": {"data.compute(q, qdot)": (med["py_method"] - med["cpp"]) * 1e6,
                        "opspace.compute(model, data, q, qdot)": (med["py_data"] - med["cpp"]) * 1e6,
                        "model.compute(q, qdot)": (med["py_model"] - med["cpp"]) * 1e6,
                        "pybind11 floor (a no-op binding, same arguments)": med["py_noop"] * 1e6},
        "batch_ratio_to_cpp_storing_the_same": {str(t): med[f"batch_py_{t}"] / med[f"batch_store_{t}"] for t in (1, 2)},
        "batch_ratio_to_cpp_compute_only": {str(t): med[f"batch_py_{t}"] / med[f"batch_cpp_{t}"] for t in (1, 2)},
        "pinocchio_us": None if pin is None else pin * 1e6,
    }
    print(f"Panda, flange, 6-D task (kernel route); medians of {args.rounds} interleaved rounds")
    print("| call | per call (us) | over C++ (us) |")
    print("|---|---|---|")
    print(f"| compute() in a C++ loop | {med['cpp'] * 1e6:.2f} | - |")
    print(f"| data.compute(q, qdot) | {med['py_method'] * 1e6:.2f} | {result['overhead_us']['data.compute(q, qdot)']:.2f} |")
    print(f"| opspace.compute(model, data, q, qdot) | {med['py_data'] * 1e6:.2f} | {result['overhead_us']['opspace.compute(model, data, q, qdot)']:.2f} |")
    print(f"| r = model.compute(q, qdot) (a Result) | {med['py_model'] * 1e6:.2f} | {result['overhead_us']['model.compute(q, qdot)']:.2f} |")
    print(f"| a no-op binding with the same arguments (pybind11's floor) | {med['py_noop'] * 1e6:.2f} | - |")
    print()
    print(f"| batch of {args.batch} | C++, compute only (ms) | C++, storing all 16 quantities (ms) | compute_batch (ms) | ratio to C++ storing | ratio to compute only |")
    print("|---|---|---|---|---|---|")
    for t in (1, 2):
        print(f"| {t} thread{'s' if t > 1 else ''} | {med[f'batch_cpp_{t}'] * 1e3:.1f} | {med[f'batch_store_{t}'] * 1e3:.1f} | "
              f"{med[f'batch_py_{t}'] * 1e3:.1f} | {result['batch_ratio_to_cpp_storing_the_same'][str(t)]:.3f} | "
              f"{result['batch_ratio_to_cpp_compute_only'][str(t)]:.3f} |")
    print()
    print("Pinocchio:", "not installed (pip or conda's pinocchio; not in Debian 12)" if pin is None else f"{pin * 1e6:.2f} us per call")
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()

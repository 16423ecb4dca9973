#!/usr/bin/env python3
"""The tables of docs/kernel.md from bench_kernel's JSON output (issue #10).

    ./build/studies/benchmarks/bench_kernel --benchmark_repetitions=5 \
        --benchmark_report_aggregates_only=true --benchmark_format=json \
        --benchmark_out=kernel.json
    python3 studies/benchmarks/kernel_report.py kernel.json

Every ratio is between two routes measured in the same run (medians over the repetitions).
"""
import json
import sys


def load(path):
    with open(path) as f:
        doc = json.load(f)
    runs = {}
    for b in doc["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        runs[name] = b
    return doc.get("context", {}), runs


def ns(b):
    unit = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b.get("time_unit", "ns")]
    return b["real_time"] * unit


def fmt_us(x):
    return f"{x / 1000:.2f}"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: kernel_report.py bench_kernel.json")
    context, runs = load(sys.argv[1])
    get = lambda kind, case: runs.get(f"BM_{kind}/{case}")
    reps = max((b.get("repetitions", 1) for b in runs.values()), default=1)
    print(f"Host: {context.get('host_name', '?')}, {context.get('num_cpus', '?')} CPUs, "
          f"{context.get('date', '?')}; medians of {reps} repetitions.\n")

    print("### The full 6-D update (position task for n < 6), per call\n")
    print("| case | n | kernel µs | p99 µs | Simbody µs | ×Simbody | MuJoCo µs | ×MuJoCo | KDL µs | ×KDL | allocs kernel / Simbody | max rel. diff Simbody / MuJoCo / KDL |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for case in ["panda", "puma560", "chain3", "chain6", "chain7", "chain12"]:
        k = get("Kernel", case)
        if not k:
            continue
        row = [case, f"{int(k['n'])}", fmt_us(ns(k)), fmt_us(k["p99_ns"])]
        diffs = []
        for peer in ["Simbody", "MuJoCo", "KDL"]:
            p = get(peer, case)
            if p:
                row += [fmt_us(ns(p)), f"{ns(p) / ns(k):.1f}"]
                diffs.append(f"{p['max_diff']:.0e}")
            else:
                row += ["–", "–"]
                diffs.append("–")
        s = get("Simbody", case)
        row.append(f"{k['allocs']:.0f} / {s['allocs']:.0f}" if s else f"{k['allocs']:.0f}")
        row.append(" / ".join(diffs))
        print("| " + " | ".join(row) + " |")

    print("\n### Lambda^-1 alone: CRBA + Cholesky against the articulated-body recursion\n")
    print("| case | n | CRBA + Cholesky µs | articulated-body µs | ratio |")
    print("|---|---|---|---|---|")
    for case in ["panda", "puma560", "chain3", "chain6", "chain7", "chain12"]:
        c, a = get("LambdaInvCrba", case), get("LambdaInvArticulated", case)
        if c and a:
            print(f"| {case} | {int(get('Kernel', case)['n'])} | {fmt_us(ns(c))} | {fmt_us(ns(a))} | {ns(c) / ns(a):.2f} |")

    print("\n### Where the update's time goes, and the two-rate split\n")
    print("| case | full update µs | its algebra µs | slow layer µs | servo step µs | servo p99 µs |")
    print("|---|---|---|---|---|---|")
    for case in ["panda", "puma560"]:
        k, a, sl, sv = get("Kernel", case), get("KernelAlgebra", case), get("SlowLayer", case), get("ServoStep", case)
        if k and sl and sv:
            print(f"| {case} | {fmt_us(ns(k))} | {fmt_us(ns(a)) if a else '–'} | {fmt_us(ns(sl))} | {ns(sv) / 1000:.3f} | {sv['p99_ns'] / 1000:.3f} |")

    print("\n### Scaling with n (random chains; 6-D task for n >= 6)\n")
    print("| n | kernel µs | kernel ns / n² | Simbody µs | ×Simbody |")
    print("|---|---|---|---|---|")
    for n in range(2, 13):
        k, s = get("Kernel", f"chain{n}"), get("Simbody", f"chain{n}")
        if k:
            print(f"| {n} | {fmt_us(ns(k))} | {ns(k) / n ** 2:.0f} | {fmt_us(ns(s)) if s else '–'} | {ns(s) / ns(k):.1f} |" if s else
                  f"| {n} | {fmt_us(ns(k))} | {ns(k) / n ** 2:.0f} | – | – |")


if __name__ == "__main__":
    main()

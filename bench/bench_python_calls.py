#!/usr/bin/env python3
"""The Python module's call overhead: model calls per second from Python (numpy in, numpy out)
against the same algorithm called from C++ (bench_model's flex_ns, run in the same job), on the
default robot. Prints one JSON document.

    bench_python_calls.py BENCH_MODEL [--seconds S]   (PYTHONPATH: the module's package folder)

Per algorithm: the median over 7 repetitions of the mean time per call of a batch (timeit),
calls_per_s = 1 / that, and overhead_ns = python_ns - cpp_ns (the binding's cost: argument
conversion and checks, the result's numpy array, the call itself)."""
import argparse
import json
import statistics
import subprocess
import timeit

import numpy as np

import flexjoint as fj


def per_call_ns(fn, seconds):
    number = 1000
    while timeit.timeit(fn, number=number) < seconds / 7:
        number *= 2
    return statistics.median(timeit.repeat(fn, number=number, repeat=7)) / number * 1e9


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("bench_model")
    parser.add_argument("--seconds", type=float, default=1.0, help="about this long per algorithm")
    args = parser.parse_args()
    robot = fj.Robot()
    model = robot.model
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-1.0, 1.0, model.n) for _ in range(3))
    calls = {
        "fk": lambda: model.forward_kinematics(q),
        "jacobian": lambda: model.jacobian(q),
        "rnea": lambda: model.rnea(q, qd, qdd),
        "crba": lambda: model.mass_matrix(q),
        "gravity": lambda: model.gravity(q),
        "coriolis": lambda: model.coriolis(q, qd),
    }
    cpp = json.loads(subprocess.run([args.bench_model, "--urdf", robot.urdf_path, "--base", model.base_link, "--tip", model.tip_link],
                                    capture_output=True, text=True, check=True).stdout)
    cpp_ns = {a["name"]: a["flex_ns"] for a in cpp["algorithms"]}
    results = []
    for name, fn in calls.items():
        ns = per_call_ns(fn, args.seconds)
        entry = {"name": name, "python_ns": round(ns, 1), "calls_per_s": round(1e9 / ns)}
        if name in cpp_ns:
            entry.update(cpp_ns=cpp_ns[name], overhead_ns=round(ns - cpp_ns[name], 1), ratio=round(ns / cpp_ns[name], 2))
        results.append(entry)
    empty = per_call_ns(lambda: model.n, args.seconds)  # a property read: the bare call through pybind11
    print(json.dumps({"model": cpp["model"], "n": model.n, "statistic": "median of 7 repetitions of the mean per call",
                      "property_read_ns": round(empty, 1), "algorithms": results}, indent=2))


if __name__ == "__main__":
    main()

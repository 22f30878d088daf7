#!/usr/bin/python3
"""Python overhead of evaluating the closure's D on many points: granmix Closure.D against a numpy
expression of the same formula, D = I * alpha(C)^2 * beta(C) * I**(1 - 2a - b) (paper eq 10 with
d = rho = P = 1, so the shear rate is I), with the closure's own coefficients.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_closure.py [--points N] [--repeats R]
       [--closure FILE] [--law paper|free]
Prints the median wall time of R runs of each (time.perf_counter) for C an array and C a scalar, their
ratio, and the largest relative difference between the two results. Points: I log-uniform in the
calibrated range, C uniform in it, so no range warning is issued.
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

import granmix

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "..", "..", "data", "closure_reference.json")


def numpy_diffusivity(k, inertial, cohesion):
    alpha = k["alpha0"] + k["alpha1"] * cohesion
    beta = k["beta0"] + k["beta1"] * cohesion
    return inertial * alpha**2 * beta * inertial ** (1.0 - 2.0 * k["delta_v_exponent"] - k["psi_exponent"])


def median_seconds(function, repeats):
    function()  # warm up (first touch of the output pages, lazy imports)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=10**6)
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--closure", default=os.path.normpath(REFERENCE))
    parser.add_argument("--law", default="paper", choices=["paper", "free"])
    args = parser.parse_args()

    closure = granmix.load_closure(args.closure, law=args.law)
    k = closure.coefficients
    r = closure.range
    rng = np.random.default_rng(2024)
    inertial = np.exp(rng.uniform(np.log(r.I_min), np.log(r.I_max), args.points))
    cohesion = rng.uniform(r.C_min, r.C_max, args.points)
    print(f"granmix {granmix.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}; "
          f"{args.points} points, median of {args.repeats} runs; closure {args.closure} (law {args.law})")
    for label, c in (("C array ", cohesion), ("C scalar", 2.0)):
        t_granmix = median_seconds(lambda: closure.D(inertial, c), args.repeats)
        t_numpy = median_seconds(lambda: numpy_diffusivity(k, inertial, c), args.repeats)
        difference = np.max(np.abs(closure.D(inertial, c) / numpy_diffusivity(k, inertial, c) - 1.0))
        print(f"{label}: granmix Closure.D {1e3 * t_granmix:7.2f} ms, numpy expression {1e3 * t_numpy:7.2f} ms, "
              f"ratio {t_granmix / t_numpy:.2f}; max relative difference {difference:.1e}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Sinkhorn 50x50, 32-d, cosine cost: shared/ot (C++) vs POT's ot.sinkhorn (NumPy).

Run by hand (not by ctest). Needs Debian's python3-pot and python3-numpy, and the
ot_sinkhorn_compare program built from tests/bench/ot (build/<dir>/bench/ot_sinkhorn_compare).

    /usr/bin/python3 tests/bench/ot/sinkhorn_vs_pot.py --compare build/h-ot/bench/ot_sinkhorn_compare

Both sides get identical inputs: the C++ program writes seeded embeddings (rapl::Rng) and their
cosine cost matrix with 17 significant digits; POT solves that same cost matrix. Then the plans
are compared entry by entry and the median times printed. Timings:
  * solve:       Sinkhorn on the given cost matrix (C++ SinkhornSolver::solve_cost vs
                 ot.sinkhorn(a, b, M, reg)).
  * end to end:  from the embeddings, cosine cost included (C++ SinkhornSolver::solve vs
                 NumPy row normalisation + 1 - Xn Yn^T + ot.sinkhorn).
The OPENBLAS_* variables of the environment are passed through unchanged.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import ot


def median_time_us(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e6)
    times.sort()
    return times[len(times) // 2]


def cosine_cost(x, y):
    xn = x / np.linalg.norm(x, axis=1, keepdims=True)
    yn = y / np.linalg.norm(y, axis=1, keepdims=True)
    return np.clip(1.0 - xn @ yn.T, 0.0, 2.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--compare", required=True, help="path to the ot_sinkhorn_compare program")
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--m", type=int, default=50)
    ap.add_argument("--d", type=int, default=32)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--epsilon", type=float, nargs="+", default=[1.0, 0.1, 0.05])
    ap.add_argument("--tolerance", type=float, default=1e-9,
                    help="ours: L1 column marginal error; POT stopThr (L2, checked every 10 iterations)")
    ap.add_argument("--max-iterations", type=int, default=10000)
    ap.add_argument("--repeat-cpp", type=int, default=2000)
    ap.add_argument("--repeat-pot", type=int, default=200)
    ap.add_argument("--epsilon-scaling", type=int, default=0,
                    help="1 = let the C++ solver use epsilon scaling (library default); 0 = plain Sinkhorn")
    ap.add_argument("--float", action="store_true",
                    help="solve in single precision on the C++ side (tolerance raised to 1e-6)")
    args = ap.parse_args()

    print(f"numpy {np.__version__}, POT {ot.__version__}, OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE')}, "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE')}")
    worst_ratio = None
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([args.compare, "write-inputs", tmp, "--n", str(args.n), "--m", str(args.m),
                        "--d", str(args.d), "--seed", str(args.seed)], check=True)
        x = np.loadtxt(os.path.join(tmp, "x.txt"), ndmin=2)
        y = np.loadtxt(os.path.join(tmp, "y.txt"), ndmin=2)
        cost = np.loadtxt(os.path.join(tmp, "cost.txt"), ndmin=2)
        print(f"inputs: X {x.shape}, Y {y.shape}, cost in [{cost.min():.3f}, {cost.max():.3f}]; "
              f"NumPy cosine cost vs C++: max diff {np.abs(cosine_cost(x, y) - cost).max():.2e}")
        a = np.full(args.n, 1.0 / args.n)
        b = np.full(args.m, 1.0 / args.m)
        for eps in args.epsilon:
            out = subprocess.run([args.compare, "solve", tmp, "--epsilon", repr(eps), "--tolerance",
                                  repr(args.tolerance), "--max-iterations", str(args.max_iterations),
                                  "--repeat", str(args.repeat_cpp), "--epsilon-scaling",
                                  str(args.epsilon_scaling)] + (["--float"] if args.float else []),
                                 check=True, capture_output=True, text=True).stdout
            ours = dict(kv.split("=") for kv in out.split())
            plan_ours = np.loadtxt(os.path.join(tmp, "plan_rapl.txt"), ndmin=2)

            def pot_solve():
                return ot.sinkhorn(a, b, cost, eps, method="sinkhorn", numItermax=args.max_iterations,
                                   stopThr=args.tolerance)

            def pot_end_to_end():
                return ot.sinkhorn(a, b, cosine_cost(x, y), eps, method="sinkhorn",
                                   numItermax=args.max_iterations, stopThr=args.tolerance)

            plan_pot, log = ot.sinkhorn(a, b, cost, eps, method="sinkhorn", numItermax=args.max_iterations,
                                        stopThr=args.tolerance, log=True)
            pot_iterations = log.get("niter", -1)
            t_pot = median_time_us(pot_solve, args.repeat_pot)
            t_pot_e2e = median_time_us(pot_end_to_end, args.repeat_pot)
            t_ours = float(ours["rapl_solve_us"])
            t_ours_e2e = float(ours["rapl_end_to_end_us"])
            diff = np.abs(plan_ours - plan_pot).max()
            ratio = t_pot / t_ours
            ratio_e2e = t_pot_e2e / t_ours_e2e
            worst_ratio = ratio if worst_ratio is None else min(worst_ratio, ratio)
            print(f"eps={eps:g} [{ours.get('isa', '?')}]: ours {t_ours:.1f} us ({ours['iterations']} it, converged={ours['converged']}), "
                  f"POT {t_pot:.1f} us ({pot_iterations} it) -> {ratio:.1f}x | end to end: ours "
                  f"{t_ours_e2e:.1f} us, POT {t_pot_e2e:.1f} us -> {ratio_e2e:.1f}x | "
                  f"max |plan diff| {diff:.2e} (plan entries ~{1.0 / (args.n * args.m):.1e}); "
                  f"cost ours {float(ours['total_cost']):.12f} POT {np.sum(cost * plan_pot):.12f}")
            if diff > 1e-6:
                print(f"FAIL: plans differ by {diff:.2e} > 1e-6", file=sys.stderr)
                return 1
    print(f"worst speed-up (solve) {worst_ratio:.1f}x; budget >= 50x: {'met' if worst_ratio >= 50 else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

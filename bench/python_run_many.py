#!/usr/bin/python3
"""run_many's speed-up over runs one by one (20 jumps of 3 s, medians of 3).

PYTHONPATH=build/python /usr/bin/python3 bench/python_run_many.py [--jobs N]
"""
import argparse
import os
import statistics
import time

import baleka

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--runs", type=int, default=20)
args = ap.parse_args()
scenario = os.path.join(here, "..", "scenarios", "jump_table91.yaml")
scs = [baleka.load(scenario, set={"drive.peak_current_a": 40 + k}) for k in range(args.runs)]
baleka.run(scs[0])  # warm: the model's compile cache


def timed(f):
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


serial = timed(lambda: [baleka.run(s) for s in scs])
pooled = timed(lambda: baleka.run_many(scs, jobs=args.jobs))
print(f"{args.runs} runs: one by one {serial:.2f} s, run_many(jobs={args.jobs}) {pooled:.2f} s: "
      f"{serial / pooled:.2f}x")

"""How well cf.suspensions.Feeding holds the inlet's tube hematocrit (doc/suspensions.md):
an open pipe (radius 10, length 80 lattice units, Poiseuille inflow of mean velocity 0.015)
fed with soft capsules of radius 3.5 (the test's set-up, testsuite/python/test_feeding.py) at
several targets; per target the zone's hematocrit averaged after the first transit, its
standard deviation, the cells inserted (from the reservoir / placed at random), skipped and
removed.

    build/pycortexflow maintainer/studies/feeding_hematocrit.py [--steps 12000] [--targets 0.1 0.2 0.25]
"""

import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "testsuite" / "python"))
from test_feeding import capsule_species, open_pipe  # noqa: E402

from cortexflow import suspensions  # noqa: E402


def run(target, steps, seed):
    system = open_pipe()
    feeding = suspensions.Feeding(capsule_species(), hematocrit=target, check_every=20, seed=seed)
    system.feeding = feeding
    started = time.perf_counter()
    system.integrator.run(steps, progress=False)
    seconds = time.perf_counter() - started
    step = np.array([s["step"] for s in feeding.samples])
    zone = np.array([s["hematocrit"][0] for s in feeding.samples])[step > 3200]
    random = sum(1 for r in feeding.inserted if r["placed"] == "random")
    error = 100 * (zone.mean() / target - 1)
    return (f"| {target:.2f} | {zone.mean():.4f} | {error:+.1f} % | {zone.std():.3f} | {len(feeding.inserted)} "
            f"({random} random) | {feeding.skipped} | {len(feeding.removed)} | {seconds:.0f} s |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=12000)
    parser.add_argument("--targets", type=float, nargs="+", default=[0.1, 0.2, 0.25])
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    print("| target | zone mean | error | zone std | inserted | skipped | removed | wall |")
    print("|---|---|---|---|---|---|---|---|")
    for target in args.targets:
        try:
            print(run(target, args.steps, args.seed), flush=True)
        except (ValueError, RuntimeError) as error:
            print(f"| {target:.2f} | failed: {error} |", flush=True)


if __name__ == "__main__":
    main()

#!/bin/bash
# Weak scaling (doc/parallel.md): 1, 2, 4 and 8 ranks, one 32^3 block and 8 capsules each
# (weak_scaling_benchmark.py), every run also on one rank for the comparison of the cells'
# positions. Oversubscribed on a machine with fewer cores: the bytes per step hold, the times
# do not. Prints a Markdown table.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${CORTEXFLOW_BUILD_DIR:-$here/../../build}"
out="$(mktemp -d)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
for ranks in 1 2 4 8; do
  "$build/pycortexflow" "$here/weak_scaling_benchmark.py" "$ranks" "$out/one_$ranks.json"
  if [ "$ranks" -gt 1 ]; then
    # Pinned while there is a core per rank (unpinned, two ranks sometimes share one core).
    binding="--oversubscribe"
    if [ "$ranks" -le "$(nproc)" ]; then binding="--bind-to core"; fi
    # shellcheck disable=SC2086
    mpiexec -n "$ranks" $binding "$build/pycortexflow" "$here/weak_scaling_benchmark.py" "$ranks" \
      "$out/many_$ranks.json"
  else
    cp "$out/one_1.json" "$out/many_1.json"
    cp "$out/one_1.npy" "$out/many_1.npy"
  fi
done
"$build/pycortexflow" - "$out" <<'PY'
import json, pathlib, sys
import numpy as np
out = pathlib.Path(sys.argv[1])
print("| ranks | halo (kB, messages) | all-to-all (kB, calls) | neighbours (kB, messages) | reductions (kB, calls) | "
      "broadcasts (kB) | all-gathers (kB) | total (kB) | end of a run (kB) | migrations | s per step | "
      "one rank's run: max position difference |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for ranks in (1, 2, 4, 8):
    many = json.loads((out / f"many_{ranks}.json").read_text())
    one = json.loads((out / f"one_{ranks}.json").read_text())
    p = many["per_step"]
    total = sum(p[k] for k in p if k.endswith("bytes")) / 1e3
    diff = np.abs(np.load(out / f"many_{ranks}.npy") - np.load(out / f"one_{ranks}.npy")).max()
    print(f"| {ranks} | {p['halo_bytes'] / 1e3:.1f}, {p['halo_messages']:.0f} | {p['exchange_bytes'] / 1e3:.1f}, "
          f"{p['exchange_calls']:.1f} | {p['neighbour_bytes'] / 1e3:.2f}, {p['neighbour_messages']:.1f} | "
          f"{p['reduce_bytes'] / 1e3:.3f}, {p['reduce_calls']:.1f} | "
          f"{p['broadcast_bytes'] / 1e3:.2f} | {p['gather_bytes'] / 1e3:.2f} | {total:.1f} | "
          f"{many['end_of_run_bytes'] / 1e3:.0f} | {many['migrations']} | "
          f"{many['seconds_per_step']:.4f} (one rank: {one['seconds_per_step']:.4f}) | {diff:.1e} |")
PY
rm -rf "$out"

#!/usr/bin/env bash
# MPI against threads on this machine (about 1 minute): 1 rank x 2 OpenMP threads, then 2 MPI
# ranks x 1 thread, on a periodic 128^3 TRT lattice, alternating three rounds so that the
# machine's noise hits both alike; the best of each counts. Prints the ratio and writes
# build/lb_mpi_benchmark.json. Arguments go to lb_mpi_benchmark (e.g. --size=64).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
bash maintainer/setup.sh >/dev/null
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
program=build/maintainer/benchmarks/lb_mpi_benchmark
threads_runs=()
ranks_runs=()
for round in 1 2 3; do
  threads_runs+=("$(OMP_NUM_THREADS=2 OMP_PROC_BIND=close OMP_PLACES=cores "$program" "$@")")
  ranks_runs+=("$(OMP_NUM_THREADS=1 mpiexec -n 2 --bind-to core -x OMP_NUM_THREADS "$program" "$@")")
done
printf '%s\n' "${threads_runs[@]}" "${ranks_runs[@]}" | /usr/bin/python3 -c '
import json, sys
runs = [json.loads(line) for line in sys.stdin if line.strip()]
threads = max((r for r in runs if r["ranks"] == 1), key=lambda r: r["mlups"])
ranks = max((r for r in runs if r["ranks"] == 2), key=lambda r: r["mlups"])
ratio = ranks["mlups"] / threads["mlups"]
print("| run | size | MLUPS | halo exchange share |")
print("|---|---|---|---|")
for label, r in (("1 rank x 2 threads", threads), ("2 ranks x 1 thread", ranks)):
    size, mlups, share = r["size"], r["mlups"], 100 * r["halo_exchange_share"]
    print(f"| {label} | {size}^3 | {mlups:.1f} | {share:.1f} % |")
print(f"\n2 ranks / 2 threads = {100 * ratio:.0f} %")
json.dump({"threads": threads, "ranks": ranks, "ratio": ratio, "all": runs},
          open("build/lb_mpi_benchmark.json", "w"), indent=2)
'

#!/bin/bash
# The 100-RBC suspension step on 1 thread, 2 threads and 2 ranks (pinned), alternating over
# ROUNDS rounds (default 4; about a minute each), and the parallel efficiency of each against
# the round's one-thread time. Prints a Markdown table (doc/benchmarks.md).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${CORTEXFLOW_BUILD_DIR:-$here/../../build}"
rounds="${1:-4}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
script="$here/suspension_parallel_benchmark.py"
echo "| round | 1 thread (ms) | 2 threads (ms) | 2 ranks (ms) | 2 threads of ideal | 2 ranks of ideal | threads / ranks |"
echo "|---|---|---|---|---|---|---|"
for round in $(seq 1 "$rounds"); do
  one=$(OMP_NUM_THREADS=1 "$build/pycortexflow" "$script" 1 | awk '{print $3}')
  two=$(OMP_NUM_THREADS=2 "$build/pycortexflow" "$script" 2 | awk '{print $3}')
  ranks=$(mpiexec -n 2 --bind-to core -x OMP_NUM_THREADS=1 "$build/pycortexflow" "$script" 1 | awk '{print $3}')
  awk -v r="$round" -v a="$one" -v b="$two" -v c="$ranks" 'BEGIN {
    printf "| %d | %.1f | %.1f | %.1f | %.0f %% | %.0f %% | %.2f |\n", r, 1e3 * a, 1e3 * b, 1e3 * c,
      100 * a / (2 * b), 100 * a / (2 * c), b / c }'
done

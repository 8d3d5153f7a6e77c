#!/usr/bin/env bash
# Runs the LB benchmark on this machine (about 2 minutes): table on stdout, JSON in
# build/lb_benchmark.json. Close other work first: the machine's noise shows in the numbers.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
bash maintainer/setup.sh >/dev/null
# Threads pinned to distinct cores: unpinned, the scheduler sometimes stacks both threads of a
# 2-thread run on one core for a while, which showed as one configuration running at 60 %.
OMP_PROC_BIND=close OMP_PLACES=cores \
  build/maintainer/benchmarks/lb_benchmark --json=build/lb_benchmark.json "$@"

#!/usr/bin/env bash
# Runs the LB benchmark on this machine (about 2 minutes): table on stdout, JSON in
# build/lb_benchmark.json. Close other work first: the machine's noise shows in the numbers.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
bash maintainer/setup.sh >/dev/null
build/maintainer/benchmarks/lb_benchmark --json=build/lb_benchmark.json "$@"

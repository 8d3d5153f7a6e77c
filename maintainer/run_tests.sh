#!/usr/bin/env bash
# The whole test suite: set-up (quick when everything is in place), then one ctest call with
# the C++ unit tests, the Python API tests, the LB validations (reduced size; full size with
# CORTEXFLOW_FULL_VALIDATION=1), the clang-format check and the Sphinx docs build.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash maintainer/setup.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ctest --test-dir build --output-on-failure "$@"

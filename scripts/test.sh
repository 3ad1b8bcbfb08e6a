#!/usr/bin/env bash
# README command 2: build and run the whole test suite with ctest. Warnings are errors here.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DNAVMC_WERROR=ON
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"

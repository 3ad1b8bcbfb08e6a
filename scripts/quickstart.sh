#!/usr/bin/env bash
# README command 1: install dependencies, build (Release) and run the main job on the built-in
# default scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/app/navmc simulate

#!/usr/bin/env bash
# Installs the peer solvers into perf/peers/.venv (PyPI: elkai, fast-tsp, ortools, numpy).
set -euo pipefail
cd "$(dirname "$0")"
python3 -m venv .venv
.venv/bin/pip install -q elkai==2.0.1 fast-tsp ortools numpy
.venv/bin/pip freeze | grep -Ei 'elkai|fast|ortools|numpy'

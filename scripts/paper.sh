#!/usr/bin/env bash
# The paper's hoist start-up, end to end: set up a virtual environment (.venv, once), install the
# package at the versions of constraints.txt (the lock file), run scripts/paper_hoist.yaml and write
# its time series, metrics, Figures 4-8 and video into runs/paper_hoist/.
# Usage: bash scripts/paper.sh [extra quaycrane run options, e.g. --set duration=2]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet -c constraints.txt -e .  # the versions in the lock file
# Bytecode for the package's own modules: an editable install leaves them as sources, which every new
# process compiles again where PYTHONDONTWRITEBYTECODE is set (as on CI): 0.1-0.4 s of a run's start-up.
.venv/bin/python -m compileall -q quaycrane_mj
.venv/bin/quaycrane run scripts/paper_hoist.yaml --out runs/paper_hoist --video "$@"

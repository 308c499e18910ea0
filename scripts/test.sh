#!/usr/bin/env bash
# The test suite: set up a virtual environment (.venv, once), install the package with its test
# extras, run pytest. Exits non-zero when a test fails.  Usage: bash scripts/test.sh [pytest options]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet -e '.[test]'
.venv/bin/python -m pytest -q "$@"

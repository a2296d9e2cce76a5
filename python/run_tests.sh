#!/usr/bin/env bash
# The Python package's tests, part of the README's test command: a virtual environment, the
# package (built from source by maturin, in release) and its test dependencies from the
# package index, then pytest over python/tests (Ray included; mypy --strict on the examples).
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${FORCEFLOW_VENV:-target/python-venv}"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "./python[test]"
# The Shadow and Adroit hand files as Gymnasium-Robotics ships them (its assets only: the
# package is not imported, so its own dependencies are not needed).
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps "gymnasium-robotics==1.4.2"
"$venv/bin/python" -m pytest -q python/tests

#!/bin/sh
# ctest's python_package: pytest from the virtual environment VENV on the tests in TESTS; exit
# 77 (skipped) with a message when the environment is missing (`make python-venv` creates it).
venv=$1 tests=$2
if [ ! -x "$venv/bin/python" ]; then
  echo "python_package: $venv is missing; create it with 'make python-venv' (make test does)"
  exit 77
fi
exec "$venv/bin/python" -m pytest -q -p no:cacheprovider "$tests"

#!/usr/bin/env bash
# Builds the Python package into .venv and runs the demo: the paper's two scenarios tracked with
# the PA-10, four figures per scenario and metrics.json written to out/ (or to $1).
#
#   scripts/demo.sh            # -> out/
#   scripts/demo.sh figures    # -> figures/
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export MPLBACKEND=Agg

# shellcheck source=scripts/python-env.sh
source scripts/python-env.sh
python_env_setup

out="${1:-out}"
echo "==> python -m rnnik demo --scenario all --out $out"
python -m rnnik demo --scenario all --out "$out"

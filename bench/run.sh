#!/usr/bin/env bash
# Serpentine benchmark, quoted in the closing notes:
# - PyElastica's continuum snake (venv pinned by bench/requirements.txt) beside snakec;
# - kinematic-snake, the same COM model in Python (venv pinned by
#   bench/requirements-kinematic-snake.txt), beside snakec;
# - the §4.2.3 robot's simulated seconds per wall second, one env and a batch;
# - the navigation environment from Python against its NumPy port (bench/nav_env.py),
#   in the project venv that scripts/setup.sh makes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV=.venv-bench
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q -r bench/requirements.txt
fi
# kinematic-snake needs NumPy 1 / SciPy 1.13: its own venv.
KS=.venv-ks
if [ ! -x "$KS/bin/python" ]; then
  python3 -m venv "$KS"
  "$KS/bin/pip" install -q -r bench/requirements-kinematic-snake.txt
fi
mkdir -p target/bench
"$VENV/bin/python" bench/pyelastica_snake.py target/bench/pyelastica.json 11
"$KS/bin/python" bench/kinematic_snake_check.py target/bench/kinematic_snake.json
cargo run --release --example bench_serpentine -- target/bench/pyelastica.json target/bench/kinematic_snake.json
scripts/setup.sh
.venv-validators/bin/python bench/nav_env.py

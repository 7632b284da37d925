#!/usr/bin/env bash
# The spiral6 encapsulating radius over bend × twist (about 10^8 points by default),
# written four ways side by side, each timed as a whole command (wall clock):
#   1. snakec sweep -o OUT.parquet
#   2. snakec sweep -o OUT.csv
#   3. snakec sweep -o /dev/null (the CSV path without the disk)
#   4. numpy + pyarrow, the same closed form streamed to Parquet in row groups
#      (bench/sweep_parquet_numpy.py, which also checks its column against snakec's
#      within 1e-12 relative).
# usage: bench/sweep_parquet.sh [BEND_STEP_DEG [TWIST_STEP_DEG]]
#   default 0.0145 and 0.0179: 10001 × 10001 points; 0.145 and 0.179 give 10^6.
# Needs the validators' venv (scripts/setup.sh) for pyarrow; writes to target/bench/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BEND_STEP=${1:-0.0145}
TWIST_STEP=${2:-0.0179}
PY=${SNAKEC_VALIDATOR_PYTHON:-.venv-validators/bin/python}
OUT=target/bench/sweep
mkdir -p "$OUT"
# SNAKEC=path skips the build (e.g. a binary that is already fresh).
if [ -z "${SNAKEC:-}" ]; then
  cargo build --release --bin snakec
fi
S=${SNAKEC:-target/release/snakec}
ARGS=(sweep designs/spiral6.toml --vary "waveform.bend=5deg..150deg:${BEND_STEP}deg"
      --vary "spiral.twist=1deg..180deg:${TWIST_STEP}deg" --metric encapsulating_radius
      --max-points 1000000000)
# Points per second of a whole command: the count comes from its own report.
timed() {
  local label=$1; shift
  local t0 t1 log
  log=$(mktemp)
  t0=$(date +%s.%N)
  "$@" 2>"$log"
  t1=$(date +%s.%N)
  local points
  points=$(sed -n 's/^wrote [0-9]* rows of \([0-9]*\) points.*/\1/p' "$log")
  python3 -c "import sys; p,t=int(sys.argv[1]),float(sys.argv[2])-float(sys.argv[3]); print('%-28s %11d points %7.2f s %8.2f M points/s' % (sys.argv[4], p, t, p/t/1e6))" \
    "$points" "$t1" "$t0" "$label"
  rm -f "$log"
}
echo "spiral6 encapsulating radius, bend step ${BEND_STEP}deg × twist step ${TWIST_STEP}deg, $(nproc) cores"
# Each output is timed as a fresh file: replacing an existing one adds the file
# system's own cost (ext4 writes the new file out before a rename over an old one,
# about 1.4 s for 1 GB), which belongs to the disk, not to the sweep. sync first, so
# the last run's write-back does not land in this one.
rm -f "$OUT/snakec.parquet" "$OUT/snakec.csv"
sync
timed "snakec -> Parquet" "$S" "${ARGS[@]}" -o "$OUT/snakec.parquet"
timed "snakec -> CSV" "$S" "${ARGS[@]}" -o "$OUT/snakec.csv"
rm -f "$OUT/snakec.csv"
timed "snakec -> /dev/null (CSV)" "$S" "${ARGS[@]}" -o /dev/null
"$PY" bench/sweep_parquet_numpy.py --bend-step "$BEND_STEP" --twist-step "$TWIST_STEP" \
  --out "$OUT/numpy.parquet" --check "$OUT/snakec.parquet"

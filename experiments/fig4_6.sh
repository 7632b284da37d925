#!/usr/bin/env bash
# Fig 4.6 (the fixed target (0, 0.5 m)) and Table 4.1 (random targets): trains the four
# learners with `snakec train` for each seed, then scores every run with `snakec
# evaluate RUN` and draws the learning curves of each task (examples/rl_curves.rs).
# Runs already in runs/ are resumed, so the script can be restarted after a stop.
# Each run's output (with its wall time) is appended to runs/TASK-ALGO-SEED.log.
# runs/ holds the checkpoints and does not outlive the machine, so each finished run's
# small records (config.toml, log.csv, evaluate.csv/.md, the log) are copied to
# experiments/runs/TASK-ALGO-SEED/, which is committed; the curves and the table are
# drawn from there, so they cover every run ever finished, not only this machine's.
# usage: experiments/fig4_6.sh [TASK=fixed|random] [EPOCHS] [SEEDS] [JOBS] [STEPS_PER_PERIOD]
#   STEPS_PER_PERIOD: the training simulator's time steps (default: the design's 100);
#   evaluation always uses the design's own resolution.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
TASK=${1:-fixed}
EPOCHS=${2:-10000}
SEEDS=${3:-"0 1 2"}
JOBS=${4:-2}
STEPS=${5:-}
# SNAKEC=path pins the binary, so that rebuilding during long runs cannot change them;
# DESIGN=path pins the design the same way (a binary refuses fields newer than itself).
# (--workspace: the same features as the main build, so nothing is rebuilt for this.)
[ -z "${SNAKEC:-}" ] && cargo build --release --workspace --bin snakec
S=${SNAKEC:-target/release/snakec}
DESIGN=${DESIGN:-designs/nav2023.toml}
mkdir -p runs
one() {
  local algo=$1 seed=$2 dir=runs/$TASK-$1-$2
  local res=()
  [ -n "$STEPS" ] && res=(--steps-per-period "$STEPS")
  if [ -f "$dir/checkpoint.safetensors" ]; then
    "$S" train --resume --epochs "$EPOCHS" -o "$dir" 2>>"$dir.log"
  else
    "$S" train "$DESIGN" --algo "$algo" --task "$TASK" --epochs "$EPOCHS" --seed "$seed" \
      "${res[@]}" -o "$dir" 2>>"$dir.log"
  fi
  "$S" evaluate "$dir" --targets 50 --seeds 0 --markdown "$dir/evaluate.md" > /dev/null
  local keep=experiments/runs/$TASK-$algo-$seed
  mkdir -p "$keep"
  cp "$dir"/{config.toml,log.csv,evaluate.csv,evaluate.md} "$keep/"
  cp "$dir.log" "$keep/train.log"
}
export -f one
export S TASK EPOCHS STEPS DESIGN
for seed in $SEEDS; do for algo in ber ddpg her ppo; do echo "$algo $seed"; done; done |
  xargs -P "$JOBS" -L 1 bash -c 'one "$0" "$1"'
cargo build --release --workspace --example rl_curves
target/release/examples/rl_curves experiments/runs/"$TASK"-* -o "docs/rl/$TASK"

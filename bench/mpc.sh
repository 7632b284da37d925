#!/usr/bin/env bash
# Model-predictive navigation, the numbers docs/rl.md quotes:
# 1. the planner configurations on one thread (planning CPU per episode and per step,
#    Table 4.1 metrics on 50 half-ring targets), examples/mpc_bench.rs;
# 2. Table 4.1's protocol through the CLI: the default planner (deterministic: one
#    seed), random shooting over three seeds, and uniformly random actions;
# 3. the robustness study: the default planner, planning on the nominal model, on plants
#    with each parameter at 1 ± 0.1, 0.2, 0.3;
# 4. the same at ±0.2 with online re-fitting of K_b and μ_t and a 5-period horizon.
# Outputs go to target/bench/mpc/; about 80 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT=target/bench/mpc
mkdir -p "$OUT"
cargo build --release --example mpc_bench --bin snakec
RAYON_NUM_THREADS=1 target/release/examples/mpc_bench 50 1 | tee "$OUT/configs.txt"
S=target/release/snakec
D=designs/nav2023.toml
$S evaluate $D --controller mpc --seeds 0 -o "$OUT/nominal-grid.csv" --markdown "$OUT/nominal-grid.md"
$S evaluate $D --controller mpc --planner random -o "$OUT/nominal-random.csv" --markdown "$OUT/nominal-random.md"
$S evaluate $D --controller random -o "$OUT/nominal-actions.csv" --markdown "$OUT/nominal-actions.md"
$S evaluate $D --controller mpc --seeds 0 --mismatch-levels 0.1,0.2,0.3 \
  -o "$OUT/mismatch.csv" --markdown "$OUT/mismatch.md"
$S evaluate $D --controller mpc --seeds 0 --horizon 5 --adapt --mismatch-levels 0.2 \
  -o "$OUT/mismatch-adapt.csv" --markdown "$OUT/mismatch-adapt.md"

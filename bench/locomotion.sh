#!/usr/bin/env bash
# Locomotion sweeps, the numbers docs/sweep.md quotes:
# 1. the resolution study behind locomotion::Resolution::SWEEP (examples/
#    locomotion_resolution.rs): error against the converged run and CPU time a point;
# 2. the 10,000-point amplitude × bias sweep of snake6 (goal: under 60 s on 2 cores),
#    on 2 threads and on 1, with its wall and CPU time.
# Outputs go to target/bench/locomotion/; about 3 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT=target/bench/locomotion
mkdir -p "$OUT"
cargo build --release --example locomotion_resolution --bin snakec
target/release/examples/locomotion_resolution 20,64,1 16,64,1 20,48,1 20,64,0.25 | tee "$OUT/resolution.txt"
for threads in 2 1; do
  /usr/bin/time -f "threads $threads: %e s wall, %U s user" \
    target/release/snakec sweep designs/snake6.toml --threads "$threads" \
      --vary 'waveform.amplitude=50kPa..168.8kPa:1.2kPa' --vary 'waveform.bias=0kPa..29.7kPa:0.3kPa' \
      --set 'waveform.steer="left"' -o "$OUT/amplitude-bias-$threads.csv" --plot "$OUT/amplitude-bias.svg" \
      2>&1 | tee "$OUT/sweep-$threads.txt"
done
cmp "$OUT/amplitude-bias-1.csv" "$OUT/amplitude-bias-2.csv" && echo "1 and 2 threads: the same rows"

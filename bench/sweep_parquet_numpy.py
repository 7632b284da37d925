"""numpy + pyarrow beside `snakec sweep -o OUT.parquet` (bench/sweep_parquet.sh).

The spiral6 encapsulating radius over the same bend × twist grid, with the closed form
of bench/sweep_vs_numpy.py (the screw axis of one section, eq 5.25 at the midpoint),
computed a block of bend values at a time and streamed to Parquet as one row group
per block, so memory stays flat as in snakec. Prints points/s for the whole run, then
checks its grid against snakec's file (--check) to 1e-15 rad and its radius column
to 1e-12 relative.

usage: python bench/sweep_parquet_numpy.py --bend-step 0.0145 --twist-step 0.0179
           --out numpy.parquet [--check snakec.parquet]
"""
import argparse
import os
import sys
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_vs_numpy import closed  # noqa: E402  (the same closed form)


def axis(start, end, step):
    """Grid values as snakec makes them: start + step·i, radians."""
    start, end, step = np.radians(start), np.radians(end), np.radians(step)
    count = int(np.floor((end - start) / step + 1e-9)) + 1
    return start + step * np.arange(count)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bend-step", type=float, default=0.0145)
    ap.add_argument("--twist-step", type=float, default=0.0179)
    ap.add_argument("--out", required=True)
    ap.add_argument("--check")
    ap.add_argument("--rows-per-group", type=int, default=1 << 20)
    args = ap.parse_args()
    bend = axis(5.0, 150.0, args.bend_step)
    twist = axis(1.0, 180.0, args.twist_step)
    per_block = max(1, args.rows_per_group // twist.size)
    schema = pa.schema([
        pa.field("waveform.bend", pa.float64(), nullable=False, metadata={"unit": "rad"}),
        pa.field("spiral.twist", pa.float64(), nullable=False, metadata={"unit": "rad"}),
        pa.field("encapsulating_radius", pa.float64(), metadata={"unit": "m"}),
    ])
    t0 = time.perf_counter()
    with pq.ParquetWriter(args.out, schema, compression="none", use_dictionary=False) as w:
        for i in range(0, bend.size, per_block):
            b = np.repeat(bend[i:i + per_block], twist.size)  # first --vary outermost
            g = np.tile(twist, min(per_block, bend.size - i))
            r = closed(b, g)
            w.write_table(pa.table([b, g, r], schema=schema))
    t = time.perf_counter() - t0
    n = bend.size * twist.size
    print("%-28s %11d points %7.2f s %8.2f M points/s" % ("numpy + pyarrow -> Parquet", n, t, n / t / 1e6))
    if args.check:
        ours, theirs = pq.ParquetFile(args.out), pq.ParquetFile(args.check)
        assert theirs.metadata.num_rows == n, (theirs.metadata.num_rows, n)
        worst, grid_same = 0.0, True
        for a, b in zip(ours.iter_batches(batch_size=1 << 20), theirs.iter_batches(batch_size=1 << 20)):
            for c in ("waveform.bend", "spiral.twist"):
                grid_same &= bool(np.allclose(a[c].to_numpy(), b[c].to_numpy(), rtol=0, atol=1e-15))
            x, y = a["encapsulating_radius"].to_numpy(), b["encapsulating_radius"].to_numpy()
            worst = max(worst, float(np.max(np.abs(x - y) / np.abs(y))))
        print("grid equal (1e-15 rad): %s; max relative difference of the radius to snakec: %.2e" % (grid_same, worst))
        if not grid_same or worst > 1e-12:
            sys.exit("results disagree")


if __name__ == "__main__":
    main()

"""Reads sweep Parquet files with pyarrow and with polars, for tests/sweep_parquet.rs.

usage: read_parquet.py FILE [FILE ...]

The files are concatenated row-wise (as shards are). Prints one JSON object: the
schema as pyarrow reads it (name, type, nullable, field metadata), the file metadata
of the first file, and the columns as each library reads them. Values are written as
repr() strings, which round-trip exactly, and nulls as null.
"""
import json
import sys

import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq


def cells(values):
    # Words (a field varied over words) as they are, numbers as exact repr() strings.
    return [None if v is None else v if isinstance(v, str) else repr(float(v)) for v in values]


def main():
    files = sys.argv[1:]
    tables = [pq.read_table(f) for f in files]
    table = pa.concat_tables(tables)
    schema = tables[0].schema
    meta = {k.decode(): v.decode() for k, v in (schema.metadata or {}).items() if not k.startswith(b"ARROW:")}
    fields = [
        {
            "name": f.name,
            "type": str(f.type),
            "nullable": f.nullable,
            "metadata": {k.decode(): v.decode() for k, v in (f.metadata or {}).items()},
        }
        for f in schema
    ]
    frame = pl.concat([pl.read_parquet(f) for f in files])
    print(json.dumps({
        "fields": fields,
        "metadata": meta,
        "row_groups": [pq.ParquetFile(f).metadata.num_row_groups for f in files],
        "pyarrow": {c: cells(table.column(c).to_pylist()) for c in table.column_names},
        "polars_dtypes": [str(t) for t in frame.dtypes],
        "polars": {c: cells(frame[c].to_list()) for c in frame.columns},
    }))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Check that two study tables are the same: compare_tables.py A.parquet B.parquet

Same schema (column names, order and Arrow types), same number of rows, unique non-null `case`
values, and, after sorting both by `case`, every column equal row by row except `wall_s` (wall
time differs between runs). Nulls must be nulls in both. Floats are compared exactly (the cases
are computed deterministically): NaN equals NaN, 0.0 and -0.0 differ.

Exit status: 0 equal, 1 different, 2 usage or unreadable file.
"""

import math
import sys

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

KEY = "case"
IGNORED = {"wall_s"}
MAX_SHOWN = 5


def has_float(t: pa.DataType) -> bool:
    if pa.types.is_floating(t):
        return True
    return any(has_float(t.field(i).type) for i in range(t.num_fields))


def same(x, y) -> bool:
    """Exact equality of two values from to_pylist(), recursively."""
    if x is None or y is None:
        return x is None and y is None
    if isinstance(x, float) and isinstance(y, float):
        if math.isnan(x) or math.isnan(y):
            return math.isnan(x) and math.isnan(y)
        return x == y and math.copysign(1.0, x) == math.copysign(1.0, y)
    if isinstance(x, dict) and isinstance(y, dict):
        return x.keys() == y.keys() and all(same(x[k], y[k]) for k in x)
    if isinstance(x, (list, tuple)) and isinstance(y, (list, tuple)):
        return len(x) == len(y) and all(same(u, v) for u, v in zip(x, y))
    return type(x) is type(y) and x == y


def fail(msg: str) -> None:
    print(f"compare_tables: {msg}", file=sys.stderr)
    sys.exit(1)


def read(path: str) -> pa.Table:
    try:
        return pq.read_table(path)
    except Exception as e:  # noqa: BLE001 - any read error is a usage error here
        print(f"compare_tables: cannot read {path}: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(2)


def check_key(t: pa.Table, path: str) -> None:
    if KEY not in t.column_names:
        fail(f"{path}: no column {KEY!r} (columns: {', '.join(t.column_names)})")
    col = t.column(KEY)
    if col.null_count:
        fail(f"{path}: {col.null_count} null {KEY!r} values")
    distinct = pc.count_distinct(col).as_py()
    if distinct != t.num_rows:
        dup = [v for v, n in zip(*pc.value_counts(col).flatten()) if n.as_py() > 1]
        shown = ", ".join(str(v.as_py()) for v in dup[:MAX_SHOWN])
        fail(f"{path}: {t.num_rows - distinct} duplicate {KEY!r} values, e.g. {shown}")


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[0], file=sys.stderr)
        return 2
    pa_, pb_ = argv[1], argv[2]
    a, b = read(pa_), read(pb_)

    fa = [(f.name, f.type) for f in a.schema]
    fb = [(f.name, f.type) for f in b.schema]
    if fa != fb:
        lines = [f"schemas differ ({pa_} | {pb_}):"]
        for i in range(max(len(fa), len(fb))):
            x = f"{fa[i][0]}: {fa[i][1]}" if i < len(fa) else "-"
            y = f"{fb[i][0]}: {fb[i][1]}" if i < len(fb) else "-"
            lines.append(f"  {'  ' if x == y else '! '}{x:<40} | {y}")
        fail("\n".join(lines))
    if a.num_rows != b.num_rows:
        fail(f"row counts differ: {a.num_rows} in {pa_}, {b.num_rows} in {pb_}")
    if a.num_rows == 0:
        fail(f"no rows in {pa_} and {pb_}: nothing compared")
    check_key(a, pa_)
    check_key(b, pb_)

    a = a.sort_by(KEY)
    b = b.sort_by(KEY)
    keys = a.column(KEY).to_pylist()
    if keys != b.column(KEY).to_pylist():
        only_a = sorted(set(keys) - set(b.column(KEY).to_pylist()))[:MAX_SHOWN]
        only_b = sorted(set(b.column(KEY).to_pylist()) - set(keys))[:MAX_SHOWN]
        fail(f"{KEY!r} values differ: only in {pa_}: {only_a}; only in {pb_}: {only_b}")

    compared, bad = [], []
    for name, typ in fa:
        if name in IGNORED:
            continue
        compared.append(name)
        ca, cb = a.column(name), b.column(name)
        # Arrow's equals is exact (nulls included) except for floats: NaN != NaN, 0.0 == -0.0.
        if not has_float(typ) and ca.equals(cb):
            continue
        xs, ys = ca.to_pylist(), cb.to_pylist()
        rows = [i for i, (x, y) in enumerate(zip(xs, ys)) if not same(x, y)]
        if rows:
            shown = "; ".join(f"{KEY}={keys[i]!r}: {xs[i]!r} != {ys[i]!r}" for i in rows[:MAX_SHOWN])
            bad.append(f"  {name} ({typ}): {len(rows)} of {len(xs)} rows differ, e.g. {shown}")
    if bad:
        fail(f"{len(bad)} of {len(compared)} columns differ ({pa_} != {pb_}):\n" + "\n".join(bad))

    ignored = sorted(IGNORED & set(a.column_names))
    note = f" ({', '.join(ignored)} ignored)" if ignored else ""
    print(f"compare_tables: OK, {a.num_rows} rows, {len(compared)} columns equal{note}: {pa_} == {pb_}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

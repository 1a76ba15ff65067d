#!/usr/bin/env python3
"""Read a pendulum .rrd back with the real Rerun SDK (rerun-sdk[datafusion]==0.36.3) and check it.

Usage: check_rrd.py FILE.rrd [--csv FILE.csv] [--min-rows N] [--exact] [--hash HASH] [--doc ENTITY TEXT]...

* opens the file with rerun.experimental.RrdReader(...).stream().collect() (works on files
  without a footer, i.e. after a crash) and reads the `tick` index as a DataFrame;
* checks that every scalar series has the same rows (with --exact; otherwise each is a gap-free
  prefix: a killed file may end each entity at another batch), ticks strictly increase,
  session_time is tick x period, |torque| stays finite, and the static metadata names the profile hash;
* with --doc ENTITY TEXT (repeatable): the static text document /ENTITY contains TEXT;
* with --csv: the first min(rrd, csv) rows of theta/omega/torque equal the CSV's values
  (exactly: both carry the same f64), and with --exact the row counts are equal.
Prints one JSON line with the counts; exit code 0 iff every check holds.
"""

import argparse
import json
import math
import sys

from rerun.experimental import RrdReader

SERIES = [
    "/state/theta",
    "/state/omega",
    "/desired/theta",
    "/desired/omega",
    "/torque/measured",
    "/torque/desired",
    "/energy",
    "/timing/period_error",
    "/timing/compute",
    "/timing/round_trip",
]


def fail(msg):
    print(f"check_rrd: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def col(name):
    return f"{name}:Scalars:scalars"


def read_csv(path):
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        rows = []
        for line in f:
            if not line.endswith("\n"):
                break  # a killed writer's partial last line
            rows.append(line.strip().split(","))
    idx = {name: i for i, name in enumerate(header)}
    if header[:4] != ["time", "position", "velocity", "torque"]:
        fail(f"{path}: header starts {header[:4]}, expected the reference's time,position,velocity,torque")
    return idx, rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("rrd")
    ap.add_argument("--csv")
    ap.add_argument("--min-rows", type=int, default=1)
    ap.add_argument("--exact", action="store_true")
    ap.add_argument("--hash")
    ap.add_argument("--doc", nargs=2, action="append", default=[], metavar=("ENTITY", "TEXT"))
    a = ap.parse_args()

    reader = RrdReader(a.rrd)
    recs = reader.recordings()
    if len(recs) != 1 or recs[0].application_id != "pendulum":
        fail(f"expected one 'pendulum' recording, found {recs}")
    store = reader.stream().collect()
    df = store.reader(index="tick", contents="/**").to_pandas()
    missing = [s for s in SERIES if col(s) not in df.columns]
    if missing:
        fail(f"missing series {missing}; columns: {list(df.columns)}")
    data = df[df[col("/state/theta")].notna()].sort_values("tick")
    n = len(data)
    # A cleanly closed file has every series on every row (--exact). A file cut by kill -9 may end
    # each entity's stream at a different batch: every series must then still be a gap-free
    # prefix of the rows, and the common prefix is what counts.
    common = n
    for s in SERIES:
        present = data[col(s)].notna().tolist()
        k = sum(present)
        if a.exact and k != n:
            fail(f"{s} has {k} rows, /state/theta has {n}")
        if present[:k] != [True] * k:
            fail(f"{s} has gaps: {k} of {n} rows, not a prefix")
        common = min(common, k)
    data = data.iloc[:common]
    n = common
    if n < a.min_rows:
        fail(f"{n} rows, expected at least {a.min_rows}")
    ticks = data["tick"].to_numpy()
    if not all(ticks[i] < ticks[i + 1] for i in range(n - 1)):
        fail("ticks do not increase")
    theta = [float(v[0]) for v in data[col("/state/theta")]]
    omega = [float(v[0]) for v in data[col("/state/omega")]]
    tau = [float(v[0]) for v in data[col("/torque/measured")]]
    if not all(math.isfinite(x) for x in theta + omega + tau):
        fail("non-finite values")
    times = [t.total_seconds() for t in data["session_time"]]
    if n > 2:
        period = (times[-1] - times[0]) / (ticks[-1] - ticks[0])
        for t, k in zip(times, ticks):
            if abs(t - times[0] - (k - ticks[0]) * period) > 1e-6:
                fail(f"session_time {t} does not match tick {k} x period {period}")

    static = store.reader(index=None).to_pandas()
    info = str(static["/meta/info:TextDocument:text"].iloc[0][0])
    profile = str(static["/meta/profile:TextDocument:text"].iloc[0][0])
    if "pendulum" not in info or "hash" not in profile:
        fail(f"metadata incomplete: {info!r}")
    if a.hash and a.hash not in info:
        fail(f"profile hash {a.hash} not in /meta/info: {info!r}")

    for entity, text in a.doc:
        column = f"/{entity}:TextDocument:text"
        if column not in static.columns:
            fail(f"no static document /{entity}; documents: {[c for c in static.columns if 'TextDocument' in c]}")
        doc = str(static[column].iloc[0][0])
        if text not in doc:
            fail(f"/{entity} does not contain {text!r}: {doc!r}")

    out = {"rows": n, "first_tick": int(ticks[0]) if n else None, "last_tick": int(ticks[-1]) if n else None}
    if a.csv:
        idx, rows = read_csv(a.csv)
        out["csv_rows"] = len(rows)
        if a.exact and len(rows) != n:
            fail(f"csv has {len(rows)} rows, rrd has {n}")
        m = min(n, len(rows))
        for i in range(m):
            r = rows[i]
            if int(r[idx["tick"]]) != int(ticks[i]):
                fail(f"row {i}: csv tick {r[idx['tick']]} != rrd tick {ticks[i]}")
            for name, series in (("position", theta), ("velocity", omega), ("torque", tau)):
                if float(r[idx[name]]) != series[i]:
                    fail(f"row {i}: csv {name} {r[idx[name]]} != rrd {series[i]!r}")
        out["compared_rows"] = m
    print(json.dumps(out))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Every pitwall command that prints tables, run with --format csv on small inputs, must write
one table that pandas.read_csv reads with its defaults: a header row of distinct, non-empty
names, the same number of fields in every row, no comment, title or blank lines, missing values
as empty cells (never "null"). Checked with the csv module, as strictly as pandas' default C
parser, and read by pandas.read_csv itself (Debian's python3-pandas), which must give the same
columns and rows. Then what goes with it: --table picks another table and an unknown name lists the
names; the table format keeps within 120 characters unless --wide; the dashboard's plan export
has the CLI's column names.

usage: csv_output.py --pitwall BINARY --shared DIR --source DIR
"""
import argparse
import csv
import io
import json
import os
import re
import subprocess
import sys
import tempfile

import pandas

FAILURES = []


def check(ok, what):
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what, file=sys.stderr)


def run(pitwall, args, expect=0):
    r = subprocess.run([pitwall] + args, capture_output=True, text=True, timeout=300)
    check(r.returncode == expect,
          f"pitwall {' '.join(args)}: exit {r.returncode}, expected {expect}: {r.stderr[-400:]}")
    return r


def strict_csv(text, what):
    """The rows of `text`, failing where pandas.read_csv's defaults would fail or mislead."""
    check(text.endswith("\n"), f"{what}: output ends without a newline")
    lines = text.split("\n")[:-1]
    check(len(lines) >= 2, f"{what}: {len(lines)} lines, expected a header and rows")
    for n, line in enumerate(lines, 1):
        check(line.strip() != "", f"{what}: line {n} is blank")
        check(not line.startswith("#"), f"{what}: line {n} is a comment: {line[:60]}")
    try:
        rows = list(csv.reader(io.StringIO(text), strict=True))
    except csv.Error as e:
        check(False, f"{what}: not CSV: {e}")
        return []
    if not rows:
        return rows
    header = rows[0]
    check(all(h.strip() for h in header), f"{what}: an empty column name in {header}")
    check(len(set(header)) == len(header), f"{what}: repeated column names in {header}")
    # A header of numbers is a table without one (pandas would take the first row as names).
    check(not any(re.fullmatch(r"-?[0-9.eE+-]+", h) for h in header),
          f"{what}: the first row looks like data, not a header: {header}")
    for n, row in enumerate(rows[1:], 2):
        check(len(row) == len(header),
              f"{what}: row {n} has {len(row)} fields, the header {len(header)}")
        check("null" not in row, f"{what}: row {n} has a 'null' cell (missing is empty)")
    # What a notebook does with it: no options, the same table.
    try:
        frame = pandas.read_csv(io.StringIO(text))
        check(list(frame.columns) == header,
              f"{what}: pandas.read_csv reads the columns {list(frame.columns)}, not {header}")
        check(len(frame) == len(rows) - 1,
              f"{what}: pandas.read_csv reads {len(frame)} rows, not {len(rows) - 1}")
    except Exception as e:  # pandas' parser errors have no common base class but Exception
        check(False, f"{what}: pandas.read_csv fails: {e}")
    return rows


def width(text):
    return max((len(line) for line in text.split("\n")), default=0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pitwall", required=True)
    ap.add_argument("--shared", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    p = a.pitwall
    lines = os.path.join(a.shared, "tracks", "racelines")
    telemetry = os.path.join(a.shared, "telemetry", "bahrain-2021-race-lap56.csv")
    tmp = tempfile.mkdtemp(prefix="pitwall-csv-")

    # Each command with tables, on inputs that take about a second at most (the shipped maps,
    # coarse steps). The main table's first columns say which table it is. Not run here, for
    # their cost: map build, fit and merge (a build), car fit (a fit), validate lap (25 solves);
    # they print through the same code (cli/output.cpp).
    commands = [
        (["plan", "--track", "bahrain", "--laps", "57", "--pit-laps", "20"], ["lap", "kind"]),
        (["sweep", "--track", "bahrain", "--points", "3", "--no-refine"], ["fuel_load_kg"]),
        (["mpc", "step", "--track", "bahrain", "--lap", "12", "--fuel-used-mj", "930",
          "--battery-mj", "3.1"], ["quantity", "value"]),
        (["mpc", "simulate", "--track", "bahrain"], ["lap", "kind"]),
        (["lap", "--track", "bahrain", "--method", "qss"], ["quantity", "value"]),
        (["lap", "--track", "bahrain", "--step-m", "20", "--trajectory", "--table", "trajectory"],
         ["s_m"]),
        (["track", "show", "bahrain"], ["quantity", "value"]),
        (["track", "import", os.path.join(lines, "Monza.csv"), "--step-m", "10"],
         ["quantity", "value"]),
        (["track", "derive", os.path.join(lines, "Sakhir.csv"), "--name", "bahrain", "--out",
          os.path.join(tmp, "bahrain.json")], ["quantity", "value"]),
        (["map", "show", "--track", "bahrain"], ["quantity", "value"]),
        (["map", "eval", "--track", "bahrain"], []),
        (["map", "plot", "--track", "bahrain", "--out-dir", tmp], ["figure"]),
        (["race", "direct", "--track", "bahrain", "--laps", "1", "--direct-step-m", "20"],
         ["lap", "p1_fuel_mj"]),
        (["validate", "lines", "--lines", "Norisring", "--step-m", "20", "--quiet"], ["line"]),
        (["car", "check", "--telemetry", telemetry, "--track", "bahrain", "--step-m", "20",
          "--mass-kg", "754", "--battery-mj", "-3.5", "--battery-init-mj", "4"],
         ["quantity"]),
    ]
    for args, first in commands:
        what = " ".join(args)
        r = run(p, args + ["--format", "csv"])
        rows = strict_csv(r.stdout, what)
        if rows:
            check(rows[0][:len(first)] == first, f"{what}: header {rows[0][:4]}, expected {first}")

    # --table: another table, and an unknown name lists the names.
    r = run(p, ["plan", "--track", "bahrain", "--laps", "57", "--table", "summary", "--format",
                "csv"])
    rows = strict_csv(r.stdout, "plan --table summary")
    check(rows and rows[0][0] == "quantity", "plan --table summary: not the summary table")
    r = run(p, ["plan", "--track", "bahrain", "--laps", "57", "--table", "nonesuch", "--format",
                "csv"], expect=2)
    check("--table" in r.stderr and "laps, summary" in r.stderr,
          f"an unknown --table names the flag and the tables: {r.stderr}")
    r = run(p, ["plan", "--track", "bahrain", "--laps", "57", "--table", "nonesuch", "--format",
                "json"], expect=2)
    try:
        err = json.loads(r.stdout)["error"]
        check(err["problems"][0]["field"] == "--table" and "laps" in err["problems"][0]["limit"],
              f"the JSON error names the field and the limit: {err}")
    except (ValueError, KeyError, IndexError) as e:
        check(False, f"--format json: the error is not a JSON error object ({e}): {r.stdout[:200]}")

    # The plan CSV and the dashboard's plan export have the same columns.
    plan_csv = run(p, ["plan", "--track", "bahrain", "--laps", "57", "--format", "csv"]).stdout
    cli_header = plan_csv.split("\n")[0].split(",")
    js = open(os.path.join(a.source, "server", "dashboard", "js", "plan.js")).read()
    m = re.search(r"export function planCsv.*?const header = \[(.*?)\];", js, re.S)
    check(m is not None, "server/dashboard/js/plan.js: no planCsv header")
    if m:
        dashboard = re.findall(r"'([^']*)'", m.group(1))
        check(dashboard == cli_header,
              f"the dashboard's plan CSV columns {dashboard} differ from the CLI's {cli_header}")

    # Tables within 120 characters by default, every column with --wide; in the race tables,
    # whose every number has a unit, no solver noise (2.919e-05 MJ, -1.279e-13 kg).
    for args in (["plan", "--track", "bahrain", "--laps", "57", "--pit-laps", "20"],
                 ["sweep", "--track", "bahrain", "--points", "3", "--no-refine"],
                 ["mpc", "simulate", "--track", "bahrain"],
                 ["lap", "--track", "bahrain", "--step-m", "20"],
                 ["map", "show", "--track", "bahrain"]):
        out = run(p, args).stdout
        check(width(out) <= 120, f"{' '.join(args)}: {width(out)} characters wide")
        if args[0] in ("plan", "sweep", "mpc"):
            noise = re.search(r".*\de-\d\d.*", out)
            check(noise is None, f"{' '.join(args)}: solver noise shown: {noise and noise[0]}")
    narrow = run(p, ["plan", "--track", "bahrain", "--laps", "57"]).stdout
    wide = run(p, ["plan", "--track", "bahrain", "--laps", "57", "--wide"]).stdout
    check("(7 more columns: --wide)" in narrow, "plan's table says how many columns --wide adds")
    check(all(c in wide for c in cli_header) and "more columns" not in wide,
          "plan --wide shows every column")

    if FAILURES:
        print(f"{len(FAILURES)} failures", file=sys.stderr)
        return 1
    print(f"ok: {len(commands)} commands' CSV, --table, widths, the dashboard's columns")
    return 0


if __name__ == "__main__":
    sys.exit(main())

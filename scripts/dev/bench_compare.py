#!/usr/bin/env python3
"""Compares two `bench` binaries row by row: RUNS interleaved runs of each (before, after, before, ...),
the median time per row, and the change in per cent. Rows present in only one binary are listed
apart. The machine should be otherwise idle.

  scripts/dev/bench_compare.py BEFORE/bench AFTER/bench [--runs 5] [--filter REGEX] [--out DIR]
"""
import argparse, json, os, statistics, subprocess, sys

ap = argparse.ArgumentParser()
ap.add_argument("before")
ap.add_argument("after")
ap.add_argument("--runs", type=int, default=5)
ap.add_argument("--filter", default="")
ap.add_argument("--out", default="reports/bench/compare")
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
times = {"before": {}, "after": {}}
for r in range(a.runs):
    for side in ("before", "after"):
        exe = getattr(a, side)
        out = os.path.join(a.out, f"{side}_{r}.json")
        cmd = [exe, f"--benchmark_out={out}", "--benchmark_out_format=json"]
        if a.filter:
            cmd.append(f"--benchmark_filter={a.filter}")
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        for b in json.load(open(out))["benchmarks"]:
            if b.get("run_type") == "aggregate":
                continue
            # process_time rows: CPU time; real_time rows: wall time (both what the row measures)
            t = b["real_time"] if "real_time" in b["name"] else b["cpu_time"]
            times[side].setdefault(b["name"], []).append(t * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1}[b["time_unit"]])
        print(f"run {r + 1}/{a.runs} {side} done", file=sys.stderr)
rows = []
for name in times["after"]:
    if name not in times["before"]:
        continue
    b, f = statistics.median(times["before"][name]), statistics.median(times["after"][name])
    rows.append({"name": name, "before_s": b, "after_s": f, "change_percent": 100 * (f / b - 1),
                 "before_runs": times["before"][name], "after_runs": times["after"][name]})
json.dump({"runs": a.runs, "rows": rows,
           "only_before": sorted(set(times["before"]) - set(times["after"])),
           "only_after": sorted(set(times["after"]) - set(times["before"]))},
          open(os.path.join(a.out, "compare.json"), "w"), indent=1)
print(f"{'row':70s} {'before':>11s} {'after':>11s} {'change':>8s}")
for r in rows:
    print(f"{r['name']:70s} {r['before_s']:11.4g} {r['after_s']:11.4g} {r['change_percent']:+7.2f}%")

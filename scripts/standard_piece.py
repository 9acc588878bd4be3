#!/usr/bin/env python3
"""Keeps the finished runs of a standard-tier sweep that runs in pieces (issue 25).

    scripts/standard_piece.py SWEEP_DIR HYDROBENCH [--out docs/standard-tier] [--built-at COMMIT]

Copies every finished run's results.json (completed or failed) of SWEEP_DIR into
OUT/runs/<run dir>/results.json, and writes OUT/README.md: per run its CPU seconds against the cost
model's prediction (`HYDROBENCH sweep --dry-run` with the sweep's own plan, from the committed
calibration, which holds no standard-tier run, so every prediction is held out), and the totals.
The sweep itself goes on with `hydrobench sweep ... --resume --out SWEEP_DIR`.
"""
import json
import os
import shutil
import statistics
import subprocess
import sys


def sweep_time_line(sweep, meta):
    # the sweep's wall time over all its pieces (sweep.json) and the CPU seconds of every run, finished
    # or checkpointed (the merged results.json), against issue 25's 12 hours of the two cores
    wall = meta.get("wall_seconds", 0.0)
    cpu = 0.0
    merged = os.path.join(sweep, "results.json")
    if os.path.exists(merged):
        cpu = json.load(open(merged)).get("cpu_seconds", 0.0)
    return (f"Time so far, all pieces: {wall / 3600:.2f} h of wall ({wall:.0f} s) of the 12 h, "
            f"{cpu:.0f} CPU s in the runs (finished and checkpointed).")


def main():
    args = sys.argv[1:]
    out, built_at = "docs/standard-tier", ""
    for flag in ("--out", "--built-at"):
        if flag in args:
            i = args.index(flag)
            if flag == "--out":
                out = args[i + 1]
            else:
                built_at = args[i + 1]
            del args[i : i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    sweep, exe = args
    plan = json.load(open(os.path.join(sweep, "plan.json")))
    meta = json.load(open(os.path.join(sweep, "sweep.json")))
    scenes = ",".join(s["name"] for s in plan["scenes"])
    dry = subprocess.run([exe, "sweep", "--tier", plan["tier"], "--scenes", scenes, "--dry-run"],
                         capture_output=True, text=True, check=True).stdout
    predicted = {}
    for line in dry.splitlines():
        f = line.split()
        if len(f) >= 5 and f[1] == "cost" and "predicted" in f:
            predicted[f[0]] = float(f[f.index("predicted") + 1])
    rows, commits = [], set()
    for r in plan["runs"]:
        src = os.path.join(sweep, r["dir"], "results.json")
        if not os.path.isfile(src):
            continue
        R = json.load(open(src))
        if R.get("status") not in ("completed", "failed"):
            continue
        dst = os.path.join(out, "runs", r["dir"], "results.json")
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copyfile(src, dst)
        commits.add(R.get("build", {}).get("git_commit", "?"))
        rows.append((r["dir"], R["status"], R.get("cpu_seconds", 0.0), predicted.get(r["dir"]), R.get("steps", 0)))
    lines = [
        "# The standard tier, measured in pieces (issue 25)",
        "",
        f"Sweep `{sweep}` (`hydrobench sweep --tier standard --scenes {scenes} --resume`), started "
        f"{meta.get('started', '?')}, {meta.get('sessions', 1)} session(s), {meta.get('jobs', 1)} job(s); "
        f"hydrobench commit(s) {', '.join(sorted(commits))}"
        + (f" (the binary was built at {built_at}; results.json then recorded the commit the build was configured at)"
           if built_at else "")
        + f". {len(rows)} of {len(plan['runs'])} planned runs "
        "finished; their results.json files are in `runs/`. Predicted: the cost model "
        "(harness/cost_model.hpp) from the committed quick-tier calibration, which holds no standard-tier run.",
        "",
        sweep_time_line(sweep, meta),
        "",
        "| run | status | CPU s | predicted CPU s | error | steps |",
        "|---|---|---|---|---|---|",
    ]
    errs, tot_m, tot_p = [], 0.0, 0.0
    for d, st, cpu, p, steps in rows:
        e = "" if p is None or cpu <= 0 else f"{(p - cpu) / cpu:+.0%}"
        if p is not None and cpu >= 2:
            errs.append(abs(p - cpu) / cpu)
            tot_m += cpu
            tot_p += p
        lines.append(f"| {d} | {st} | {cpu:.1f} | {'—' if p is None else f'{p:.1f}'} | {e} | {steps} |")
    if errs:
        lines += ["", f"Runs of 2 CPU s or more: {len(errs)}; median |error| {statistics.median(errs):.0%}; "
                  f"total {tot_p:.0f} predicted against {tot_m:.0f} measured CPU s ({(tot_p - tot_m) / tot_m:+.0%})."]
    os.makedirs(out, exist_ok=True)
    if os.path.exists(os.path.join(out, "report.md")):
        lines += ["", "The report's thesis table and accuracy-against-cost figure as far as the sweep ran: "
                  "`report.md` and `figures/` (remade with `hydrobench report` on a copy of the sweep's directory)."]
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{len(rows)} finished runs -> {out}")


if __name__ == "__main__":
    main()

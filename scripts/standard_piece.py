#!/usr/bin/env python3
"""Keeps the finished runs of a standard-tier sweep that runs in pieces (issue 25).

    scripts/standard_piece.py SWEEP_DIR HYDROBENCH [--out docs/standard-tier] [--built-at COMMIT]

Copies every finished run's results.json (completed or failed) of SWEEP_DIR into
OUT/runs/<run dir>/results.json, and writes OUT/README.md: per run its CPU seconds against the cost
model's prediction (`HYDROBENCH sweep --dry-run --out SWEEP_DIR` with the sweep's own plan, from the
committed calibration, which holds no standard-tier run, alone and at the speed of the sweep's other
finished runs, so every prediction is held out), and the totals.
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
    line = (f"Time so far, all pieces: {wall / 3600:.2f} h of wall ({wall:.0f} s) of the 12 h, "
            f"{cpu:.0f} CPU s in the runs (finished and checkpointed).")
    if wall >= 12 * 3600 - 60:
        line += (" The 12 hours are used, so the sweep stops here; the same `--resume` command would go on "
                 "with the runs not finished, from their checkpoints.")
    return line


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
    # the dry run with --out the sweep itself: each finished run measured, and held out (its own
    # scene, configuration and N left out) both from the calibration alone and at the speed the
    # sweep's other finished runs found against it (harness/cost_model.hpp speed_factor)
    dry = subprocess.run([exe, "sweep", "--tier", plan["tier"], "--scenes", scenes, "--dry-run", "--out", sweep],
                         capture_output=True, text=True, check=True).stdout
    predicted, corrected = {}, {}
    for line in dry.splitlines():
        f = line.split()
        if len(f) >= 5 and f[1] == "cost" and "calibration" in f and "speed" in f:
            predicted[f[0]] = float(f[f.index("calibration") + 1])
            corrected[f[0]] = (float(f[f.index("speed") + 1]), float(f[f.index("speed") + 3]))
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
        rows.append((r["dir"], R["status"], R.get("cpu_seconds", 0.0), predicted.get(r["dir"]), corrected.get(r["dir"]),
                     R.get("steps", 0)))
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
        "(harness/cost_model.hpp) from the committed quick-tier calibration, which holds no standard-tier run, "
        "alone and at the speed of the sweep's other finished runs (below).",
        "",
        sweep_time_line(sweep, meta),
        "",
        "Predicted, held out (the run's own scene, configuration and N left out): from the calibration alone, "
        "and times the speed of this machine against the calibration's, the median of measured over predicted "
        "CPU s of the sweep's other finished runs (`hydrobench sweep --dry-run --out SWEEP_DIR`; "
        "harness/cost_model.hpp `speed_factor`).",
        "",
        "| run | status | CPU s | predicted, calibration | error | speed | predicted x speed | error | steps |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    stats = {"calibration": ([], 0.0, 0.0), "x speed": ([], 0.0, 0.0)}

    def err(p, cpu, key):
        if p is None or cpu <= 0:
            return ""
        if cpu >= 2:
            e, m, q = stats[key]
            e.append(abs(p - cpu) / cpu)
            stats[key] = (e, m + cpu, q + p)
        return f"{(p - cpu) / cpu:+.0%}"

    for d, st, cpu, p, c, steps in rows:
        e0 = err(p, cpu, "calibration")
        e1 = err(c[1] if c else None, cpu, "x speed")
        lines.append(f"| {d} | {st} | {cpu:.1f} | {'—' if p is None else f'{p:.1f}'} | {e0} | "
                     f"{f'{c[0]:.3g}' if c else ''} | {f'{c[1]:.1f}' if c else '—'} | {e1} | {steps} |")
    for key, (e, m, q) in stats.items():
        if e:
            lines += ["", f"Held out, {key}: {len(e)} runs of 2 CPU s or more; median |error| "
                      f"{statistics.median(e):.0%}; total {q:.0f} predicted against {m:.0f} measured CPU s "
                      f"({(q - m) / m:+.0%})."]
    os.makedirs(out, exist_ok=True)
    if os.path.exists(os.path.join(out, "report.md")):
        lines += ["", "The report's thesis table and accuracy-against-cost figure as far as the sweep ran: "
                  "`report.md` and `figures/` (remade with `hydrobench report` on a copy of the sweep's directory)."]
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{len(rows)} finished runs -> {out}")


if __name__ == "__main__":
    main()

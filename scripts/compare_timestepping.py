#!/usr/bin/env python3
"""The CI subset with individual against global time steps (issue 22), as docs/individual_steps.md's table.

    hydrobench sweep --tier quick --suite ci --solvers "sph,mfm,mfv,voronoi" --jobs 2 --out G
    hydrobench sweep --tier quick --suite ci --solvers "sph[timestep=individual],..." --jobs 2 --out I
    scripts/compare_timestepping.py G I [--threshold 0.03]

Prints one markdown row per (scene, N, solver): both runs' status and every metric of the last output
that moved by more than the threshold (relative), global -> individual. Conservation errors and
position errors are left out (the families' docs bound those).
"""
import glob
import json
import os
import sys

SKIP = ("energy_rel_err", "mass_rel_err", "momentum_err", "position_err")  # substrings of names left out


def runs(sweep):
    out = {}
    for f in glob.glob(os.path.join(sweep, "**", "results.json"), recursive=True):
        r = json.load(open(f))
        if "scene" not in r or "solver" not in r:
            continue
        out[(r["scene"], r["n"], r["solver"])] = r
    return out


def last_metrics(r):
    return r["outputs"][-1]["metrics"] if r.get("outputs") else {}


def describe_failure(r):
    f = r.get("failure") or {}
    return f.get("message") or r.get("error") or r.get("status")


def main():
    args = sys.argv[1:]
    threshold = 0.03
    if "--threshold" in args:
        i = args.index("--threshold")
        threshold = float(args[i + 1])
        del args[i : i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    g, i = runs(args[0]), runs(args[1])
    print("| scene | N | solver | status g / i | metrics moved by more than %g%% (global → individual) |" % (100 * threshold))
    print("|---|---|---|---|---|")
    for key in sorted(g):
        rg, ri = g[key], i.get(key)
        if ri is None:
            continue
        scene, n, solver = key
        status = "%s / %s" % (rg["status"], ri["status"])
        if ri["status"] != "completed" or rg["status"] != "completed":
            moved = describe_failure(ri if ri["status"] != "completed" else rg)
        else:
            mg, mi = last_metrics(rg), last_metrics(ri)
            parts = []
            for m in sorted(mg):
                if any(k in m for k in SKIP) or m not in mi:
                    continue
                a, b = mg[m], mi[m]
                if not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
                    continue
                if abs(b - a) > threshold * max(abs(a), 1e-300):
                    parts.append("%s %.4g → %.4g" % (m, a, b))
            moved = "; ".join(parts) if parts else "—"
        print("| %s | %d | %s | %s | %s |" % (scene, n, solver, status, moved))


if __name__ == "__main__":
    main()

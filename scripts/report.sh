#!/bin/sh
# make report [TIER=quick|standard|thesis]: every scene of the tier through every solver
# configuration of problems/suites/suites.json (`hydrobench sweep`, into reports/<tier>-<UTC stamp>/,
# reports/latest pointing at it), then the report from it (`hydrobench report`: report.md,
# index.html, figures/). Runs that fail are findings recorded in the report, not errors here.
# Budget: the quick tier within 20 minutes on 2 cores (issue 25; measured 17:34 wall, 675 runs, 2026-12-24 morning;
# 25:03, 693 runs, that evening in a VM window where the runs with unchanged results took 1.38x the CPU seconds).
set -eu
BUILD=${1:-build}
TIER=${2:-quick}
JOBS=${3:-$(nproc 2>/dev/null || echo 2)}
HB="$BUILD/hydrobench"
"$HB" sweep --tier "$TIER" --jobs "$JOBS"
"$HB" report reports/latest
echo "report: reports/latest/report.md and reports/latest/index.html"

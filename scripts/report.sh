#!/bin/sh
# make report: runs the tier's scenes through every available solver into reports/<tier>-<stamp>/
# and points reports/latest at it. (The sweep/report commands of the report issue replace the loop.)
set -eu
BUILD=${1:-build}
TIER=${2:-quick}
HB="$BUILD/hydrobench"
stamp=$(date -u +%Y%m%d-%H%M%S)
out="reports/$TIER-$stamp"
mkdir -p "$out"
status=0
for scene in sod sod_toro1 sod_arepo sound_wave sound_wave_2d gresho gresho_g53 gresho_boost sedov_2d sedov \
             kelvin_helmholtz yee_vortex noh_2d einfeldt_123 toro3 leblanc cold_flow; do
  for solver in cartesian exact; do
    d="$out/$scene/$solver"
    mkdir -p "$d"
    if ! "$HB" run "$scene" --solver "$solver" --tier "$TIER" --out "$d" --quiet > "$d/log.txt" 2>&1; then
      echo "  $scene/$solver: $(tail -1 "$d/log.txt")"
    fi
  done
done
ln -sfn "$(basename "$out")" reports/latest
echo "report: reports/latest -> $out"
exit $status

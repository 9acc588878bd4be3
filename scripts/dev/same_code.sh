#!/bin/sh
# Proves a pure move: compiles one translation unit as it is now and as it was at REV (the whole
# source tree of REV, so the headers it includes are REV's too), with the flags of the build in
# BUILD (compile_commands.json), and compares their machine code (objdump -d, addresses
# stripped). Identical code means identical results and speed.
#   scripts/dev/same_code.sh solvers/sph/sph_solver.cpp HEAD [build]
set -eu
src=$1
rev=$2
build=${3:-build}
root=$(git rev-parse --show-toplevel)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmd=$(python3 -c "
import json
cc=json.load(open('$build/compile_commands.json'))
print([x for x in cc if x['file'].endswith('/$src')][0]['command'])")
mkdir "$tmp/src"
git -C "$root" archive "$rev" | tar -x -C "$tmp/src"
old=$(echo "$cmd" | sed "s| -I$root | -I$tmp/src |; s| -o [^ ]*| -o $tmp/old.o|; s| -c [^ ]*| -c $tmp/src/$src|")
new=$(echo "$cmd" | sed "s| -o [^ ]*| -o $tmp/new.o|")
(cd "$build" && eval "$old" && eval "$new")
objdump -d --no-show-raw-insn "$tmp/old.o" | tail -n +3 | sed 's/^ *[0-9a-f]*://' > "$tmp/old.dis"
objdump -d --no-show-raw-insn "$tmp/new.o" | tail -n +3 | sed 's/^ *[0-9a-f]*://' > "$tmp/new.dis"
if cmp -s "$tmp/old.dis" "$tmp/new.dis"; then
  echo "$src: machine code identical to $rev ($(wc -l < "$tmp/new.dis") lines of disassembly)"
else
  echo "$src: machine code differs from $rev ($(diff "$tmp/old.dis" "$tmp/new.dis" | grep -c '^[<>]') lines):"
  diff "$tmp/old.dis" "$tmp/new.dis" | head -20
  exit 1
fi

#!/bin/sh
# Proves a pure move: compiles one translation unit as it is now and as it was at REV, with the
# flags of the build in BUILD (compile_commands.json), and compares their machine code
# (objdump -d, addresses stripped). Identical code means identical results and speed.
#   scripts/dev/same_code.sh solvers/sph/sph_solver.cpp HEAD [build]
# REV may also be a file: the old text of the unit itself.
set -eu
src=$1
rev=$2
build=${3:-build}
root=$(git rev-parse --show-toplevel)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmd=$(python3 -c "
import json,sys
cc=json.load(open('$build/compile_commands.json'))
print([x for x in cc if x['file'].endswith('/$src')][0]['command'])")
if [ -f "$rev" ]; then cp "$rev" "$tmp/old.cpp"; else git -C "$root" show "$rev:$src" > "$tmp/old.cpp"; fi
# the old unit sits beside the new one (as .cc: no build glob takes it), so that its includes resolve alike
cp "$tmp/old.cpp" "$root/$src.old.cc"
trap 'rm -rf "$tmp" "$root/$src.old.cc"' EXIT
old=$(echo "$cmd" | sed "s| -o [^ ]*| -o $tmp/old.o|; s| -c [^ ]*| -c $root/$src.old.cc|")
new=$(echo "$cmd" | sed "s| -o [^ ]*| -o $tmp/new.o|")
(cd "$build" && eval "$old" && eval "$new")
objdump -d --no-show-raw-insn "$tmp/old.o" | tail -n +3 | sed 's/^ *[0-9a-f]*://' > "$tmp/old.dis"
objdump -d --no-show-raw-insn "$tmp/new.o" | tail -n +3 | sed 's/^ *[0-9a-f]*://' > "$tmp/new.dis"
if cmp -s "$tmp/old.dis" "$tmp/new.dis"; then
  echo "$src: machine code identical to $rev ($(wc -l < "$tmp/new.dis") lines of disassembly)"
else
  echo "$src: machine code differs from $rev:"
  diff "$tmp/old.dis" "$tmp/new.dis" | head -20
  exit 1
fi

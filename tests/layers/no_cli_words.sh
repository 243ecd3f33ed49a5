#!/usr/bin/env bash
# No command line below cli: no string literal in the library names an option ("--max-memory",
# "use --fixnan"). The library says what would help as an error's Remedy; cli/ names the option.
# The one exception is the asset graph, whose job is to write tool command lines
# (lib/scene/src/asset_graph.cpp, asset_rules.cpp for libraries, asset_schedule.cpp for sbatch
# and the budget the graph regenerates with). Comments may name options.
set -u
root=$1
# Literals of FILE...: the text between quotes on each line once // comments are gone.
scan() {
  sed -E 's://.*$::' "$@" 2>/dev/null | grep -nE '"([^"\\]|\\.)*(^|[ (])--?[a-z][a-z0-9-]*([^"\\]|\\.)*"' || true
}
# The scan finds what it is meant to (a check that can fail).
probe=$(mktemp) && trap 'rm -f "$probe"' EXIT
printf 'throw Error("cap of 2 MiB (--max-memory)");  // --fine\n' >"$probe"
[ -n "$(scan "$probe")" ] || { echo "the scan misses an option in a literal"; echo "0 passed, 1 failed"; exit 1; }
printf 'x = "a-b c--d"; // see --fixnan\n' >"$probe"
[ -z "$(scan "$probe")" ] || { echo "the scan flags a literal without an option"; echo "0 passed, 1 failed"; exit 1; }
bad=0
while IFS= read -r f; do
  case "$f" in */lib/scene/src/asset_graph.cpp|*/lib/scene/src/asset_rules.cpp|*/lib/scene/src/asset_schedule.cpp) continue ;; esac
  hits=$(scan "$f")
  [ -n "$hits" ] && { echo "$f:"; echo "$hits"; bad=$((bad + 1)); }
done < <(find "$root/lib" -name '*.cpp' -o -name '*.h' | sort)
if [ "$bad" -gt 0 ]; then echo "option words in $bad library file(s)"; echo "2 passed, 1 failed"; exit 1; fi
echo "3 passed, 0 failed"

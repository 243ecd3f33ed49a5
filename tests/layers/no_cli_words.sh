#!/usr/bin/env bash
# Library messages name files and reasons, not command-line options: no string literal in lib/
# holds an option word ("--name"). asset_graph.cpp is the exception: it writes tool command
# lines into build files.
set -u
root=$1
hits=$(grep -rnE '"([^"\\]|\\.)*--[a-z]' "$root/lib" --include=*.cpp --include=*.h |
  grep -v '/lib/scene/src/asset_graph.cpp:' | grep -vE '^[^:]+:[0-9]+:[[:space:]]*//')
if [ -n "$hits" ]; then
  echo "option words in library strings:"; echo "$hits"; echo "0 passed, 1 failed"; exit 1
fi
echo "1 passed, 0 failed"

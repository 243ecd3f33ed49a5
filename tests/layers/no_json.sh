#!/usr/bin/env bash
# JSON enters at the scene layer (parvo/json.h): the layers below include no JSON library.
# The one exception is the summed-area table file format, whose description is a JSON string
# attribute read and written inside sat_io.cpp alone.
set -u
root=$1
hits=$(grep -rlE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"](nlohmann/|parvo/json.h|parvo/report.h)' \
  "$root"/lib/{core,io,pyramid,sat,normal,solid,texfile,sample,render} "$root"/lib/oiio |
  grep -v '/lib/sat/src/sat_io.cpp$')
if [ -n "$hits" ]; then
  echo "JSON below the scene layer in:"; echo "$hits"; echo "0 passed, 1 failed"; exit 1
fi
echo "1 passed, 0 failed"

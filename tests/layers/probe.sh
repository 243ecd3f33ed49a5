#!/usr/bin/env bash
# Builds each layer's probes (tests/layers/layers.cmake): LAYER_ok must compile, LAYER_backedge
# (a header from a layer above) must fail because that header is not on the layer's path.
# Usage: probe.sh BUILD_DIR LAYER:HEADER...
set -u
build=$1; shift
pass=0 failed=0
for entry in "$@"; do
  layer=${entry%%:*} header=${entry#*:}
  if out=$(cmake --build "$build" --target "layer_probe_${layer}_ok" 2>&1); then
    pass=$((pass + 1))
  else
    failed=$((failed + 1)); echo "FAIL: $layer's own headers do not compile alone:"; echo "$out" | tail -20
  fi
  if out=$(cmake --build "$build" --target "layer_probe_${layer}_backedge" 2>&1); then
    failed=$((failed + 1)); echo "FAIL: $layer compiled #include <$header>, a header of a layer above it"
  elif grep -q "$header: No such file or directory" <<<"$out"; then
    pass=$((pass + 1))
  else
    failed=$((failed + 1)); echo "FAIL: $layer's back-edge probe failed for another reason:"; echo "$out" | tail -20
  fi
done
echo "$pass passed, $failed failed"
[ "$failed" -eq 0 ]

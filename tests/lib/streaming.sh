# Sourced by tests/cli/streaming_*.sh: the streamed-vs-in-memory checks (issue 19).
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$1" "$2"; }

# both_ways NAME CMD...: CMD --streaming on and off (-o NAME.MODE.EXT, --report NAME.MODE.json;
# EXT is $EXT, exr by default) write the same bytes, and the reports say which path ran and
# what it predicted.
both_ways() {
  local name=$1 mode ext=${EXT:-exr}
  shift
  for mode in on off; do
    expect_status 0 "$@" --streaming "$mode" -o "$name.$mode.$ext" --report "$name.$mode.json"
  done
  cmp -s "$name.on.$ext" "$name.off.$ext" && ok || fail "$* (.$ext): streamed and in-memory files differ"
  [ "$(json "$name.on.json" 'd["streamed"]')" = True ] && ok || fail "$name: --streaming on did not stream"
  [ "$(json "$name.off.json" 'd["streamed"]')" = False ] && ok || fail "$name: --streaming off streamed"
  [ "$(json "$name.on.json" 'd["working_set_bytes"] > 0')" = True ] && ok || fail "$name: no working set"
}

# capped TOOL INPUT FITS BELOW: under --max-memory FITS (below the in-memory set) auto streams
# and writes the in-memory bytes; under BELOW (below the streaming set) it refuses, naming
# that set ("streaming needs N MiB", the tool's or its reader's own check), and writes nothing.
capped() {
  local tool=$1 in=$2 fits=$3 below=$4
  expect_status 0 "$tool" -q "$in" -o "$in.off.exr" --streaming off
  expect_status 0 "$tool" -q "$in" -o "$in.auto.exr" --max-memory "$fits" --report "$in.json"
  cmp -s "$in.auto.exr" "$in.off.exr" && ok || fail "$tool auto under --max-memory $fits: different bytes"
  [ "$(json "$in.json" 'd["streamed"]')" = True ] && ok || fail "$tool --max-memory $fits should stream"
  expect_status 1 "$tool" -q "$in" -o "$in.small.exr" --max-memory "$below"
  expect_stderr "$in: streaming needs [0-9]+ MiB, over the memory cap of ${below%M} MiB"
  expect_no_file "$in.small.exr"
}

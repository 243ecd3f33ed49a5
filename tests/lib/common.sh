# Sourced by tests/cli/*.sh and tests/corpus/*.sh: a scratch folder, assertions, helpers.
set -u
: "${PARVO_BIN:?PARVO_BIN must point at the staged bin/}"
T=${PARVO_TEST_TMP:-$(mktemp -d)}
rm -rf "$T" && mkdir -p "$T"
export PATH="$PARVO_BIN:$PATH"
fails=0
checks=0

ok() { checks=$((checks + 1)); }
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); checks=$((checks + 1)); }

# expect_status N CMD... : runs CMD, checks its exit status, keeps stderr in $T/stderr.
expect_status() {
  local want=$1; shift
  "$@" >"$T/stdout" 2>"$T/stderr"
  local got=$?
  if [ "$got" = "$want" ]; then ok; else fail "exit $got (want $want): $* :: $(head -c 400 "$T/stderr")"; fi
}

# expect_stderr REGEX: the last command's stderr matches.
expect_stderr() {
  if grep -Eq -- "$1" "$T/stderr"; then ok; else fail "stderr lacks /$1/: $(head -c 400 "$T/stderr")"; fi
}

expect_no_file() { if [ -e "$1" ]; then fail "$1 exists"; else ok; fi; }
expect_file() { if [ -s "$1" ]; then ok; else fail "$1 missing or empty"; fi; }

# mip_sizes FILE: "WxH WxH ..." of every MIP level as OIIO reads them.
mip_sizes() {
  local line
  line=$(oiiotool --info -v "$1" 2>/dev/null | grep "MIP-map levels:" | sed 's/.*MIP-map levels: *//')
  if [ -n "$line" ]; then echo "$line"; else oiiotool --info "$1" | sed -E 's/^[^:]*: *([0-9]+) x +([0-9]+).*/\1x\2/'; fi
}

# nonfinite_count FILE: NaN + Inf values over every MIP level (oiiotool --stats -a).
nonfinite_count() {
  oiiotool -a --stats "$1" 2>/dev/null | awk '/NanCount|InfCount/ {for (i = 3; i <= NF; i++) s += $i} END {print s + 0}'
}

# min_value FILE: the smallest value over all levels and channels.
min_value() {
  oiiotool -a --stats "$1" 2>/dev/null | awk '/Stats Min:/ {for (i = 3; i < NF; i++) if (m == "" || $i + 0 < m) m = $i + 0} END {print m}'
}

finish() {
  echo "$(basename "$0" .sh): $checks checks, $fails failed"
  [ "$fails" = 0 ]
  exit $?
}

require_corpus() {
  if [ ! -d "${PARVO_CORPUS:-}/openexr-images" ]; then
    echo "SKIPPED: corpus not found at '${PARVO_CORPUS:-}' (set PARVO_CORPUS or place it at ../shared/corpus)"
    exit 77
  fi
  C=$PARVO_CORPUS/openexr-images
}

#!/usr/bin/env bash
# Every file of the OpenEXR project's Damaged corpus (fuzzer-found broken EXR files), fed to every
# image-reading tool: each run must end within 10 s (×PARVO_TIME_SCALE under the sanitizers)
# with exit status 1, exactly one stderr line "TOOL: error: FILE: reason", and no output file
# (nor temporary) left behind.
# The library itself is checked first, all files in one process of the test helper
# parvo-read-check, through read_image and then through RowReader. Prints how many files got which kind of reason.
set -uo pipefail
damaged=${PARVO_CORPUS:-}/openexr-images/Damaged
if [ -z "${PARVO_CORPUS:-}" ] || [ ! -d "$damaged" ]; then
  echo "skipped: the Damaged corpus ($damaged) is absent"
  exit 77
fi
tmp=${PARVO_TEST_TMP:-$(mktemp -d)}
rm -rf "$tmp" && mkdir -p "$tmp"

tools=()
for t in mkmip mksat mknormal texrender; do  # built and staged by the project: always there
  [ -x "${PARVO_BIN:-}/$t" ] || { echo "FAIL: ${PARVO_BIN:-}/$t is missing"; exit 1; }
  tools+=("$PARVO_BIN/$t")
done
helper=${PARVO_TEST_BIN:-}/parvo-read-check
[ -x "$helper" ] || { echo "FAIL: test helper $helper is missing"; exit 1; }

# check TOOL FILE: one run, one verdict line in $tmp/verdicts/TOOL.
check() {
  local tool=$1 file=$2 name out err rc start end line
  name=$(basename "$tool")
  out=$tmp/out/$name.$$.$(basename "$file").exr
  err=$tmp/err/$name.$$.$(basename "$file")
  start=$(date +%s%N)
  timeout -s KILL $((10 * ${PARVO_TIME_SCALE:-1})) "$tool" "$file" -o "$out" >/dev/null 2>"$err"
  rc=$?
  end=$(date +%s%N)
  local ms=$(( (end - start) / 1000000 ))
  local verdict=ok
  if [ $rc -eq 137 ]; then verdict="hang (killed after $((10 * ${PARVO_TIME_SCALE:-1})) s)"
  elif [ $rc -ne 1 ]; then verdict="exit status $rc"
  elif [ "$(wc -l <"$err")" -ne 1 ]; then verdict="$(wc -l <"$err") stderr lines"
  else
    line=$(cat "$err")
    case $line in
      "$name: error: $file: "?*) ;;
      *) verdict="bad message: $line" ;;
    esac
  fi
  if [ -e "$out" ] || compgen -G "$tmp/out/.$(basename "$out").parvo-tmp-*" >/dev/null; then
    verdict="output left behind"
  fi
  # The reason's first words, for the summary (numbers and quoted names dropped).
  local reason
  reason=$(sed -e "s|^$name: error: $file: ||" -e 's/[0-9]\+/N/g' -e "s/'[^']*'/'X'/g" "$err" | head -1 | cut -c1-70)
  printf '%s\t%s\t%s\t%s\n' "$verdict" "$ms" "$(basename "$file")" "$reason" >>"$tmp/verdicts/$name.$$"
  rm -f "$err"
}
export -f check
export tmp
mkdir -p "$tmp/out" "$tmp/err" "$tmp/verdicts"

status=0
# Library level: read_image on every file, one process, one verdict line per file.
mapfile -d '' files < <(find "$damaged" -maxdepth 1 -type f -print0 | sort -z)
timeout -s KILL $((300 * ${PARVO_TIME_SCALE:-1})) "$helper" --each "${files[@]}" >"$tmp/library.txt" 2>"$tmp/library.err" || {
  echo "FAIL: parvo-read-check --each crashed or hung (exit $?): $(head -5 "$tmp/library.err")"; exit 1; }
[ "$(wc -l <"$tmp/library.txt")" -eq "${#files[@]}" ] || { echo "FAIL: library verdicts missing"; status=1; }
[ ! -s "$tmp/library.err" ] || { echo "FAIL: the library printed to stderr: $(head -3 "$tmp/library.err")"; status=1; }
for f in "${files[@]}"; do
  # A file whose chunks all decode must hold NaNs (every tool refuses those by default).
  if grep -qxF -e "ok $f nonfinite=0" "$tmp/library.txt"; then echo "  FAIL library: $f read as a clean image"; status=1
  elif grep -q -F -e "ok $f nonfinite=" "$tmp/library.txt"; then echo "  note: $f decodes, into non-finite values"
  else grep -q -F -e "$f: " "$tmp/library.txt" || { echo "  FAIL library: no error naming $f"; status=1; }; fi
done
echo "library (read_image): $(grep -vc '^ok ' "$tmp/library.txt") of ${#files[@]} files refused with an error naming them"
[ "$(grep -c '^ok ' "$tmp/library.txt")" -le 1 ] || { echo "FAIL: more than one Damaged file decodes"; status=1; }
sed -e "s|^$damaged/[^:]*: ||" -e 's/[0-9]\+/N/g' -e "s/'[^']*'/'X'/g" "$tmp/library.txt" | cut -c1-70 |
  sort | uniq -c | sort -rn | sed 's/^/    /'

# The same through RowReader (parvo/stream.h), rows a few at a time: the same verdicts (an error
# naming the file, or the one file that decodes into NaNs), never a crash or a hang.
timeout -s KILL $((300 * ${PARVO_TIME_SCALE:-1})) "$helper" --stream --each "${files[@]}" >"$tmp/stream.txt" 2>"$tmp/stream.err" || {
  echo "FAIL: parvo-read-check --stream --each crashed or hung (exit $?): $(head -5 "$tmp/stream.err")"; exit 1; }
for f in "${files[@]}"; do
  if grep -q -F -e "ok $f nonfinite=" "$tmp/stream.txt"; then
    grep -q -F -e "ok $f nonfinite=" "$tmp/library.txt" || { echo "  FAIL stream: $f decodes, read_image refuses it"; status=1; }
    grep -qxF -e "ok $f nonfinite=0" "$tmp/stream.txt" && { echo "  FAIL stream: $f read as a clean image"; status=1; }
  else grep -q -F -e "$f: " "$tmp/stream.txt" || { echo "  FAIL stream: no error naming $f"; status=1; }; fi
done
[ "$(wc -l <"$tmp/stream.txt")" -eq "${#files[@]}" ] || { echo "FAIL: RowReader verdicts missing"; status=1; }
echo "library (RowReader): $(grep -vc '^ok ' "$tmp/stream.txt") of ${#files[@]} files refused with an error naming them"

jobs=2  # the suite runs beside other tests on small machines
table=$(dirname "$tmp")/reliability/damaged_corpus.tsv
mkdir -p "$(dirname "$table")" && : >"$table"
for tool in "${tools[@]}"; do
  name=$(basename "$tool")
  find "$damaged" -maxdepth 1 -type f -print0 | xargs -0 -P "$jobs" -I{} bash -c 'check "$1" "$2"' _ "$tool" {}
  cat "$tmp/verdicts/$name".* >"$tmp/$name.tsv"
  total=$(wc -l <"$tmp/$name.tsv")
  bad=$(awk -F'\t' '$1 != "ok"' "$tmp/$name.tsv" | wc -l)
  slowest=$(sort -t$'\t' -k2 -n -r "$tmp/$name.tsv" | head -1 | cut -f2)
  echo "$name: $((total - bad)) of $total files refused cleanly (slowest ${slowest} ms)"
  cut -f4 "$tmp/$name.tsv" | sort | uniq -c | sort -rn | sed 's/^/    /'
  cut -f4 "$tmp/$name.tsv" | sort | uniq -c | sort -rn |
    awk -v t="$name" -v ok=$((total - bad)) -v n="$total" -v ms="$slowest" \
      '{c = $1; sub(/^ *[0-9]+ /, ""); printf "%s\tDamaged/ (%s of %s clean, slowest %s ms)\tok\t%s x %s\n", t, ok, n, ms, c, $0}' >>"$table"
  if [ "$bad" -gt 0 ]; then
    awk -F'\t' '$1 != "ok" {print "  FAIL " $3 ": " $1}' "$tmp/$name.tsv"
    status=1
  fi
  [ "$total" -ge 186 ] || { echo "FAIL: only $total files checked"; status=1; }
done
exit $status

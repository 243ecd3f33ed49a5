#!/usr/bin/env bash
# Every file of the OpenEXR project's Damaged corpus (fuzzer-found broken EXR files), fed to every
# image-reading tool that exists and to the test helper parvo-read-check: each run must end within
# 10 s with exit status 1, exactly one stderr line "TOOL: error: FILE: reason", and no output file
# (nor temporary) left behind. Prints how many files got which kind of reason.
set -uo pipefail
damaged=${PARVO_CORPUS:-}/openexr-images/Damaged
if [ -z "${PARVO_CORPUS:-}" ] || [ ! -d "$damaged" ]; then
  echo "skipped: the Damaged corpus ($damaged) is absent"
  exit 77
fi
tmp=${PARVO_TEST_TMP:-$(mktemp -d)}
rm -rf "$tmp" && mkdir -p "$tmp"

tools=()
for t in mkmip mksat mknormal texrender; do
  [ -x "${PARVO_BIN:-}/$t" ] && tools+=("$PARVO_BIN/$t")
done
helper=${PARVO_TEST_BIN:-}/parvo-read-check
[ -x "$helper" ] || { echo "FAIL: test helper $helper is missing"; exit 1; }
tools+=("$helper")

# check TOOL FILE: one run, one verdict line in $tmp/verdicts/TOOL.
check() {
  local tool=$1 file=$2 name out err rc start end line
  name=$(basename "$tool")
  out=$tmp/out/$name.$$.$(basename "$file").exr
  err=$tmp/err/$name.$$.$(basename "$file")
  start=$(date +%s%N)
  timeout -s KILL 10 "$tool" "$file" -o "$out" >/dev/null 2>"$err"
  rc=$?
  end=$(date +%s%N)
  local ms=$(( (end - start) / 1000000 ))
  local verdict=ok
  if [ $rc -eq 137 ]; then verdict="hang (killed after 10 s)"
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

jobs=$(nproc)
status=0
for tool in "${tools[@]}"; do
  name=$(basename "$tool")
  find "$damaged" -maxdepth 1 -type f -print0 | xargs -0 -P "$jobs" -I{} bash -c 'check "$1" "$2"' _ "$tool" {}
  cat "$tmp/verdicts/$name".* >"$tmp/$name.tsv"
  total=$(wc -l <"$tmp/$name.tsv")
  bad=$(awk -F'\t' '$1 != "ok"' "$tmp/$name.tsv" | wc -l)
  slowest=$(sort -t$'\t' -k2 -n -r "$tmp/$name.tsv" | head -1 | cut -f2)
  echo "$name: $((total - bad)) of $total files refused cleanly (slowest ${slowest} ms)"
  cut -f4 "$tmp/$name.tsv" | sort | uniq -c | sort -rn | sed 's/^/    /'
  if [ "$bad" -gt 0 ]; then
    awk -F'\t' '$1 != "ok" {print "  FAIL " $3 ": " $1}' "$tmp/$name.tsv"
    status=1
  fi
  [ "$total" -ge 186 ] || { echo "FAIL: only $total files checked"; status=1; }
done
exit $status

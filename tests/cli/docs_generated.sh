# The documentation stays what issue 17 made it: a README a newcomer can read (at most 200
# lines, naming the two set-up commands, one row per tool), benchmark figures generated from
# bench/results.json and never written by hand in the README, links that resolve, and man
# pages that mandoc's linter accepts. Needs only the source tree (PARVO_SOURCE_DIR, else the
# tree this script is in), python3 and mandoc; exit 77 (skipped) without them.
set -u
src=${PARVO_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
T=${PARVO_TEST_TMP:-$(mktemp -d)}
rm -rf "$T" && mkdir -p "$T"
for need in python3 mandoc; do
  command -v "$need" >/dev/null || { echo "SKIPPED: $need not found"; exit 77; }
done
fails=0 checks=0
ok() { checks=$((checks + 1)); }
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); checks=$((checks + 1)); }
readme=$src/README.md

# Generated blocks and docs/benchmarks.md match bench/results.json.
if "$src/scripts/bench-table" --check 2>"$T/check.err"; then ok; else fail "$(cat "$T/check.err")"; fi

# --check notices a changed result (in a copy of the tree, never in the source).
mkdir -p "$T/tree/scripts" "$T/tree/bench"
cp "$src/scripts/bench-table" "$T/tree/scripts/" && cp -r "$src/docs" "$readme" "$T/tree/"
python3 - "$src/bench/results.json" "$T/tree/bench/results.json" <<'PY'
import json, sys
cases = json.load(open(sys.argv[1]))
cases[0]["ratio"] *= 2  # shown in the README summary and in docs/benchmarks.md
json.dump(cases, open(sys.argv[2], "w"))
PY
"$T/tree/scripts/bench-table" --check 2>/dev/null
[ $? = 1 ] && ok || fail "bench-table --check did not fail on a changed bench/results.json"

# The README: short, the set-up commands, a row per man page.
lines=$(wc -l <"$readme")
[ "$lines" -le 200 ] && ok || fail "README.md has $lines lines (at most 200)"
for cmd in scripts/demo scripts/test; do
  grep -q "^$cmd " "$readme" && ok || fail "README.md does not show the command $cmd"
done
for page in "$src"/man/man1/*.1; do
  name=$(basename "$page" .1)
  grep -q "](man/man1/$name.1)" "$readme" && ok || fail "README.md's tool table has no row for $name"
done

# No hand-written speed, memory or error figure in the README: outside the generated blocks,
# nothing that looks like a measurement (a number with a unit of time or size, a ratio, or an
# error figure).
python3 - "$readme" >"$T/figures" <<'PY'
import re, sys
text = re.sub(r"<!-- bench-table ([a-z0-9-]+) -->\n.*?<!-- /bench-table \1 -->", "", open(sys.argv[1]).read(), flags=re.S)
unit = r"\b\d[\d.,]*\s?(?:ns|µs|ms|s|min|KiB|MiB|GiB|KB|MB|GB|M lookups|Mpixel|Gpixel|fps|%)(?=[\s/).,;:]|$)"
for n, line in enumerate(text.splitlines(), 1):
    if re.search(unit, line) or re.search(r"\d\s?×", line) or re.search(r"(?i)\b(rmse|psnr|error)\b[^.|]*\d\.\d", line) \
            or "·10" in line:
        print(f"README.md (blocks removed) line {n}: {line.strip()}")
PY
[ -s "$T/figures" ] && fail "hand-written figures in README.md:
$(cat "$T/figures")" || ok

# Relative links in the README and docs/ point at files that exist.
python3 - "$src" "$readme" "$src"/docs/*.md >"$T/links" <<'PY'
import os, re, sys
root = sys.argv[1]
for path in sys.argv[2:]:
    for target in re.findall(r"\]\(([^)\s]+)\)", open(path).read()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        file = target.split("#")[0]
        if not os.path.exists(os.path.join(os.path.dirname(path), file)):
            print(f"{os.path.relpath(path, root)}: {target}")
PY
[ -s "$T/links" ] && fail "links to missing files:
$(cat "$T/links")" || ok

# Man pages: no mandoc warning or error (style notes such as unknown cross-references are fine).
mandoc -T lint -W warning "$src"/man/man1/*.1 >"$T/lint" 2>&1
[ -s "$T/lint" ] && fail "mandoc -T lint -W warning:
$(cat "$T/lint")" || ok

echo "$(basename "$0" .sh): $checks checks, $fails failed"
[ "$fails" = 0 ]

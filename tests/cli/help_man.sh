# Every tool has --help, --version and a man page, and every long option --help lists is in
# the man page (so help and documentation never drift apart).
. "$(dirname "$0")/../lib/common.sh"
: "${PARVO_STAGE:?}"
n=0
for tool in "$PARVO_BIN"/*; do
  [ -x "$tool" ] || continue
  name=$(basename "$tool")
  n=$((n + 1))
  expect_status 0 "$tool" --version
  grep -q "$name (parvo)" "$T/stdout" && ok || fail "$name --version: $(cat "$T/stdout")"
  expect_status 0 "$tool" --help
  cp "$T/stdout" "$T/help-$name"
  page="$PARVO_STAGE/share/man/man1/$name.1"
  if [ ! -f "$page" ]; then fail "$name has no man page"; continue; fi
  MANWIDTH=200 mandoc -Tascii "$page" | col -b >"$T/man-$name"
  for opt in $(grep -oE -- '--[a-z][a-z0-9-]*' "$T/help-$name" | sort -u); do
    case "$opt" in --help|--version) continue ;; esac
    grep -q -- "$opt" "$T/man-$name" && ok || fail "$name: $opt is in --help but not in the man page"
  done
done
[ "$n" -gt 0 ] && ok || fail "no tools installed in $PARVO_BIN"
finish

#!/usr/bin/env bash
# A full disk gives a clear error, no partial destination and no temporary; an existing
# destination keeps its old content. Needs a 512 KiB tmpfs (root: mount -t tmpfs).
set -euo pipefail
H=${PARVO_TEST_BIN:?}/parvo-read-check
tmp=${PARVO_TEST_TMP:?}
rm -rf "$tmp" && mkdir -p "$tmp/disk"
cd "$tmp"
if ! mount -t tmpfs -o size=512k tmpfs disk 2>mount.err; then
  echo "skipped: cannot mount a tiny tmpfs here ($(cat mount.err)); run as root to test a full disk"
  exit 77
fi
trap 'umount "$tmp/disk" 2>/dev/null || true' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$H" --generate 16x16x3 -o disk/old.exr
cp disk/old.exr old.exr
for dest in disk/new.exr disk/old.exr disk/new.tif disk/new.png; do
  rc=0
  "$H" --generate 512x512x4 --type uint16 --compression none -o $dest 2>err.txt || rc=$?
  [ $rc -eq 1 ] || fail "$dest: exit status $rc on a full disk, not 1"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$dest: $(wc -l <err.txt) stderr lines: $(cat err.txt)"
  grep -q "^parvo-read-check: error: $dest: .*No space left on device" err.txt ||
    fail "$dest: unclear message: $(cat err.txt)"
  cat err.txt
  [ -z "$(find disk -name '.*parvo-tmp-*')" ] || fail "$dest: temporary left on the full disk"
done
[ ! -e disk/new.exr ] && [ ! -e disk/new.tif ] && [ ! -e disk/new.png ] || fail "a partial new destination appeared"
cmp -s disk/old.exr old.exr || fail "the existing destination lost its content"
echo "full disk: clear error, nothing partial, old destination intact"

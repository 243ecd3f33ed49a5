#!/usr/bin/env bash
# Outputs are atomic: a writer killed with -9 at random moments never leaves a partial
# destination (an existing one keeps its old bytes), SIGTERM also removes the temporary, many
# writers in one folder never collide, and an output naming an input is refused.
# Uses the test helper parvo-read-check (write_image of a generated image), so it means the same
# for every tool: they all write through AtomicOutput.
set -euo pipefail
H=${PARVO_TEST_BIN:?}/parvo-read-check
tmp=${PARVO_TEST_TMP:?}
rm -rf "$tmp" && mkdir -p "$tmp"
cd "$tmp"
fail() { echo "FAIL: $*"; exit 1; }
temps() { find "$1" -maxdepth 1 -name '.*.parvo-tmp-*' | wc -l; }

# Sleeps a random time in [0, $1] ms.
nap() { local ms=$(( RANDOM % ($1 + 1) )); sleep "$(( ms / 1000 )).$(printf '%03d' $(( ms % 1000 )))"; }
# Waits until writer $1 has created its temporary in folder $2 (or has ended).
await_temp() { while kill -0 "$1" 2>/dev/null && ! compgen -G "$2/.*.parvo-tmp-*" >/dev/null; do sleep 0.005; done; }

# A write that takes a noticeable time: a 640x640 RGBA float noise image, zip-compressed EXR.
size=640x640x4
"$H" --generate $size --type float -o ref.exr
"$H" --generate 16x16x3 -o old.exr
ref_size=$(stat -c %s ref.exr)
# Complete = the full size (OIIO stamps a DateTime, so bytes differ run to run) and every chunk
# decodes.
complete() { [ "$(stat -c %s "$1")" -eq "$ref_size" ] && "$H" "$1"; }
# How long the temporary exists: from its creation to the rename.
mkdir -p w
"$H" --generate $size --type float -o w/out.exr &
pid=$!
await_temp $pid w
start=$(date +%s%N)
wait $pid
write_ms=$(( ($(date +%s%N) - start) / 1000000 + 1 ))
echo "the temporary lives ${write_ms} ms"

# kill -9 at a random moment while the temporary exists (up to 1.2 x its life after it appears):
# the destination is the old file, absent, or the complete new file, never partial.
declare -A seen=()
leftover=0
trials=50
for trial in $(seq 1 $trials); do
  mkdir -p k && rm -f k/out.exr k/.out.exr.parvo-tmp-*
  if (( trial % 2 )); then cp old.exr k/out.exr; fi
  "$H" --generate $size --type float -o k/out.exr &
  pid=$!
  await_temp $pid k
  nap $(( write_ms * 12 / 10 ))
  kill -9 $pid 2>/dev/null || true
  wait $pid 2>/dev/null || true
  if [ ! -e k/out.exr ]; then
    (( trial % 2 == 0 )) || fail "trial $trial: the old destination disappeared"
    outcome=absent
  elif cmp -s k/out.exr old.exr; then
    (( trial % 2 == 1 )) || fail "trial $trial: old content appeared from nowhere"
    outcome=old
  elif complete k/out.exr; then
    outcome=complete
  else
    fail "trial $trial: the destination is partial or corrupt"
  fi
  leftover=$(( leftover + $(temps k) ))
  seen[$outcome]=$(( ${seen[$outcome]:-0} + 1 ))
done
echo "kill -9, $trials trials: ${seen[old]:-0} kept the old file, ${seen[absent]:-0} left none," \
     "${seen[complete]:-0} complete; $leftover killed mid-write left an orphaned temporary (never the destination)"
[ "$leftover" -ge $(( trials / 4 )) ] || fail "only $leftover kills landed mid-write: the test proved little"

# SIGTERM mid-write: the handler removes the temporary before the process dies.
for trial in $(seq 1 10); do
  mkdir -p t && rm -f t/out.exr t/.out.exr.parvo-tmp-*
  cp old.exr t/out.exr
  "$H" --generate $size --type float -o t/out.exr &
  pid=$!
  await_temp $pid t
  nap $(( write_ms * 8 / 10 ))
  kill -TERM $pid 2>/dev/null || true
  rc=0; wait $pid || rc=$?
  cmp -s t/out.exr old.exr || complete t/out.exr || fail "SIGTERM trial $trial: destination damaged"
  [ "$(temps t)" -eq 0 ] || fail "SIGTERM trial $trial: temporary left behind (exit status $rc)"
done
echo "SIGTERM, 10 trials: no temporary left, destination intact"

# Many writers into one folder at once: no collisions, nothing left over, every result whole.
mkdir -p p
pids=()
for i in $(seq 1 12); do
  "$H" --generate 512x512x4 -o p/same.exr & pids+=($!)
  "$H" --generate 256x256x3 -o "p/own_$i.exr" & pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid" || fail "a parallel writer failed"; done
[ "$(temps p)" -eq 0 ] || fail "parallel writers left temporaries"
[ "$(ls p | wc -l)" -eq 13 ] || fail "parallel writers made $(ls p | wc -l) files, not 13"
for f in p/*.exr; do "$H" "$f" || fail "$f is not a whole image"; done
echo "24 parallel writers in one folder: 13 whole files, no temporaries"

# Output naming an input is refused (usage error), also through a symbolic link.
cp old.exr same.exr
ln -sf same.exr link.exr
for out in same.exr ./same.exr link.exr; do
  rc=0; "$H" same.exr -o "$out" 2>err.txt || rc=$?
  [ $rc -eq 2 ] || fail "-o $out over the input: exit status $rc, not 2"
  grep -q "output would overwrite input" err.txt || fail "-o $out: unclear message: $(cat err.txt)"
done
cmp -s same.exr old.exr || fail "the input was modified"
echo "output equal to input: refused"

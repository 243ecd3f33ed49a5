# --cache DIR and --cache-max SIZE through real files: a miss then a hit gives the same bytes and
# computes nothing (the report says hit); every tool; many files as one entry; concurrent runs
# into one cache lose nothing and never expose a partial file; eviction keeps the most recent;
# a damaged entry is rebuilt, not served; two ninjas on one texbuild graph share the cache.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
if ! command -v oiiotool >/dev/null; then echo "SKIPPED: oiiotool not found"; exit 77; fi
oiiotool --pattern noise 200x150 3 -d uint8 -o in.png
oiiotool --pattern noise 120x90 1 -d float -o h.exr
# The report's cache.status and cache.key (the only "status" and "key" fields of these reports).
status() { sed -n 's/^ *"status": "\([a-z]*\)".*/\1/p' "$1" 2>/dev/null | tail -1; }
key() { sed -n 's/^ *"key": "\([0-9a-f]*\)".*/\1/p' "$1" 2>/dev/null | tail -1; }
# twice NAME EXT TOOL ARGS...: a miss into ref, then a hit into NAME.hit.EXT with other threads; same bytes.
twice() {
  local name=$1 ext=$2; shift 2
  "$@" -q -o "$name.ref.$ext" 2>/dev/null || { fail "$name: uncached run failed"; return; }
  "$@" -q -j 1 --cache C -o "$name.miss.$ext" --report "$name.miss.json" 2>"$T/stderr" || fail "$name miss: $(head -c 300 "$T/stderr")"
  "$@" -q -j 2 --cache C -o "sub/$name.hit.$ext" --report "$name.hit.json" 2>"$T/stderr" || fail "$name hit: $(head -c 300 "$T/stderr")"
  [ "$(status "$name.miss.json")" = miss ] && ok || fail "$name: first run is not a miss: $(cat "$name.miss.json")"
  [ "$(status "$name.hit.json")" = hit ] && ok || fail "$name: second run is not a hit: $(cat "$name.hit.json")"
  [ "$(key "$name.miss.json")" = "$(key "$name.hit.json")" ] && ok || fail "$name: keys differ"
  cmp -s "$name.ref.$ext" "$name.miss.$ext" && ok || fail "$name: the cached run's output differs from the plain one"
  cmp -s "$name.ref.$ext" "sub/$name.hit.$ext" && ok || fail "$name: the hit's output differs"
}
mkdir -p sub
twice mkmip tx mkmip in.png
twice mkmip.exr exr mkmip in.png -f lanczos3
twice mksat exr mksat in.png
twice mknormal png mknormal h.exr
twice noise png bake-noise -r 64
twice marble exr bake-marble -r 48
twice texrender png texrender --size 64x48 --strata 2 --compare nearest,trilinear
# parvo-maketx spells -o, -u and -v as maketx does: they change no output, so another name hits.
parvo-maketx in.png --cache C -o pm1.tx -v 2>"$T/stderr"; expect_stderr "cache (miss|hit) [0-9a-f]{32}"
parvo-maketx in.png --cache C -o sub/pm2.tx -v 2>"$T/stderr"; expect_stderr "cache hit [0-9a-f]{32}"
cmp -s pm1.tx sub/pm2.tx && ok || fail "parvo-maketx: the hit's output differs"
texrender -q --cache C --size 64x48 --strata 2 -o t.png --csv t.csv --report tb.json
[ "$(status tb.json)" = bypassed ] && ok || fail "texrender with a timing table was not bypassed"
# A stack of slices is one entry of three files.
bake-noise -q --cache C -r 16x16x3 -o 'sl%d.png' --report sl1.json
mkdir -p sl && bake-noise -q --cache C -r 16x16x3 -o 'sl/%d.png' --report sl2.json
[ "$(status sl1.json)/$(status sl2.json)" = miss/hit ] && ok || fail "slices: $(status sl1.json)/$(status sl2.json)"
for z in 0 1 2; do cmp -s "sl$z.png" "sl/$z.png" && ok || fail "slice $z differs"; done
# The hit computed nothing: its report has only the cache fields, the tool, the version, the outputs.
python3 - mkmip.hit.json <<'PY' && ok || fail "a hit's report has computed fields"
import json, sys
r = json.load(open(sys.argv[1]))
assert set(r) == {"tool", "version", "cache", "outputs"}, sorted(r)
PY
mkmip -v --cache C in.png -o v.tx 2>"$T/stderr"; expect_stderr "cache hit [0-9a-f]{32}"
# Options that change the output miss; -o, threads and the report do not matter (above).
mkmip -q --cache C in.png -o f.tx -f box --report f.json; [ "$(status f.json)" = miss ] && ok || fail "-f box hit"
cp in.png renamed.png
mkmip -q --cache C renamed.png -o r.tx --report r.json; [ "$(status r.json)" = hit ] && ok || fail "the same bytes renamed missed"
# Standard output bypasses the cache.
mknormal -q --cache C h.exr -o - --format exr --report b.json >/dev/null
[ "$(status b.json)" = bypassed ] && ok || fail "standard output was not bypassed: $(cat b.json)"
# A hit still refuses to write over an input; per-level files (not known before the build) bypass.
cp mkmip.ref.tx src.tx
mkmip -q --cache C src.tx -o lv.tx  # the entry for src.tx's bytes, which victim.tx has too
cp src.tx victim.tx
expect_status 2 mkmip --cache C victim.tx -o victim.tx
cmp -s src.tx victim.tx && ok || fail "a hit wrote over its input"
mkmip -q --cache C in.png --layout levels -o 'lv%d.exr' --report lv.json
[ "$(status lv.json)" = bypassed ] && [ -s lv0.exr ] && ok || fail "--layout levels: $(status lv.json)"
# A missing file among many: the others are built and the one is reported, as without a cache.
mkmip -q --cache C in.png missing.png -o miss/ --report mf.json 2>"$T/stderr"
[ $? = 1 ] && [ -s miss/in.exr ] && [ "$(status mf.json)" = bypassed ] && ok || fail "a missing input failed the batch"
expect_stderr "missing.png"
# Many files: one entry.
cp in.png in2.png
mkmip -q --cache C in.png in2.png -o many1/ --report m1.json
mkmip -q --cache C in.png in2.png -o many2/ --report m2.json
[ "$(status m1.json)/$(status m2.json)" = miss/hit ] && ok || fail "many files: $(status m1.json)/$(status m2.json)"
for f in in.exr in2.exr; do cmp -s "many1/$f" "many2/$f" && ok || fail "many files: $f differs"; done

# A damaged entry (truncated) is detected and rebuilt, not served.
oiiotool --pattern noise:seed=7 64x64 3 -d uint8 -o d.png
mkmip -q --cache D d.png -o d.ref.tx --report d1.json
entry=D/entries/$(key d1.json | cut -c1-2)/$(key d1.json)
cp d.ref.tx d.keep.tx
truncate -s 100 "$entry/0"
mkmip -q --cache D d.png -o d2.tx --report d2.json
[ "$(status d2.json)" = miss ] && ok || fail "a truncated entry was served"
cmp -s d.keep.tx d2.tx && ok || fail "the rebuilt output differs"
mkmip -q --cache D d.png -o d3.tx --report d3.json
[ "$(status d3.json)" = hit ] && cmp -s d.keep.tx d3.tx && ok || fail "the rebuilt entry is not served"

# Eviction under --cache-max keeps the most recently used: three 4975-byte entries, room for two.
for s in 1 2 3; do
  bake-noise -q --cache E --cache-max 12K -r 32 -d float --compression none --seed "$s" -o "e$s.exr"
  sleep 0.05
done
n=$(find E/entries -name manifest.json | wc -l)
[ "$n" = 2 ] && ok || fail "eviction left $n entries (want 2)"
bake-noise -q --cache E -r 32 -d float --compression none --seed 3 -o e3b.exr --report e3.json
bake-noise -q --cache E -r 32 -d float --compression none --seed 1 -o e1b.exr --report e1.json
[ "$(status e3.json)/$(status e1.json)" = hit/miss ] && ok || fail "eviction kept the wrong entries: $(status e3.json)/$(status e1.json)"
expect_status 2 bake-noise -r 32 -o x.png --cache-max 1G
expect_status 2 bake-noise -r 32 -o x.png --cache E --cache-max lots

# Concurrent runs: the same key twice and two other keys at once, three rounds; nothing lost,
# every output whole, one entry per key, nothing left in tmp/.
oiiotool --pattern noise:seed=3 600x400 3 -d uint8 -o big.png
mkmip -q big.png -o big.ref.tx && mkmip -q big.png -o big.box.tx -f box
for round in 1 2 3; do
  rm -rf P && pids=""
  mkmip -q --cache P big.png -o "p1.tx" & pids="$pids $!"
  mkmip -q --cache P big.png -o "p2.tx" & pids="$pids $!"
  mkmip -q --cache P big.png -o "p3.tx" -f box & pids="$pids $!"
  mknormal -q --cache P h.exr -o "p4.png" & pids="$pids $!"
  bad=0; for p in $pids; do wait "$p" || bad=1; done
  [ "$bad" = 0 ] && ok || fail "round $round: a concurrent run failed"
  cmp -s big.ref.tx p1.tx && cmp -s big.ref.tx p2.tx && cmp -s big.box.tx p3.tx && cmp -s mknormal.ref.png p4.png && ok ||
    fail "round $round: a concurrent output differs"
  n=$(find P/entries -name manifest.json | wc -l)
  [ "$n" = 3 ] && ok || fail "round $round: $n entries (want 3)"
  [ -z "$(ls -A P/tmp)" ] && ok || fail "round $round: leftovers in tmp/: $(ls P/tmp)"
  mkmip -q --cache P big.png -o p5.tx --report p5.json
  [ "$(status p5.json)" = hit ] && cmp -s big.ref.tx p5.tx && ok || fail "round $round: no whole entry after the race"
done

# Two ninjas sharing one cache on one texbuild graph (a small library) build identical assets;
# a third into an empty assets folder is all hits.
if command -v ninja >/dev/null; then
  mkdir -p lib
  cp in.png lib/a_albedo.png && cp d.png lib/b_rough.png && cp h.exr lib/c.exr
  cp d.png lib/t.1001.png && cp in.png lib/t.1002.png  # a UDIM set: one job, one entry
  for g in 0 1 2; do
    texbuild -q --rules "$PARVO_SOURCE_DIR/data/rules.json" lib -o "g$g/build.ninja" $([ $g = 0 ] || echo --cache N) ||
      fail "texbuild g$g"
  done
  grep -q -- "--cache $T/N" g1/build.ninja && ok || fail "the graph does not pass --cache to its jobs"
  texbuild -q --rules "$PARVO_SOURCE_DIR/data/rules.json" lib -o gj/graph.json --format json --cache N --cache-max 1G
  python3 - gj/graph.json "$T/N" <<'PY' && ok || fail "the JSON graph's jobs lack --cache"
import json, sys
jobs = json.load(open(sys.argv[1]))["jobs"]
assert jobs and all(j["argv"][-4:] == ["--cache", sys.argv[2], "--cache-max", str(1 << 30)] for j in jobs), jobs[0]["argv"]
PY
  ninja -C g0 >/dev/null || fail "ninja without a cache"
  ninja -C g1 >g1.log 2>&1 & p1=$!
  ninja -C g2 >g2.log 2>&1 & p2=$!
  wait $p1 && wait $p2 && ok || fail "two ninjas on one cache: $(cat g1.log g2.log | head -c 300)"
  for f in $(cd g0/assets && find . -type f | sort); do
    cmp -s "g0/assets/$f" "g1/assets/$f" && cmp -s "g0/assets/$f" "g2/assets/$f" && ok || fail "shared cache: $f differs"
  done
  rm -rf g1/assets && texbuild -q --rules "$PARVO_SOURCE_DIR/data/rules.json" lib -o g1/build.ninja --cache N
  before=$(find N/entries -name manifest.json | wc -l)
  ninja -C g1 >/dev/null && ok || fail "warm ninja"
  for f in $(cd g0/assets && find . -type f | sort); do cmp -s "g0/assets/$f" "g1/assets/$f" && ok || fail "warm: $f differs"; done
  [ "$(find N/entries -name manifest.json | wc -l)" = "$before" ] && ok || fail "the warm build stored new entries"
else
  echo "note: ninja not found; the shared-graph case is skipped"
fi
finish

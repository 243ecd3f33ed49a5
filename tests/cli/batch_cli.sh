# Many files in one command (mkmip, mknormal, mksat): folders and templates, UDIM sets, one
# error line per failed file while the rest go on, "N of M failed", -u skipping exactly the
# files whose output records the same build, the batch report listing every file.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
oiiotool --pattern noise 48x40 3 -d uint8 -o a_albedo.png
oiiotool --pattern noise 40x40 3 -d uint8 -o b_albedo.png
for t in 1001 1002 1011; do oiiotool --pattern noise 32x32 3 -d uint8 -o "c.$t.png"; done
oiiotool --pattern noise 16x16 3 -d uint8 -o c.1003.png  # a smaller tile: the set ends where it does
oiiotool --pattern noise 32x32 1 -d uint16 -o h.tif

# Folder outputs, UDIM sets, the same level count across a set, the report.
expect_status 0 mkmip a_albedo.png b_albedo.png 'c.<UDIM>.png' -o out/ --format tx --report r.json
for f in a_albedo b_albedo c.1001 c.1002 c.1003 c.1011; do expect_file "out/$f.tx"; done
[ "$(mip_sizes out/c.1001.tx | wc -w)" = 5 ] && ok || fail "c.1001 levels: $(mip_sizes out/c.1001.tx)"
[ "$(mip_sizes out/c.1003.tx | wc -w)" = 5 ] && ok || fail "c.1003 levels: $(mip_sizes out/c.1003.tx)"
[ "$(mip_sizes out/a_albedo.tx | wc -w)" = 6 ] && ok || fail "a_albedo levels: $(mip_sizes out/a_albedo.tx)"
python3 - r.json <<'PY' && ok || fail "batch report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["tool"] == "mkmip" and r["total"] == 6 and r["built"] == 6 and r["failed"] == 0, r
assert [f["status"] for f in r["files"]] == ["built"] * 6
assert r["files"][2]["udim"] == {"set": "c.<UDIM>.png", "tile": 1001}, r["files"][2]
assert r["files"][0]["report"]["levels"][0]["width"] == 48
assert r["peak_predicted_mib"] <= r["max_memory_mib"]
PY

# -u: nothing to do; an edited input, another option, or a rebuilt tool's version rebuilds.
expect_status 0 mkmip -u -v a_albedo.png b_albedo.png 'c.<UDIM>.png' -o out/ --format tx -j 1
expect_stderr "6 files: 0 built, 6 up to date"
touch b_albedo.png  # newer than its output: rebuilt, as maketx -u and make do
expect_status 0 mkmip -u -v a_albedo.png b_albedo.png 'c.<UDIM>.png' -o out/ --format tx
expect_stderr "6 files: 1 built, 5 up to date"
# Other bytes, but older than the output (a restored file): the recorded checksum differs.
oiiotool --pattern noise 40x40 3 -d uint8 --addc 0.1 -o b_albedo.png
touch -r a_albedo.png b_albedo.png
expect_status 0 mkmip -u -v a_albedo.png b_albedo.png 'c.<UDIM>.png' -o out/ --format tx --report u.json
expect_stderr "6 files: 1 built, 5 up to date"
python3 -c "import json; r = json.load(open('u.json')); assert r['files'][1]['status'] == 'built' and r['files'][0]['status'] == 'up-to-date'" \
  && ok || fail "-u report"
expect_status 0 mkmip -u -v a_albedo.png -o out/ --format tx --filter lanczos3
expect_stderr "1 files: 1 built"
expect_status 0 mkmip -u -v a_albedo.png -o out/ --format tx --filter lanczos3 -j 2 --report x.json
expect_stderr "1 files: 0 built, 1 up to date"  # the thread count and the report are not in the key

# Failures: one line each, the rest are built, "N of M failed", exit 1.
expect_status 1 mkmip a_albedo.png missing.png b_albedo.png -o 'fail/{stem}.exr'
expect_stderr "^mkmip: error: missing.png: "
expect_stderr "^mkmip: error: 1 of 3 failed$"
[ "$(grep -c error "$T/stderr")" = 2 ] && ok || fail "error lines: $(cat "$T/stderr")"
expect_file fail/a_albedo.exr
expect_file fail/b_albedo.exr

# Usage errors before any work.
expect_status 2 mkmip a_albedo.png b_albedo.png -o one.tx
expect_stderr "both map to the output 'one.tx'"
expect_no_file one.tx
expect_status 2 mkmip 'c.<UDIM>.png' -o c.tx
expect_stderr "must hold <UDIM>"
expect_status 1 mkmip 'none.<UDIM>.png' -o 'none.<UDIM>.tx'
expect_stderr "none.<UDIM>.png: no UDIM tile"

# The same options on mknormal and mksat; templates with {dir} and the tile spelt as <UVTILE>.
mkdir -p d && cp h.tif d/h2.tif
expect_status 0 mknormal h.tif d/h2.tif -o '{dir}/{stem}_n.png'
expect_file h_n.png
expect_file d/h2_n.png
expect_status 0 mknormal -u -v h.tif d/h2.tif -o '{dir}/{stem}_n.png'
expect_stderr "2 files: 0 built, 2 up to date"
expect_status 0 mksat 'c.<UDIM>.png' -o 'sat/c_<UVTILE>.exr'
for t in u1_v1 u2_v1 u3_v1 u1_v2; do expect_file "sat/c_$t.exr"; done
expect_status 0 mksat -u -v 'c.<UDIM>.png' -o 'sat/c_<UVTILE>.exr'
expect_stderr "4 files: 0 built, 4 up to date"

# --udim-seams: four tiles cut from one image; each tile's levels are the whole image's, cut up.
mkdir -p seams
oiiotool --pattern noise 128x128 3 -d uint8 -o whole.png
oiiotool whole.png --cut 64x64+0+64 -o seams/t.1001.png  # v 0: the bottom half
oiiotool whole.png --cut 64x64+64+64 -o seams/t.1002.png
oiiotool whole.png --cut 64x64+0+0 -o seams/t.1011.png
oiiotool whole.png --cut 64x64+64+0 -o seams/t.1012.png
expect_status 0 mkmip 'seams/t.<UDIM>.png' -o 'seams/t.<UDIM>.exr' -f lanczos3 --udim-seams --report seams.json
python3 - seams.json <<'PY' && ok || fail "seam report: $(head -c 600 seams.json)"
import json, sys
r = json.load(open(sys.argv[1]))
lv = r["files"][0]["report"]["udim_seams"]["levels"]
assert len(lv) == 7 and all(l["max_error_with"] == 0 for l in lv), lv
assert lv[1]["max_error_without"] > 0.01 and lv[0]["max_error_without"] == 0, lv
PY
mkmip -q whole.png -o whole.exr -f lanczos3
oiiotool whole.exr --selectmip 1 --cut 32x32+0+32 -o w1.exr && oiiotool seams/t.1001.exr --selectmip 1 -o t1.exr &&
  oiiotool --diff w1.exr t1.exr >/dev/null && ok || fail "tile 1001's level 1 is not the whole image's"
touch seams/t.1002.png  # a neighbour changed: the whole set is rebuilt
expect_status 0 mkmip -u -v 'seams/t.<UDIM>.png' -o 'seams/t.<UDIM>.exr' -f lanczos3 --udim-seams
expect_stderr "4 files: 4 built"
expect_status 2 mkmip a_albedo.png -o x.tx --udim-seams
expect_stderr "needs a UDIM set"

# One input with a plain name is today's job: its own report, '-' still works.
expect_status 0 mkmip a_albedo.png -o plain.tx --report p.json
python3 -c "import json; r = json.load(open('p.json')); assert 'files' not in r and r['levels']" && ok || fail "single report"
mkmip a_albedo.png -o - --format exr | mkmip - -o piped.exr && ok || fail "standard input and output"
finish

# Every field a tool writes with --report is documented in docs/reports.md (the fields are a
# stable interface): each tool runs in the variants that add optional fields, and every JSON
# path it writes must be listed in its section of the page.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
oiiotool --pattern noise 37x29 3 -d uint8 -o in.png
oiiotool --pattern noise 37x29 1 -d float -o h.exr
scene=$PARVO_SOURCE_DIR/data/scenes/brick_far.json
run() {  # run NAME TOOL ARGS...: TOOL ARGS --report NAME.json must succeed
  local name=$1; shift
  if "$@" -q --report "$name.json" >/dev/null 2>"$name.err"; then ok; else fail "$*: $(head -c 300 "$name.err")"; fi
}
run mkmip.1 mkmip in.png -o o.tx
run mkmip.2 mkmip in.png -o o2.tx --compare o.tx
run mkmip.3 mkmip in.png -o r.exr --layout rip
mknormal -q h.exr -o n.png
run mknormal.1 mknormal h.exr -o n2.png
run mkmip.4 mkmip n.png -o nn.exr --normal-map
run mkmip.5 mkmip h.exr -o bs.tx --bumpslopes
run mkmip.6 mkmip h.exr -o ll.exr --latlong --detect constant,monochrome --attrib a=b --channel-names Z
run mkmip.9 mkmip in.png -o sp.exr --sharpen 0.5 --prman -f lanczos3  # OpenEXR: no OIIO needed (arm64 build)
ocio=$PARVO_SOURCE_DIR/tests/data/ocio/config.ocio
if mkmip -q in.png -o cc0.exr --colorspace ACEScg --ocio-config "$ocio" 2>/dev/null; then  # built with OpenColorIO
  run mkmip.6 mkmip in.png -o cc.exr --colorconvert "sRGB - Texture" ACEScg --ocio-config "$ocio"
fi
run mksat.1 mksat in.png -o o.sat.exr
run mksat.2 mksat in.png -o o2.sat.exr --order 2
run mksat.3 mksat in.png -o o3.sat.exr --texture
run bake-noise.1 bake-noise -r 32 -o b.png
run bake-marble.1 bake-marble -r 32 -o m.png
run bake-noise.2 bake-noise -r 32 -o b2.exr --streaming on
run mknormal.3 mknormal h.exr -o n3.exr --streaming on
run mksat.5 mksat in.png -o o5.sat.exr --streaming on
run texrender.1 texrender --size 64x48 --strata 2 --sweep-frames 2 --compare nearest,trilinear -o t.png
run texrender.2 texrender --size 64x48 --strata 2 --sweep-frames 2 --bump h.exr -o t2.png
run texrender.3 texrender --size 64x48 --strata 2 --sweep-frames 2 --scene sphere --displace h.exr --normal-map n.png -o t3.png
run texrender.4 texrender --size 64x48 --strata 2 --sweep-frames 2 --scene vase --solid marble --compare procedural,trilinear -o t4.png
run texrender.5 texrender --scene "$scene" -o t5.png
run texneeds.1 texneeds "$scene"
run texbuild.1 texbuild "$scene" -o build.ninja
mkdir -p many lib
cp in.png lib/a_albedo.png && cp in.png lib/b_rough.png && cp in.png c.1001.png && cp in.png c.1002.png
mkmip -q in.png 'c.<UDIM>.png' missing.png -o many/ --report mkmip.6.json 2>/dev/null  # a failed file's fields too
[ -s mkmip.6.json ] && ok || fail "no report from a batch with a failed file"
run mkmip.7 mkmip -u in.png 'c.<UDIM>.png' -o many/
oiiotool --pattern noise 32x32 3 -d uint8 -o s.1001.png && cp s.1001.png s.1002.png
run mkmip.8 mkmip 's.<UDIM>.png' -o 'many/s.<UDIM>.exr' --udim-seams -f lanczos3
run mknormal.2 mknormal h.exr -o 'many/{stem}_n.exr'
run mksat.4 mksat in.png 'c.<UDIM>.png' -o 'many/{stem}.sat.exr'
for c in 1 2; do  # a miss then a hit of the shared cache
  run "mkmip.c$c" mkmip in.png -o "c$c.tx" --cache cache
  run "mksat.c$c" mksat in.png -o "c$c.sat.exr" --cache cache
  run "mknormal.c$c" mknormal h.exr -o "c$c.n.png" --cache cache
  run "bake-noise.c$c" bake-noise -r 16 -o "c$c.b.png" --cache cache
  run "bake-marble.c$c" bake-marble -r 16 -o "c$c.m.png" --cache cache
  run "texrender.c$c" texrender --size 32x24 --strata 1 -o "c$c.t.png" --cache cache
done
run mknormal.c3 mknormal h.exr -o - --format exr --cache cache
run texbuild.2 texbuild --rules "$PARVO_SOURCE_DIR/data/rules.json" lib -o lib.ninja
for s in sphere_relief vase_marble; do  # relief maps, bakes and per-pixel solids
  run "texneeds.$s" texneeds "$PARVO_SOURCE_DIR/data/scenes/$s.json"
  run "texbuild.$s" texbuild "$PARVO_SOURCE_DIR/data/scenes/$s.json" -o "build_$s.ninja"
done
python3 - "$PARVO_SOURCE_DIR/docs/reports.md" *.json <<'PY' || fail "undocumented report fields (above)"
import json, re, sys
doc = open(sys.argv[1]).read()
sections = {}  # tool -> documented paths
for part in re.split(r"^## ", doc, flags=re.M)[1:]:
    head, body = part.split("\n", 1)
    for tool in re.split(r",\s*", head.split(":")[0].strip()):  # "## a, b: topic" adds to a's and b's
        sections.setdefault(tool, set()).update(re.findall(r"`([^`]+)`", body))
ERROR = {"rmse", "max_abs", "mean_abs", "psnr_db", "samples", "nonfinite"}
def paths(v, p=""):
    if isinstance(v, dict):
        for k, x in v.items():
            yield from paths(x, f"{p}.{k}" if p else k)
    elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
        for x in v:
            yield from paths(x, p + "[]")
    elif isinstance(v, list):
        yield p + "[]"
    else:
        yield p
bad = 0
for f in sys.argv[2:]:
    tool = f.split(".")[0]
    known = sections.get(tool)
    if known is None:
        print(f"FAIL: docs/reports.md has no section for {tool}", file=sys.stderr)
        bad += 1
        continue
    for p in dict.fromkeys(paths(json.load(open(f)))):
        if p.startswith("files[].report."):  # a batch's per-file report: the tool's own fields
            p = p[len("files[].report."):]
        parent, _, leaf = p.rpartition(".")
        if p in ("tool", "version") or p in known or (leaf in ERROR and parent in known):
            continue
        print(f"FAIL: {tool} writes {p}, not in docs/reports.md", file=sys.stderr)
        bad += 1
sys.exit(1 if bad else 0)
PY
ok
finish

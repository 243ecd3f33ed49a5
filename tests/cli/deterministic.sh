# Outputs are deterministic: every tool and output format gives the same bytes with 1, 2 and 4
# threads and on a second run (no time stamps, no thread-dependent bands or sums), which the
# shared cache (--cache) and the cluster build rely on.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
if ! command -v oiiotool >/dev/null; then echo "SKIPPED: oiiotool not found"; exit 77; fi
oiiotool --pattern noise 640x400 3 -d uint8 -o in.png
oiiotool --pattern noise 512x384 4 -d half -o in.exr
oiiotool --pattern noise 400x300 1 -d float -o h.exr
# same NAME EXT TOOL ARGS...: TOOL ARGS -o NAME.<run>.EXT gives one set of bytes for -j 1, 2, 4, 4.
same() {
  local name=$1 ext=$2; shift 2
  local first="" run=0 j
  for j in 1 2 4 4; do
    run=$((run + 1))
    if ! "$@" -q -j "$j" -o "$name.$run.$ext" 2>"$name.err"; then fail "$name -j $j: $(head -c 300 "$name.err")"; return; fi
    if [ -z "$first" ]; then first=$name.$run.$ext
    elif cmp -s "$first" "$name.$run.$ext"; then ok
    else fail "$name: -j $j (run $run) differs from -j 1: $(cmp "$first" "$name.$run.$ext" | head -1)"; fi
  done
}
same mkmip.tx tx mkmip in.png
same mkmip.exr exr mkmip in.exr -f lanczos3
same mkmip.tif tif mkmip h.exr --layout rip
same mkmip.nrm exr mkmip h.exr --bumpslopes
same mkmip.rep exr mkmip in.exr -f lanczos3 --report mkmip.json --compare mkmip.exr.1.exr
cmp -s mkmip.exr.1.exr mkmip.rep.1.exr && ok || fail "--report and --compare change mkmip's output"  # measures stay out of the file
same mksat exr mksat in.png
same mksat.tex exr mksat in.exr --texture --report mksat.json
same mksat.o2 exr mksat in.png --order 2
same mksat.f32 exr mksat in.exr --mode float32
same mknormal.png png mknormal h.exr
same mknormal.tif tif mknormal h.exr -d uint16
same mknormal.exr exr mknormal h.exr -k sobel
same noise.png png bake-noise -r 1024x400
same noise.exr exr bake-noise -r 64 --octaves 6 -d float
same noise.tif tif bake-noise -r 64
same marble.png png bake-marble -r 600x400 --report marble.json
same texrender.png png texrender --size 96x64 --strata 2
same texrender.cmp png texrender --size 96x64 --strata 2 --compare nearest,trilinear
same texrender.exr exr texrender --size 96x64 --strata 2 --scene sphere
# Many files and -u: the build key recorded in each output holds no time or temporary path.
for j in 1 4; do mkmip -q -j "$j" -u in.png in.exr -o "batch$j/{name}.tx" || fail "mkmip batch -j $j"; done
for f in in.png.tx in.exr.tx; do if cmp -s "batch1/$f" "batch4/$f"; then ok; else fail "batch $f differs between -j 1 and -j 4"; fi; done
finish

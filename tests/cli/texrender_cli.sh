# texrender on real files: the built-in bricks, maketx and mkmip pyramids, the comparison
# outputs, the options' errors.
. "$(dirname "$0")/../lib/common.sh"
# check PYTHON-ASSERTIONS: one interpreter for many checks (every process start costs here).
check() {
  python3 - "$T" <<PY && ok || fail "python checks failed"
import json, struct, sys
T = sys.argv[1]
def png_size(p):
    with open(p, "rb") as f:
        return "%dx%d" % struct.unpack(">II", f.read(24)[16:24])
def report(p):
    return json.load(open(p))
$1
PY
}

# The built-in bricks (each tool start costs about a second: few runs, many checks each).
expect_status 0 texrender --method ewa --size 64x48 -o "$T/plane_ewa.png"
expect_status 0 texrender --scene cylinder --size 40x30 --role diffuse --light 1,2,-3@0.8,0.8,1 --ks-map "$T/plane_ewa.png" \
  --shininess-map "$T/plane_ewa.png" -o "$T/cylinder.exr"
[ "$(mip_sizes "$T/cylinder.exr")" = "40x30" ] && ok || fail "cylinder: wrong size"  # EXR: linear float
expect_status 0 texrender --angle 89.99 --size 32x24 --method ewa -o "$T/sliver.exr"  # nearly edge-on
[ "$(oiiotool --stats "$T/sliver.exr" | awk '/NanCount/ {print $3 + $4 + $5}')" = 0 ] && ok || fail "NaN in the sliver"

# Pyramid files made by maketx and by mkmip.
oiiotool --pattern checker:width=4:height=4 64x64 3 -d half -o "$T/check.exr"
maketx "$T/check.exr" -o "$T/check.tx.exr" --wrap periodic >/dev/null 2>&1 && ok || fail "maketx failed"
expect_status 0 texrender "$T/check.tx.exr" --size 48x32 --method trilinear -o "$T/tx.png"
expect_status 0 mkmip "$T/check.exr" -o "$T/rip.exr" --layout rip --wrap periodic -d float
expect_status 0 texrender "$T/rip.exr" --size 48x32 --method ripmap -o "$T/rip.png"
expect_status 0 mkmip "$T/check.exr" -o "$T/will.exr" --layout williams
expect_status 0 texrender "$T/will.exr" --size 48x32 --method aniso -o "$T/will.png"
expect_status 0 texrender "$T/check.exr" --size 48x32 --method ripmap --wrap mirror -o "$T/plain.png"  # pyramid built in memory
texrender - --size 16x16 -o "$T/stdin.png" <"$T/check.exr" 2>"$T/stderr" && ok || fail "stdin: $(cat "$T/stderr")"

# The comparison (every method, on the sphere): report, tables, plot, side by side.
all=nearest,bilinear,mip-nearest,trilinear,ripmap,aniso,ewa
expect_status 0 texrender --scene sphere --tiles 8 --role replace --compare "$all" --size 48x32 --strata 4 --sweep-frames 3 --sweep-strata 2 \
  --repeat 1 --report "$T/r.json" --markdown "$T/r.md" --csv "$T/r.csv" --plot "$T/r.svg" \
  --each "$T/each_" --save-reference "$T/ref.exr" -o "$T/side.png"
grep -q '| ewa |' "$T/r.md" && ok || fail "markdown table"
[ "$(wc -l <"$T/r.csv")" = 8 ] && ok || fail "csv rows"
grep -q '<svg' "$T/r.svg" && ok || fail "svg"
cmp -s "$T/each_nearest.png" "$T/each_ewa.png" && fail "nearest and ewa gave the same image" || ok
[ -s "$T/ref.exr" ] && ok || fail "reference image"
expect_status 0 texrender --reference --strata 2 --size 32x24 -o "$T/ref_only.png"
expect_status 0 texrender --method trilinear --size 32x24 --strata 2 --sweep-frames 0 --report "$T/one.json" -o "$T/one.png"
texrender --size 16x16 -o - >"$T/stdout.exr" 2>"$T/stderr" && ok || fail "stdout: $(cat "$T/stderr")"
[ "$(head -c 4 "$T/stdout.exr" | od -An -tx1 | tr -d ' ')" = 762f3101 ] && ok || fail "stdout is not EXR"
check "
assert png_size(f'{T}/plane_ewa.png') == '64x48'
assert png_size(f'{T}/stdin.png') == '16x16'
assert png_size(f'{T}/side.png') == '360x32', png_size(f'{T}/side.png')  # 7 panels of 48 + 6 gaps of 4
for m in 'nearest bilinear mip-nearest trilinear ripmap aniso ewa'.split():
    assert png_size(f'{T}/each_{m}.png') == '48x32', m
r = report(f'{T}/r.json')
assert [m['method'] for m in r['methods']] == 'nearest bilinear mip-nearest trilinear ripmap aniso ewa'.split()
for m in r['methods']:
    for k in 'render_s lookup_s lookups lookups_per_s rmse psnr_db max_abs popping flicker'.split():
        assert k in m, k
ref = r['reference']
assert ref['samples_per_pixel'] == 32, ref
# converged: the reference moved less, when its samples doubled, than the smallest error it
# judges (compare.cpp). Here 0.016 against 0.019: too close to pin as this scene's value.
smallest = min(m['rmse'] for m in r['methods'])
assert ref['smallest_method_rmse'] == smallest, (ref, smallest)
assert ref['converged'] is (ref['change_when_samples_doubled_rmse'] < smallest), ref
assert r['methods'][0]['rmse'] > r['methods'][6]['rmse'], 'ewa not better than nearest'
assert len(report(f'{T}/one.json')['methods']) == 1
"

# Relief and solid textures: bump, normal and displacement maps, a solid vase per pixel and baked.
oiiotool --pattern noise:type=uniform:min=0:max=1 32x32 1 -d float -o "$T/height.exr"
expect_status 0 texrender --scene sphere --size 40x30 --bump "$T/height.exr" --bump-scale 0.1 -o "$T/bump.png"
expect_status 0 texrender --scene sphere --size 40x30 -o "$T/smooth.png"
cmp -s "$T/bump.png" "$T/smooth.png" && fail "bump changed nothing" || ok
expect_status 0 texrender --scene cylinder --size 40x30 --displace "$T/height.exr" --displace-scale 0.2 --tessellation 64 \
  --strata 2 --sweep-frames 0 --repeat 1 --report "$T/disp.json" -o "$T/disp.png"
expect_status 0 mknormal "$T/height.exr" --wrap periodic -o "$T/n.png"
expect_status 0 mkmip --normal-map "$T/n.png" -o "$T/n.exr"
expect_status 0 texrender --size 40x30 --normal-map "$T/n.exr" --specular-filter vmf -o "$T/nm.png"
expect_status 0 texrender --size 40x30 --normal-map "$T/n.png" --normal-convention dx -o "$T/nm_plain.png"
expect_status 0 texrender --scene vase --solid marble --size 40x40 --distance 6 --compare procedural,trilinear --bake-size 128 \
  --strata 2 --sweep-frames 2 --sweep-strata 1 --repeat 1 --report "$T/vase.json" -o "$T/vase.png"
expect_status 0 texrender --scene sphere --solid wood --bake --bake-size 64 --size 24x24 -o "$T/wood.png"
check "
r = report(f'{T}/vase.json')
assert [m['method'] for m in r['methods']] == ['procedural', 'trilinear'], r['methods']
assert r['solid']['pattern'] == 'marble' and r['solid']['bake_size'] == '128x64'
assert png_size(f'{T}/vase.png') == '84x40'
d = report(f'{T}/disp.json')['displace']
assert d['tessellation'] == 64 and d['triangles'] > 64 * 10, d
"
expect_status 2 texrender --displace "$T/height.exr" -o "$T/x.png"       # the plane: refused
expect_status 2 texrender --compare procedural,ewa -o "$T/x.png"         # procedural needs --solid
expect_status 2 texrender --solid marble --compare ewa -o "$T/x.png"     # a baked solid needs a shape

# Errors: runtime 1 naming the file, usage 2 listing choices; no output left behind.
expect_status 1 texrender "$T/missing.exr" -o "$T/x.png"
expect_stderr "missing.exr"
expect_no_file "$T/x.png"
# Random access keeps the texture in memory (issue 19): over --max-memory is one clear refusal,
# with the set it needs, not swapping.
expect_status 1 texrender "$T/check.exr" --max-memory 1K -o "$T/x.png"
expect_stderr "check.exr: .* needs [0-9]+ MiB, over the memory cap of 0 MiB \(--max-memory\)"
expect_no_file "$T/x.png"
expect_status 2 texrender --method sharpest -o "$T/x.png"
expect_stderr "ewa"
for bad in "--compare trilinear,bogus" "--size 0x10" "--angle nan" "--light 1,2" "--max-aniso 0"; do
  expect_status 2 texrender $bad -o "$T/x.png"
done
expect_status 2 texrender "$T/check.exr" -o "$T/check.exr"
expect_status 0 texrender --help
grep -q "mip-nearest" "$T/stdout" && ok || fail "--help lacks the methods"

finish

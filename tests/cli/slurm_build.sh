# SLURM builds on a one-node cluster this test starts (scripts/slurm-cluster, in a temporary
# folder; stopped on every exit): texbuild --format slurm's submit.sh --wait builds a small
# asset library and a scene's chain (heights -> mknormal -> mkmip) byte-identical to ninja's
# build of the same graphs, from another folder; sbatch got the predicted memory; a damaged
# height file fails its mknormal job, whose mkmip is cancelled and named, and --wait exits 1.
# Skipped (77) where SLURM or ninja is missing or the cluster cannot start.
. "$(dirname "$0")/../lib/common.sh"
skip() { echo "SKIPPED: $*" >&2; echo "SKIPPED: $*"; exit 77; }
command -v ninja >/dev/null || skip "ninja not installed (scripts/bootstrap installs ninja-build)"
for t in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
  command -v $t >/dev/null || skip "$t not installed (PARVO_SLURM_DEPS=1 scripts/bootstrap installs slurm-wlm munge)"
done
cluster=$PARVO_SOURCE_DIR/scripts/slurm-cluster
C=$(mktemp -d /tmp/parvo-slurm-XXXXXX)  # short: munged's socket path has a length limit
trap '"$cluster" stop "$C"; rm -rf "$C"' EXIT
"$cluster" start "$C" >"$T/cluster.log" 2>&1 || skip "SLURM cannot start here: $(tail -n 4 "$T/cluster.log" | tr '\n' ' ')"
export SLURM_CONF=$C/slurm.conf

mkdir -p "$T/lib/wall"
oiiotool --pattern noise 256x192 3 -d uint8 -o "$T/lib/wall/brick_albedo.png"
oiiotool --pattern noise 256x256 1 -d uint16 -o "$T/lib/wall/brick_height.tif"
oiiotool --pattern noise 128x128 3 -d half -o "$T/lib/sky.exr"
for t in 1001 1002; do oiiotool --pattern noise:seed=$t 128x128 3 -d uint8 -o "$T/lib/set_albedo.$t.png"; done
rules=$PARVO_SOURCE_DIR/data/rules.json

# same_files A B: every file under A has a byte-identical twin under B, and B has no more.
same_files() {
  local a=$1 b=$2 f n=0
  [ "$(cd "$a" && find . -type f ! -name '*.built.json' | sort)" = "$(cd "$b" && find . -type f ! -name '*.built.json' | sort)" ] ||
    { fail "$a and $b hold different files"; return; }
  for f in $(cd "$a" && find . -type f ! -name '*.built.json'); do
    cmp -s "$a/$f" "$b/$f" || { fail "$f differs between $a and $b"; return; }
    n=$((n + 1))
  done
  [ $n -gt 0 ] && ok || fail "$a is empty"
}

# The library: the same graph through SLURM and through ninja.
expect_status 0 texbuild --rules "$rules" "$T/lib" -o "$T/slurm/submit.sh" --format slurm
expect_status 0 texbuild --rules "$rules" "$T/lib" -o "$T/ninja/build.ninja"
rm -rf "$T/slurm/assets"  # the script makes the folders it writes to
(cd / && "$T/slurm/submit.sh" --wait >"$T/submit.out" 2>"$T/submit.err") && ok ||
  fail "submit.sh --wait: $(cat "$T/submit.out" "$T/submit.err" | tail -5)"
grep -q "^4 jobs: 4 completed, 0 failed, 0 cancelled$" "$T/submit.out" && ok || fail "summary: $(cat "$T/submit.out")"
[ "$(grep -c '^[0-9][0-9]* parvo-mkmip-' "$T/submit.out")" = 4 ] && ok || fail "job ids: $(cat "$T/submit.out")"
ls "$T/slurm/submit.logs/"*.log >/dev/null 2>&1 && ok || fail "no job logs in $T/slurm/submit.logs"
(cd / && ninja -C "$T/ninja" >"$T/ninja.log" 2>&1) && ok || fail "ninja: $(tail -5 "$T/ninja.log")"
same_files "$T/slurm/assets" "$T/ninja/assets"
# sbatch was given the predicted peak (x 1.25, in MiB) that the JSON graph states.
id=$(grep -m1 'parvo-mkmip-brick_height' "$T/submit.out" | cut -d' ' -f1)
mem=$(scontrol show job -o "$id" | grep -o 'MinMemoryNode=[0-9]*M' | grep -o '[0-9]*')
expect_status 0 texbuild --rules "$rules" "$T/lib" -o "$T/graph.json" --format json
want=$(python3 -c "
import json, math; g = json.load(open('$T/graph.json'))
print(next(math.ceil(j['peak_bytes'] * 1.25 / 2**20) for j in g['jobs'] if 'brick_height' in j['outputs'][0]))")
[ -n "$mem" ] && [ "$mem" = "$want" ] && ok || fail "sbatch --mem: job $id has '$mem' MiB, the prediction says $want"

# A scene whose normal map is made from heights: mknormal, then mkmip waits for it.
expect_status 0 texrender --write-bricks --brick-size 32 -o "$T/bricks.png"
expect_status 0 bake-noise --pattern fbm --tileable -r 128 --octaves 4 -d uint16 -o "$T/h.png"
scene() {
  cat >"$1" <<J
{"camera": {"resolution": [64, 48], "fov": 40}, "lights": [{"position": [-4, 6, -2], "intensity": [1, 1, 1]}],
 "objects": [{"shape": "sphere", "distance": 0, "tiles": 1, "segments": 24, "transform": {"translate": [0, 0, 3]},
   "material": {"ks": 0.5, "texture": {"file": "$T/bricks.png"}, "normal_map": {"heights": "$2", "strength": 4}}}]}
J
}
scene "$T/scene.json" "$T/h.png"
expect_status 0 texbuild "$T/scene.json" -o "$T/s_slurm/submit.sh" --format slurm --cpus-per-job 2
grep -q -- "--dependency=afterok" "$T/s_slurm/submit.sh" && grep -q -- "--kill-on-invalid-dep=yes" "$T/s_slurm/submit.sh" && ok ||
  fail "the submit script lacks the dependency words"
expect_status 0 texbuild "$T/scene.json" -o "$T/s_ninja/build.ninja"
(cd / && "$T/s_slurm/submit.sh" --wait >"$T/scene.out" 2>&1) && ok || fail "scene submit.sh --wait: $(tail -5 "$T/scene.out")"
grep -q "^3 jobs: 3 completed" "$T/scene.out" && ok || fail "scene summary: $(cat "$T/scene.out")"
(cd / && ninja -C "$T/s_ninja" >"$T/s_ninja.log" 2>&1) && ok || fail "scene ninja: $(tail -5 "$T/s_ninja.log")"
same_files "$T/s_slurm/assets" "$T/s_ninja/assets"

# A damaged height file (its header intact, 16 bytes of its compressed pixels overwritten): mknormal fails, the mkmip of
# its normals is cancelled, the texture's own job completes, and --wait says so and exits 1.
cp "$T/h.png" "$T/damaged.png"
printf '\377%.0s' $(seq 16) | dd of="$T/damaged.png" bs=1 seek=2000 conv=notrunc 2>/dev/null
scene "$T/bad.json" "$T/damaged.png"
expect_status 0 texbuild "$T/bad.json" -o "$T/bad/submit.sh" --format slurm
expect_status 1 "$T/bad/submit.sh" --wait
grep -q "^3 jobs: 1 completed, 1 failed, 1 cancelled$" "$T/stdout" && ok || fail "failure summary: $(cat "$T/stdout")"
grep -q "^failed: parvo-mknormal-.*: see $T/bad/submit.logs/.*\.log$" "$T/stdout" && ok || fail "failed line: $(cat "$T/stdout")"
grep -q "^cancelled: parvo-mkmip-.*waiting for: parvo-mknormal-.* (FAILED)$" "$T/stdout" && ok ||
  fail "cancelled line: $(cat "$T/stdout")"
grep -q "damaged.png" "$T"/bad/submit.logs/*mknormal*.log && ok || fail "the failed job's log does not name its input"
expect_no_file "$T/bad/assets/objects0_material_normal_map.normal.png"
finish

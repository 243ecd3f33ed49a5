# Asset builds for every scene in data/scenes/: the full assets and the economized ones
# (texbuild, then ninja), each rendered; bytes written, build time and image difference in
# out/assets/summary.md (the README's "Asset builds" table).
set -euo pipefail
out=$PARVO_OUT/assets
rm -rf "$out" && mkdir -p "$out"
{
  echo "| scene | assets | jobs | files | bytes | ninja wall s | CPU s | levels kept (first texture) | max abs diff | RMSE | pixels changed |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
} >"$out/summary.md"
for scene in "$PARVO_DATA"/scenes/*.json; do
  name=$(basename "$scene" .json)
  kinds="full econ"
  grep -q '"bake"' "$scene" && kinds="$kinds band"  # the cheaper band-limited bakes, measured too
  for kind in $kinds; do
    d=$out/$name/$kind
    mkdir -p "$d"
    flag=""; [ $kind = full ] && flag=--full; [ $kind = band ] && flag="--bakes band-limited"
    "$PARVO_BIN/texbuild" -q "$scene" $flag -o "$d/build.ninja"
    ninja -C "$d" -t commands all | wc -l >"$d/jobs"
    /usr/bin/time -f "%e %U %S" -o "$d/seconds" ninja -C "$d" >/dev/null
    built=$(ls "$d"/assets/*.built.json)
    "$PARVO_BIN/texrender" -q --scene "$built" -o "$out/$name.$kind.exr"
  done
  python3 - "$out" "$name" $kinds >>"$out/summary.md" <<'PY'
import glob, os, subprocess, sys
out, name, kinds = sys.argv[1], sys.argv[2], sys.argv[3:]
def diff(kind):
    # -fail 0: every pixel that differs at all is counted ("N pixels (p%) over 0"); identical: PASS.
    text = subprocess.run(["idiff", "-fail", "0", "-warn", "0", f"{out}/{name}.{kind}.exr", f"{out}/{name}.full.exr"],
                          capture_output=True, text=True).stdout
    mx = rms = changed = "0"
    for line in text.splitlines():
        if "Max error" in line: mx = line.split("=")[1].split()[0]
        if "RMS error" in line: rms = line.split("=")[1].split()[0]
        if "pixels (" in line: changed = line.split()[0]
    return mx, rms, changed
for kind in kinds:
    mx, rms, changed = diff(kind) if kind != "full" else ("", "", "")
    files = [f for f in glob.glob(f"{out}/{name}/{kind}/assets/*") if not f.endswith(".json")]
    size = sum(os.path.getsize(f) for f in files)
    wall, user, system = (float(x) for x in open(f"{out}/{name}/{kind}/seconds").read().split()[-3:])
    jobs = open(f"{out}/{name}/{kind}/jobs").read().strip()
    tif = sorted(f for f in files if f.endswith(".tif"))
    info = subprocess.run(["oiiotool", "--info", "-v", tif[0]], capture_output=True, text=True).stdout if tif else ""
    levels = next((l.split(":", 1)[1].strip() for l in info.splitlines() if "MIP-map levels" in l), "1 level")
    label = {"econ": "economized", "band": "economized, band-limited bakes"}.get(kind, kind)
    print(f"| {name} | {label} | {jobs} | {len(files)} | {size} | {wall:.2f} | {user + system:.2f} | {levels} | {mx} | {rms} | {changed} |")
PY
done
cat "$out/summary.md"

#!/usr/bin/env bash
# Solid textures: the lecture's turbulence with one to four octaves, the marble vase (its UV
# texture carved through solid marble, and a front view carved through an OBJ whose UVs are
# the view's projection), a marble block as OpenVDB and slices, and wood.
set -euo pipefail
bin=$PARVO_BIN
out=$PARVO_OUT/solid
mkdir -p "$out"

for n in 1 2 3 4; do
  "$bin/bake-noise" --pattern turbulence --octaves $n -r 192 -o "$out/turbulence_$n.png" \
    --report "$out/turbulence_$n.json" -q
done

# The vase: radii from the lip down to the foot, 1.6 units tall, marble stripes tilted.
profile=0.2,0.13,0.17,0.33,0.42,0.4,0.3,0.2,0.24
marble=(--stripes 2.5 --amplitude 0.25 --frequency 4 --axis 1,0.4,0 --octaves auto)
"$bin/bake-marble" --surface revolution --profile $profile --height 1.6 "${marble[@]}" \
  -r 512x256 -o "$out/marble_vase_uv.png" --report "$out/marble_vase_uv.json" -q

# Front view: the visible half of the same surface, with UVs = orthographic projection.
python3 - "$profile" > "$out/vase_front.obj" <<'PY'
import math, sys
r = [float(v) for v in sys.argv[1].split(",")]
def radius(t):  # Catmull-Rom through equally spaced radii, reflected ends (as parvo's)
    n = len(r); x = min(max(t, 0.0), 1.0) * (n - 1); i = min(int(x), n - 2); u = x - i
    at = lambda k: 2 * r[0] - r[1] if k < 0 else (2 * r[-1] - r[-2] if k >= n else r[k])
    p0, p1, p2, p3 = at(i - 1), at(i), at(i + 1), at(i + 2)
    return 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u
                  + (3 * p1 - p0 - 3 * p2 + p3) * u ** 3)
rows, cols, h, half = 160, 96, 1.6, 0.9
for i in range(rows + 1):
    t = i / rows; y = h * (0.5 - t); rad = max(radius(t), 0.0)
    for j in range(cols + 1):
        phi = math.pi * j / cols; x, z = rad * math.cos(phi), rad * math.sin(phi)
        print(f"v {x:.6f} {y:.6f} {z:.6f}\nvt {(x + half) / (2 * half):.6f} {(y + half) / (2 * half):.6f}")
for i in range(rows):
    for j in range(cols):
        a = i * (cols + 1) + j + 1; b = a + 1; c = a + cols + 1; d = c + 1
        print(f"f {a}/{a} {c}/{c} {b}/{b}\nf {b}/{b} {c}/{c} {d}/{d}")
PY
"$bin/bake-marble" --mesh "$out/vase_front.obj" --padding 0 "${marble[@]}" -r 384 \
  -o "$out/marble_vase_front.png" --report "$out/marble_vase_front.json" -q

# A marble block: OpenVDB colour grid and 8-bit slices; wood rings around z.
"$bin/bake-marble" -r 64x64x64 -o "$out/marble_block.vdb" -q
"$bin/bake-marble" -r 64x64x8 --size 1,1,0.125 -o "$out/marble_block_%02d.png" -q
"$bin/bake-noise" --pattern wood --ramp wood --axis 0,0.2,1 --axis-point 0.5,0.5,0 --stripes 9 \
  --amplitude 0.04 --frequency 3 --octaves 3 -r 256 -o "$out/wood.png" -q
echo "solid: $(ls "$out" | wc -l) files in $out" >&2

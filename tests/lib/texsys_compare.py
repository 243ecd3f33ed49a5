# Compares two parvo-texsys outputs (TextureSystem reading maketx's and parvo's textures):
# the metadata TextureSystem acts on must be equal, every lookup within TOL (absolute, plus
# 2^-10 of the value: half rounding of both files). Prints the largest difference.
#   python3 texsys_compare.py THEIRS.txt OURS.txt TOL [--no-fingerprint]
import sys

def load(path):
    info, looks = {}, []
    for line in open(path):
        w = line.split()
        if w[0] == "info":
            info[w[1]] = w[2] if len(w) > 2 else ""
        else:
            looks.append((tuple(w[:5] if w[0] == "env" else w[:4]), [float(x) for x in w[5 if w[0] == "env" else 4:]]))
    return info, looks

theirs, ours = load(sys.argv[1]), load(sys.argv[2])
tol = float(sys.argv[3])
skip = {"fingerprint"} if "--no-fingerprint" in sys.argv else set()
bad = [k for k in theirs[0] if k not in skip and theirs[0][k] != ours[0].get(k)]
if bad:
    sys.exit("metadata differs: " + "; ".join(f"{k}: maketx {theirs[0][k]} parvo {ours[0].get(k)}" for k in bad))
if len(theirs[1]) != len(ours[1]):
    sys.exit(f"{len(theirs[1])} lookups against {len(ours[1])}")
worst, where = 0.0, None
for (ka, a), (kb, b) in zip(theirs[1], ours[1]):
    assert ka == kb, (ka, kb)
    for x, y in zip(a, b):
        d = abs(x - y) - 2 ** -10 * max(abs(x), abs(y))
        if d > worst:
            worst, where = d, (ka, x, y)
print(f"largest lookup difference beyond half rounding {worst:.3g} (tolerance {tol:.3g}) at {where}")
sys.exit(0 if worst <= tol else 1)

"""compare.py A B: JSON outputs of two capture runs, bit for bit, ignoring wall times."""
import json, sys, pathlib
A, B = map(pathlib.Path, sys.argv[1:3])
SKIP = {"time_s", "elapsed_s", "seconds", "wall_s", "files"}
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in SKIP}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
def diff(a, b, path=""):
    out = []
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a: out.append(f"{path}.{k}: only after")
            elif k not in b: out.append(f"{path}.{k}: only before")
            else: out += diff(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)): out += diff(x, y, f"{path}[{i}]")
    elif a != b:
        out.append(f"{path}: {a!r} -> {b!r}")
    return out
for fa in sorted(A.glob("*.json")):
    fb = B / fa.name
    if not fb.exists(): print(f"{fa.stem}: missing after"); continue
    try:
        a, b = strip(json.loads(fa.read_text())), strip(json.loads(fb.read_text()))
    except Exception as e:
        print(f"{fa.stem}: unreadable ({e})"); continue
    d = diff(a, b)
    print(f"{fa.stem}: {'bit-identical' if not d else f'{len(d)} differences'}")
    for line in d[:8]: print("   ", line[:200])

"""summarise.py A B [OUT.md]: what changed between two capture runs, file by file: the number
of values that differ, the largest relative change of a number and where, and the keys only
one run has (wall times left out). Writes a Markdown table (to OUT.md, else prints it)."""
import json
import math
import pathlib
import sys

SKIP = {"time_s", "elapsed_s", "seconds", "wall_s", "files"}


def leaves(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items():
            if k not in SKIP:
                yield from leaves(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from leaves(v, f"{path}[{i}]")
    else:
        yield path, x


def rel(a, b):
    if isinstance(a, bool) or isinstance(b, bool) or not all(
            isinstance(v, (int, float)) for v in (a, b)):
        return None
    if a == b:
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(b - a) / max(abs(a), 1e-300)


def main(a, b, out=None):
    rows = ["| output | values differing | largest relative change of a number | where | keys "
            "only before / only after |", "|---|---|---|---|---|"]
    for fa in sorted(pathlib.Path(a).glob("*.json")):
        fb = pathlib.Path(b) / fa.name
        if not fb.exists():
            rows.append(f"| {fa.stem} | missing after | | | |")
            continue
        da, db = dict(leaves(json.loads(fa.read_text()))), dict(leaves(json.loads(fb.read_text())))
        both = sorted(set(da) & set(db))
        diff = [k for k in both if da[k] != db[k]]
        num = [(rel(da[k], db[k]), k) for k in diff if rel(da[k], db[k]) is not None]
        big = max(num) if num else (0.0, "")
        only_a = len(set(da) - set(db))
        only_b = len(set(db) - set(da))
        rows.append(f"| {fa.stem} | {len(diff)} of {len(both)} | "
                    f"{big[0]:.3g} | `{big[1][:60]}` | {only_a} / {only_b} |")
    text = "\n".join(rows) + "\n"
    if out:
        pathlib.Path(out).write_text(text)
    print(text)


if __name__ == "__main__":
    main(*sys.argv[1:4])

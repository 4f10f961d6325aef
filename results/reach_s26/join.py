"""python join.py PHANTOM COND CONFIG_DIR : the Table I episodes of CONFIG_DIR (seed sets' robustness_episodes.csv)
joined with paths.py's lines (paths_PHANTOM_COND.txt): success by how far the target went from the middle of the
placement region (world (330, 0) mm), and by its largest |y|."""
import csv, glob, re, sys
phantom, cond, cdir = sys.argv[1], sys.argv[2], sys.argv[3]
here = __file__.rsplit("/", 1)[0]
paths = {}
for line in open(f"{here}/paths_{phantom}_{cond}.txt"):
    m = re.match(r"(\d+) rest=\((-?\d+),(-?\d+)\) max_off=([\d.]+) tx=\[(-?\d+),(-?\d+)\] ty=\[(-?\d+),(-?\d+)\]", line)
    if m:
        s, rx, ry, mo, x0, x1, y0, y1 = (float(v) for v in m.groups())
        paths[int(s)] = dict(rest=(rx, ry), max_off=mo, x=(x0, x1), y=(y0, y1), ymax=max(abs(y0), abs(y1)),
                             xfar=max(abs(x0 - 330), abs(x1 - 330)))
rows = []
for f in sorted(glob.glob(f"{cdir}/seed*/robustness_episodes.csv")):
    for r in csv.DictReader(open(f)):
        if r["phantom"] == phantom and r["condition"] == cond and r["method"] == "ours" and int(r["seed"]) in paths:
            rows.append((int(r["seed"]), r["success"] == "True", r["safety_violation"], paths[int(r["seed"])]))
print(f"{phantom} {cond}: {len(rows)} episodes of {cdir}, {sum(ok for _, ok, _, _ in rows)} imaged")
for key, edges in (("ymax", (0, 60, 80, 100, 120, 200)), ("xfar", (0, 40, 60, 80, 200)), ("max_off", (0, 30, 40, 50, 100))):
    print(f"  by {key} (mm):", "  ".join(
        f"[{lo},{hi}): {sum(ok for _, ok, _, p in rows if lo <= p[key] < hi)}/{sum(1 for _, _, _, p in rows if lo <= p[key] < hi)}"
        for lo, hi in zip(edges, edges[1:])))

"""python results/rate_s26/tuning/summary.py [DIR] : every block of batch.sh (DIR/episodes/*.json; DIR defaults to this
folder, results/motion2_s27/tuning is another), imaged per mode and cell, and each failure's seed, safety stop and
final offset (mm)."""
import collections, glob, json, os, sys
here = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
cells = collections.defaultdict(list)
for f in sorted(glob.glob(f"{here}/episodes/*.json")):
    tag, phantom, cond, _ = os.path.basename(f)[:-5].split("_")
    cells[(tag or "base", phantom, cond)] += json.load(open(f))
for (tag, phantom, cond), rs in sorted(cells.items()):
    fails = [f"{r['seed']} {r['safety_violation'] or 'time-out'} {r['final_offset_mm']:.1f}" for r in rs if not r["success"]]
    print(f"{tag:9s} {phantom} {cond:18s} {sum(r['success'] for r in rs)} / {len(rs)}   failures: {'; '.join(fails)}")

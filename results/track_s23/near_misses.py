"""Session 23: where phantom 2's time-outs within 10 mm of the target ended, along the probe's array and
across it, in the best configuration of session 22 (results/ease_s22/swept) and with the centring
(results/track_s23), seeds 5000-8000. The episodes' final probe position is in the phantom's frame
(the target at x = -20 mm, y = 0); the array lies along world x, i.e. at minus the phantom's yaw in
its frame. Run from the repository root:
python results/track_s23/near_misses.py > results/track_s23/near_misses.md"""
import csv
import math
import statistics

TARGET_MM = (-20.0, 0.0)  # phantom 2's lesion in its frame (sonobot.sim.phantoms)
RUNS = {"with the gated sweep and the eased press": "results/ease_s22/swept", "and the centring": "results/track_s23"}

for name, folder in RUNS.items():
    along, across = [], []
    for seed in (5000, 6000, 7000, 8000):
        for r in csv.DictReader(open(f"{folder}/seed{seed}/robustness_episodes.csv")):
            if r["phantom"] != "phantom2" or r["success"] == "True" or r["safety_violation"]:
                continue
            dx, dy = float(r["final_probe_x_mm"]) - TARGET_MM[0], float(r["final_probe_y_mm"]) - TARGET_MM[1]
            if math.hypot(dx, dy) > 10.0:
                continue
            yaw = math.radians(float(r["phantom_yaw_deg"]))
            ax, ay = math.cos(-yaw), math.sin(-yaw)
            along.append(abs(dx * ax + dy * ay))
            across.append(abs(-dx * ay + dy * ax))
    print(f"- {name}: {len(along)} time-outs within 10 mm on phantom 2 (all four conditions); at the end the probe sat a median "
          f"{statistics.median(along):.1f} mm off along the array and {statistics.median(across):.1f} mm across it")

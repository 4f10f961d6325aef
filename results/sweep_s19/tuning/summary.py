"""Every tuning run of this folder as a markdown table (python summary.py, from this folder)."""

import json
from pathlib import Path

print("| file | phantom | motion | interference | sweep | seeds | success | safety stops |\n|---|---|---|---|---|---|---|---|")
for path in sorted(Path(__file__).resolve().parent.glob("*.jsonl")):
    for line in path.read_text().splitlines():
        if not line.startswith("{"):
            continue
        r = json.loads(line)
        a = r["args"]
        if "stateless" in path.name or (len(a) == 6 and "tune9030" in path.name):
            sweep, seed = ("none" if float(a[3]) == 0 else f"{a[3]} N circle, {a[4]} s, episode time"), a[5]
        else:
            seed = a[6] if len(a) > 6 else "5000"
            sweep = "none" if float(a[3]) == 0 else f"{15 * float(a[3]):g} N {'circle' if a[5] == 'xy' else 'along x'}, {a[4]} s, from contact"
        print(f"| {path.name} | {a[0]} | {a[1]} | {a[2]} | {sweep} | {seed}-{int(seed) + 29} | {100 * r['success_rate']:.1f}% | {r['safety_violations']} |")

import json, sys
base={}
for f in ["h1_9000","h1_9050"]:
    for l in open(f"/work/main/results/us_search_s20/tuning/{f}.jsonl"):
        d=json.loads(l); base[d["seed"]]=d
new={}
for f in sys.argv[1:]:
    for l in open(f):
        if l.startswith("{"): d=json.loads(l); new[d["seed"]]=d
lost=[s for s in new if base[s]["success"] and not new[s]["success"]]
won=[s for s in new if not base[s]["success"] and new[s]["success"]]
fail=[s for s in new if not new[s]["success"]]
print("n",len(new),"succ",sum(d["success"] for d in new.values()),"lost",lost,"won",won)
import math
ts=[d["t"] for d in new.values() if d["success"]]; print("mean t", sum(ts)/len(ts))
for s in fail: print(s, base[s]["start"], new[s]["x"], new[s]["y"])

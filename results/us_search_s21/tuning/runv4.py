"""python runv4.py SEEDS N '{"vmax": .., "mode": .., "cfg": {SearchConfig fields}}': the prototype
search of v4.py on the spine (SEEDS a first seed with N episodes, or a comma list with N = 0)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # v4.py (in /tmp/land/ when it ran)
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import SearchConfig, searching_act
from sonobot.evaluation import run_episode


def main(make_search) -> None:
    """Run the episodes with `make_search(SearchConfig, options)` finishing the shipped policy's command."""
    pol = policy_or_shipped(None)
    env = pol.make_env(phantom="spine", terminate_on_success=True)
    first = sys.argv[1]
    seeds = [int(s) for s in first.split(",")] if "," in first else list(range(int(first), int(first) + int(sys.argv[2])))
    opts = json.loads(sys.argv[3])
    kw = opts.pop("cfg", {})
    if "amplitude_mm" in kw:
        kw["amplitude_mm"] = tuple(kw["amplitude_mm"])
    act = searching_act(pol.act, make_search(SearchConfig(**kw), opts))
    n = 0
    for s in seeds:
        r = run_episode(env, act, s)
        n += r.success
        print(json.dumps({"seed": s, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "x": r.final_probe_x_mm,
                          "y": r.final_probe_y_mm}), flush=True)
    print("TOTAL", n, len(seeds))


if __name__ == "__main__":
    from v4 import V4

    main(lambda config, opts: V4(config, **opts))

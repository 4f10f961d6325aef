"""Session 18: the ensemble of the three 30-round warm starts (run.sh: runs/ensemble3_2x_r30)
against the shipped ensemble on seeds 7000-7029 (seed7000.sh), and over all three seed sets:
the lead with the standard error of the difference and the lead per seed set, the two figures of
seed7000.sh's shipping rule. Run from the repository root:
python results/ensemble3_s17/compare7000.py > results/ensemble3_s17/compare7000.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import failure_line, lead, pooled, probe, show, table  # noqa: E402

HERE = Path("results/ensemble3_s17")

if __name__ == "__main__":
    shipped = {5000: table("results/robustness_ensemble/robustness.json"),
               6000: probe("results/ensemble_s12/mean_seed6000.json"),
               7000: table(HERE / "shipped/seed7000/robustness.json")}
    three = {seed: table(HERE / f"seed{seed}/robustness.json") for seed in shipped}
    show("Seeds 7000-7029", {"shipped ensemble": shipped[7000], "2x SR, ensemble of three 30-round": three[7000]})
    print()
    for seed in shipped:
        print(f"- seeds {seed}-{seed + 29}: shipped ensemble {pooled(shipped[seed]):.1f}%, the three {pooled(three[seed]):.1f}%, "
              f"lead {pooled(three[seed]) - pooled(shipped[seed]):+.1f} points")
    ahead, se = lead(three.values(), shipped.values())
    print(f"- all three seed sets (1440 episodes each): shipped ensemble {pooled(*shipped.values()):.1f}%, "
          f"the three {pooled(*three.values()):.1f}%, lead {ahead:+.1f} points, standard error of the difference "
          f"{se:.1f} ({ahead / se:.1f} standard errors)")
    behind = [seed for seed in shipped if pooled(three[seed]) < pooled(shipped[seed])]
    print(f"- seed sets where the three are behind: {', '.join(map(str, behind)) or 'none'}")
    print(f"- shipping rule (lead >= 2 standard errors, behind on none): {'met' if ahead >= 2 * se and not behind else 'not met'}")
    for name, folder in (("shipped ensemble", HERE / "shipped"), ("the three", HERE)):
        print(f"- {name}, failures on seeds 7000-7029: " + failure_line(folder / "seed7000" / "robustness_episodes.csv"))

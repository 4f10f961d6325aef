"""Session 18: the ensemble of the three 30-round warm starts (run.sh: runs/ensemble3_2x_r30)
against the shipped ensemble on seeds 7000-7029 (seed7000.sh), and over all three seed sets:
the lead with the standard error of the difference and the lead per seed set, the two figures of
seed7000.sh's shipping rule. Run from the repository root:
python results/ensemble3_s17/compare7000.py > results/ensemble3_s17/compare7000.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import failure_line, print_shipping_rule, probe, show, table  # noqa: E402

HERE = Path("results/ensemble3_s17")

if __name__ == "__main__":
    shipped = {5000: table("results/robustness_ensemble/robustness.json"),
               6000: probe("results/ensemble_s12/mean_seed6000.json"),
               7000: table(HERE / "shipped/seed7000/robustness.json")}
    three = {seed: table(HERE / f"seed{seed}/robustness.json") for seed in shipped}
    show("Seeds 7000-7029", {"shipped ensemble": shipped[7000], "2x SR, ensemble of three 30-round": three[7000]})
    print()
    print_shipping_rule(shipped, three, "shipped ensemble", "the three", "the three are")
    for name, folder in (("shipped ensemble", HERE / "shipped"), ("the three", HERE)):
        print(f"- {name}, failures on seeds 7000-7029: " + failure_line(folder / "seed7000" / "robustness_episodes.csv"))

"""Session 35: a third fresh seed set, 13000, for the best configuration by the rules ("across") and the depth-camera
baseline, under no rule: how the current Table I (results/fresh_s33/table1.md, seeds 11000 and 12000) and the weakest
cells' pooled rates stand on seeds no configuration had run on. Prints Table I on seeds 13000 alone (30 trials per cell),
then on 11000-13000 pooled (90 trials per cell), then "across"'s every cell pooled over all its eight seed sets on
motion v2 with the chance that a Table I of 30 trials per cell has every cell at or above 90% (the model of
results/fresh_s33/compare.py), and its failures per cell.

Made by (side by side, about 25 min here):
    OUT=results/fresh_s35 results/fresh_s33/run.sh across 13000
    OUT=results/fresh_s35 results/fresh_s33/run.sh baseline 13000
Then, from the repository root: python results/fresh_s35/check.py > results/fresh_s35/check.md"""

import importlib.util
from pathlib import Path

HERE, FRESH, SEED = Path("results/fresh_s35"), Path("results/fresh_s33"), 13000


def load(name: str, path: Path):
    """The script at `path` as a module called `name`."""
    spec = importlib.util.spec_from_file_location(name, path.resolve())
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


table1 = load("fresh_s33_table1", FRESH / "table1.py")
compare = load("fresh_s33_compare", FRESH / "compare.py")


def folders(config: str) -> dict:
    """{seed: folder} of `config`'s Table I's on the fresh sets 11000 and 12000 and on SEED."""
    return {**{s: FRESH / config for s in table1.SEEDS}, SEED: HERE / config}


def main() -> None:
    alone = {m: table1.pooled(m, {SEED: HERE / c}) for m, c in (("ours", "across"), ("baseline", "baseline"))}
    print("\n".join(table1.table(alone["ours"], alone["baseline"], f"{SEED}-{SEED + 29}")[0]))
    fresh = {m: table1.pooled(m, folders(c)) for m, c in (("ours", "across"), ("baseline", "baseline"))}
    print()
    print("\n".join(table1.table(fresh["ours"], fresh["baseline"], "11000-11029, 12000-12029 and 13000-13029")[0]))
    compare.FOLDERS[compare.ACROSS] = {**compare.FOLDERS[compare.ACROSS], SEED: HERE / "across"}
    print(f"\n{compare.ACROSS}, every cell pooled over all its seed sets (motion v2):")
    compare.print_every_cell_chance(compare.surface.swept, [compare.ACROSS])
    print("\nIts failures over all its seed sets, per cell:")
    compare.print_cell_failures(compare.ACROSS)


if __name__ == "__main__":
    main()

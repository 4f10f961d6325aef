"""python runmod.py SEEDS N '{"cfg": {SearchConfig fields}}': runv4.py with the module's search
(sonobot.agents.search.USSearch) instead of the prototype."""
from runv4 import main

from sonobot.agents.search import USSearch

if __name__ == "__main__":
    main(lambda config, opts: USSearch(config))

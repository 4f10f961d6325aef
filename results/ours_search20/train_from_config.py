"""Train a run afresh from a saved config.json (session 11's rebuild)."""
import json
import sys

from sonobot.agents.train import config_from_dict, train

if __name__ == "__main__":
    train(config_from_dict(json.load(open(sys.argv[1]))), progress=False)

# sonobot: `make demo` (set up and run the main job), `make test` (set up and run the suite).
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
EXTRAS := $(VENV)/.installed-extras

.PHONY: demo test setup clean

# the package alone: what `make demo` needs
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	# the CPU wheel of torch lies on disk; pin it before anything can pull a CUDA build
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e .
	touch $(STAMP)

# the test runner and the optional extras the suite covers (the real robot, Ray)
$(EXTRAS): $(STAMP)
	$(PY) -m pip install --quiet -e ".[test,real,ray]"
	touch $(EXTRAS)

setup: $(EXTRAS)

demo: $(STAMP)
	$(VENV)/bin/sonobot demo

test: $(EXTRAS)
	$(PY) -m pytest -q -m "not expensive"

clean:
	rm -rf $(VENV) build src/*.egg-info

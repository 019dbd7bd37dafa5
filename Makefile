# The two commands of the README. Each bootstraps the virtual environment it needs and is idempotent.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

WEB := src/cgalab/viewer/web
BUNDLE := src/cgalab/viewer/static/app.js

.PHONY: demo test docs lint bench clean chromium

$(STAMP): pyproject.toml requirements.lock
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -c requirements.lock -e '.[dev]'
	touch $(STAMP)

# The viewer's page: npm packages pinned by package-lock.json, bundled by esbuild (build output, not committed).
$(WEB)/node_modules/.installed: $(WEB)/package.json $(WEB)/package-lock.json
	cd $(WEB) && npm ci --no-audit --no-fund --loglevel=error
	touch $@

# The editor's highlighted built-in names, generated from cgalab.clu.builtins's tables (build output, not committed).
NAMES := $(WEB)/src/names.json
$(NAMES): $(STAMP) src/cgalab/viewer/names.py $(wildcard src/cgalab/clu/builtins*.py) src/cgalab/clu/events.py
	$(PY) -m cgalab.viewer.names $@

$(BUNDLE): $(WEB)/node_modules/.installed $(NAMES) $(wildcard $(WEB)/src/*.js)
	cd $(WEB) && npm run --silent build

# Debian's Chromium for the browser tests (Playwright drives it; no browser download).
chromium:
	@command -v chromium >/dev/null 2>&1 || { \
	  sudo=$$([ "$$(id -u)" = 0 ] || echo sudo); \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get update -q >/dev/null && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -q chromium >/dev/null || \
	  echo "make: could not install Debian's chromium; the browser tests will be skipped" >&2; }

# The worked examples, then the thesis's ch. 7 on a real robot: the iiwa's hand follows a dragged target through
# the closed-form IK (chain.solve_all), with a swivel slider, its feasible arcs and a branch selector; it starts
# bent, the hand pointing down in front of it (the middle of its ranges is the stretched, singular pose).
demo: $(STAMP) $(BUNDLE)
	$(VENV)/bin/cgalab demo
	$(VENV)/bin/cgalab view --robot examples/robots/iiwa14.urdf --home 0,0.6,0,-1.5,0,1.05,0

# (on two workers, pytest-xdist: 7.5 min instead of 13 on the 2-core CI machine)
test: $(STAMP) $(BUNDLE) chromium docs lint
	$(PY) -m pytest -n 2 src tests

# The habits of issue 19: ruff's lint on the code (tests, benchmarks and the docs' scripts too), ruff's format on
# src/ and mypy on src/cgalab (pyproject.toml configures all three).
lint: $(STAMP)
	$(PY) -m ruff check src tests benchmarks docs/*.py
	$(PY) -m ruff format --check src
	$(PY) -m mypy

# The reference site (docs/conf.py: Sphinx from the docstrings and docs/*.md), built offline into docs/_build/html
# with warnings as errors; the gallery's pictures are taken by the headless browser from examples/ (docs/gallery.py).
docs: $(STAMP) $(BUNDLE) chromium
	$(PY) -m sphinx -W --keep-going -q -j auto -b html docs docs/_build/html

bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -c requirements.lock -e '.[dev,bench]'
	$(PY) benchmarks/engine.py
	$(PY) benchmarks/cga.py
	$(PY) benchmarks/fit.py
	$(PY) benchmarks/compiler.py
	$(PY) benchmarks/arm7.py
	$(PY) benchmarks/robots.py
	$(PY) benchmarks/analytic_ik.py
	$(PY) benchmarks/clu.py
	$(PY) benchmarks/viewer.py
	$(PY) benchmarks/fuzz.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache .hypothesis $(WEB)/node_modules src/cgalab/viewer/static \
	  docs/_build docs/_api docs/_gallery docs/_mathjax $(NAMES)

# Quick start: `make demo` and `make test`. Both create .venv and install what they need.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the oldest versions pyproject.toml allows, so that its lower bounds are tested
MIN_VENV := .venv-min
MIN_STAMP := $(MIN_VENV)/.installed

.PHONY: demo test test-min lint browser node bench clean

# The report embeds the part of plotly.js it draws with (plotly-bundle/entry.js), so that the
# page opens sooner (README, "The interactive report"). Built with the machine's Node.js and npm;
# a page written without it embeds plotly's full bundle (baseplace.report.page).
BUNDLE := src/baseplace/report/plotly-partial.min.js

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

$(MIN_STAMP): pyproject.toml constraints/minimum.txt
	rm -rf $(MIN_VENV)
	$(PYTHON) -m venv $(MIN_VENV)
	$(MIN_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(MIN_VENV)/bin/python -m pip install --quiet -e '.[dev]' -c constraints/minimum.txt
	touch $(MIN_STAMP)

$(BUNDLE): plotly-bundle/package.json plotly-bundle/package-lock.json plotly-bundle/entry.js
	@command -v npm >/dev/null 2>&1 || { echo "the report's plotly.js bundle: Node.js and npm are missing (Debian: apt-get install nodejs npm)" >&2; exit 2; }
	cd plotly-bundle && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error
	cd plotly-bundle && version=$$(node -p "require('plotly.js/package.json').version") && \
	  node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=Plotly \
	    --target=es2016 --define:global=window --define:define.amd=false --alias:regl=@plotly/regl \
	    --log-level=warning --outfile=bundle.tmp.js \
	    --banner:js="/* plotly.js $$version: the traces of plotly-bundle/entry.js (MIT licence) */" && \
	  rm -f bundle.tmp.css && mv bundle.tmp.js ../$(BUNDLE)

demo: $(STAMP)
	@if command -v npm >/dev/null 2>&1; then $(MAKE) --no-print-directory $(BUNDLE); fi || true
	@[ -f $(BUNDLE) ] || echo "no partial plotly.js bundle (it needs Node.js and npm): the report embeds plotly's full bundle"
	$(BIN)/baseplace demo --out out/demo

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/mypy

# `$(call apt_install,PACKAGES,WHAT FOR)`: Debian's packages, as root or with sudo.
apt_install = if [ "$$(id -u)" = 0 ]; then SUDO=; elif command -v sudo >/dev/null 2>&1; then SUDO=sudo; \
  else echo "missing Debian's $(1) (for $(2)): run 'apt-get install $(1)' as root" >&2; exit 2; fi; \
  echo "installing Debian's $(1) for $(2)"; \
  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $(1) >/dev/null

# The report's browser tests drive Debian's Chromium through playwright, which downloads no
# browser of its own; installed here when the machine has none.
browser:
	@command -v chromium >/dev/null 2>&1 || { $(call apt_install,chromium,the browser tests); }

# Node.js and npm build the partial plotly.js bundle, which the tests check the page embeds.
node:
	@command -v npm >/dev/null 2>&1 || { $(call apt_install,nodejs npm,the report's plotly.js bundle); }

test: lint browser node
	@$(MAKE) --no-print-directory $(BUNDLE)  # after node: also under make -j
	$(BIN)/python -m pytest -q
	$(MAKE) test-min

# the oldest numba keeps its compiled kernels apart: numba keeps one cache per source file and
# version, so the two venvs would otherwise compile everything again after each other's run
test-min: $(MIN_STAMP)
	NUMBA_CACHE_DIR=$(MIN_VENV)/numba-cache $(MIN_VENV)/bin/python -m pytest -q -p no:cacheprovider

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_dynamics.py
	$(BIN)/python benchmarks/bench_search.py --jobs 2 --lookup
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_ik.py
	$(BIN)/python benchmarks/bench_urdf.py
	$(BIN)/python benchmarks/bench_cell.py
	$(BIN)/python benchmarks/bench_mesh.py
	$(BIN)/python benchmarks/bench_report.py

clean:
	rm -rf $(VENV) $(MIN_VENV) out $(BUNDLE) plotly-bundle/node_modules plotly-bundle/bundle.tmp.* .pytest_cache .mypy_cache .ruff_cache .hypothesis
	find src -name "*.nbi" -delete -o -name "*.nbc" -delete  # numba caches: a callee's edit does not renew its callers'

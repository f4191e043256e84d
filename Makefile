# The two commands of the README: `make demo` (a 5-vs-5 game with its live dashboards) and
# `make test` (the whole suite). Both set up everything on a fresh machine with Python 3.11.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test chromium bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

# Debian's chromium for the browser tests (never a browser downloaded by a test tool).
chromium:
	@if [ ! -x /usr/bin/chromium ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; \
	  else echo "chromium is missing and we are not root: browser tests will be skipped"; fi; \
	fi

demo: $(STAMP)
	$(VENV)/bin/tribots game --team-size 5

test: $(STAMP) chromium
	$(PY) -m pytest -q

bench: $(STAMP)
	$(VENV)/bin/tribots bench loop --json

clean:
	rm -rf $(VENV) build *.egg-info

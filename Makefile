# `make demo` and `make test` each set up .venv themselves; a second run does no install work.
VENV      := .venv
PY        := $(VENV)/bin/python
PIP       := $(PY) -m pip --disable-pip-version-check -q
STAMP     := $(VENV)/.mvsuite-installed
# EGL and OSMesa for headless rendering (pyrender, mujoco), usually already on the machine; Chromium
# and its WebDriver for the browser test of the leaderboard site (tests/leaderboard/test_site_browser.py);
# libusb, which open3d-cpu's library links against (a fresh Debian machine may lack it).
APT       := libegl1 libgl1 libgl1-mesa-dri libosmesa6 libusb-1.0-0 chromium chromium-driver
DEMO_DIR  ?= $(or $(MVSUITE_HOME),$(HOME)/.cache/mvsuite)/demo

.PHONY: setup demo test lint clean

setup: $(STAMP)

$(STAMP): pyproject.toml requirements/constraints.txt requirements/opengl.txt requirements/open3d.txt
	bash scripts/apt-ensure.sh $(APT)
	test -x $(PY) || python3 -m venv $(VENV)
	$(PIP) install torch==2.13.0
	$(PIP) install -c requirements/constraints.txt -e '.[all,test]'
	$(PIP) install --no-deps -r requirements/opengl.txt
	$(PIP) install --no-deps -r requirements/open3d.txt
	touch $(STAMP)

demo: setup
	bash scripts/demo.sh $(DEMO_DIR)

test: setup
	$(PY) -m pytest -q

lint: setup
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache

# AffordDex: two commands on a fresh machine.
#   make demo   set everything up (once), then run the end-to-end demo
#   make test   set everything up (once), then run the test suite
# Set-up is incremental: a re-run with nothing changed does no installing.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip
STAMPS := .stamps
SYSTEM_PACKAGES := cmake g++ make libusb-1.0-0
TEST_SYSTEM_PACKAGES := chromium  # the web viewer's browser test (headless)
PYTEST_ARGS ?=
# two pytest-xdist workers, each test file whole on one: much of the suite's time is spent waiting on ROS node
# processes; each worker's torch uses its share of the cores (test/cpu_share.py). PYTEST_WORKERS= for one process
PYTEST_WORKERS ?= -n 2 --dist loadfile

MSG_SOURCES := $(shell find msg_defs/msg msg_defs/srv msg_defs/action -type f) msg_defs/CMakeLists.txt msg_defs/package.xml msg_defs/pyproject.toml

.PHONY: demo test setup clean msgs-wheel
demo: setup
	$(VENV)/bin/afforddex demo

test: setup $(STAMPS)/test-system
	$(PY) -m pytest $(PYTEST_WORKERS) $(PYTEST_ARGS)

setup: $(STAMPS)/package

$(STAMPS)/system:
	@PYTHON=$(PYTHON) SYSTEM_PACKAGES="$(SYSTEM_PACKAGES)" sh tools/ensure_system.sh
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/test-system: $(STAMPS)/system
	@PYTHON=$(PYTHON) SYSTEM_PACKAGES="$(TEST_SYSTEM_PACKAGES)" sh tools/ensure_system.sh
	@touch $@

$(STAMPS)/venv: $(STAMPS)/system
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade "pip==26.3" "setuptools==79.0.1" "wheel==0.45.1"
	@touch $@

# Build requirements of msg_defs live in its pyproject.toml; they go into the
# venv so that both the wheel build and a colcon build can use them.
$(STAMPS)/build-deps: $(STAMPS)/venv msg_defs/pyproject.toml
	$(PIP) install -q $$($(PY) tools/build_requirements.py msg_defs/pyproject.toml)
	@touch $@

$(STAMPS)/msgs: $(STAMPS)/build-deps $(MSG_SOURCES)
	@echo "building afforddex_msgs (msg_defs) as a wheel"
	@start=$$(date +%s); \
	$(PIP) wheel -q --no-deps --no-build-isolation -w $(STAMPS)/wheels ./msg_defs && \
	$(PIP) install -q --no-deps --force-reinstall $(STAMPS)/wheels/afforddex_msgs-*.whl && \
	echo "afforddex_msgs wheel built and installed in $$(( $$(date +%s) - start )) s"
	@touch $@

$(STAMPS)/package: $(STAMPS)/msgs setup.py setup.cfg package.xml requirements/ros-jazzy.txt
	$(PIP) install -q -r requirements/ros-jazzy.txt "torch==2.13.0"
	# fpsample has no wheel for every CPython: built from source here, it needs pybind11's CMake files
	# in the venv (the install below builds without isolation)
	$(PIP) install -q "pybind11==3.0.1"
	$(PIP) install -q -e ".[test]" --no-build-isolation
	@touch $@

msgs-wheel: $(STAMPS)/build-deps
	@rm -f $(STAMPS)/msgs && $(MAKE) --no-print-directory $(STAMPS)/msgs

clean:
	rm -rf $(VENV) $(STAMPS) msg_defs/build build install log *.egg-info

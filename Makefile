# Two commands for a fresh machine: `make demo` (the main job) and `make test`.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test test-all bench venv clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py package.xml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

demo: $(STAMP)
	env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE MUJOCO_GL=$${MUJOCO_GL:-egl} $(VENV)/bin/nao_scenario demo --runs-dir runs --video

# `make test` leaves out the slow graph tests (marker `graph`, nodes as processes) unless CI is
# set (.ci/run sets it) or NAO_WALK_ALL_TESTS=1; `make test-all` runs everything.
TEST_SELECT := $(if $(or $(CI),$(NAO_WALK_ALL_TESTS)),,-m "not graph")

test: $(STAMP)
	@$(if $(TEST_SELECT),echo 'make test: graph tests skipped (make test-all or CI=true make test runs them)',true)
	env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE MUJOCO_GL=$${MUJOCO_GL:-egl} $(PY) -m pytest -q test $(TEST_SELECT)

test-all: $(STAMP)
	env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE MUJOCO_GL=$${MUJOCO_GL:-egl} $(PY) -m pytest -q test

bench: $(STAMP)
	for b in bench/*.py; do env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) build *.egg-info

# Every target builds .venv on first use, so a fresh clone needs no other step. `make demo` and
# `make ui` need only the package (CORE); the rest also the test tools and Ray (STAMP).
PY      := .venv/bin/python
CORE    := .venv/.installed-core
STAMP   := .venv/.installed
export MLFLOW_TRACKING_URI ?= sqlite:///$(CURDIR)/mlflow.db

.PHONY: test test-fast demo lint format ui sweep dashboard bench reproduce-table6_wallclock clean-venv \
	data-locomotion example-plugin

# One `reproduce-<suite>` target per suite file (tiers.yaml holds defaults, not a suite).
SUITES    := $(filter-out tiers,$(basename $(notdir $(wildcard suites/*.yaml))))
REPRODUCE := $(addprefix reproduce-,$(SUITES))
.PHONY: $(REPRODUCE)

$(CORE): pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	# The CPU wheel on disk; a bare `torch` requirement would pull a multi-GB CUDA build.
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e .
	touch $(CORE)

$(STAMP): $(CORE)
	$(PY) -m pip install -q -e '.[dev,ray]'
	touch $(STAMP)

# `make test` runs every test (CI and the README run it); `make test-fast` leaves out those marked
# `slow` (end-to-end runs, subprocesses, Ray, sweeps, report renders; pyproject's markers), for
# the edit loop, in the same TEST_WORKERS processes. Run `make test` before pushing.
# `make test` runs TEST_WORKERS pytest processes (pytest-xdist), one per core of the 2-core machine
# the README times it on (more cores: `make test TEST_WORKERS=8`). `loadgroup`: a free worker takes
# the next test, except that the tests sharing a module's fixture (a trained model, a generated
# dataset) go to one worker together, which builds it once (tests/conftest.py marks them).
TEST_WORKERS ?= 2
test: $(STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadgroup

test-fast: $(STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadgroup -m "not slow"

demo: $(CORE)
	$(PY) -m hdbench.cli demo

lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .

format: $(STAMP)
	$(PY) -m ruff format .
	$(PY) -m ruff check --fix .

bench: $(STAMP)
	$(PY) bench/unet.py

# Run (resumable: rerun to continue) and report one suite, e.g. `make reproduce-table1_maze2d`.
# `make reproduce-table2_kitchen` (Table 2's kitchen rows) needs Minari's D4RL human
# demonstrations first: `minari download D4RL/kitchen/partial-v2`, then `.../mixed-v2` (network,
# minari[hf]); without them the run stops at validation naming the missing id.
$(REPRODUCE): reproduce-%: $(STAMP)
	$(PY) -m hdbench.cli run suites/$*.yaml
	$(PY) -m hdbench.cli report suites/$*.yaml

# Table 6 (wall-clock): the benchmark at both recipes, then the report beside the paper's values
# and table6_latency's scores (run `make reproduce-table6_latency` for those). ~10 min of runs on
# 2 cores (2026-12-24: 205 + 187 + 66 + 126 s), each waiting first for a 1-minute load under 0.3
# (up to 15 min): stop other jobs first, they inflate the seconds.
reproduce-table6_wallclock: $(STAMP)
	$(PY) bench/wallclock.py --wait-load 0.3 --tier paper --parallel-levels --repeats 3 --train-updates 5
	$(PY) bench/wallclock.py --wait-load 0.3 --tier cpu --parallel-levels --sample-steps 0 16 16/4 8 --repeats 7 --train-updates 20
	$(PY) bench/wallclock.py --wait-load 0.3 --tier cpu --threads 1 --no-train --sample-steps 0 16 16/4 --repeats 5
	$(PY) bench/wallclock.py --wait-load 0.3 --tier cpu --parallel-levels --hd-set 'dim_mults=[1,2,4]' --envs umaze medium large --sample-steps 0 16 16/4 --repeats 7 --train-updates 20
	$(PY) -m hdbench.cli report table6_wallclock

# Gym-MuJoCo data on a new machine: `make -j2 data-locomotion` (one robot per job, as many jobs
# as cores; at the cpu tier ~1 h of SAC per robot, then 1-3 min per level). Each robot's SAC run
# on one thread (a killed one resumes exactly), then its five levels; then the dataset table,
# which lists every dataset whose content differs from its committed row: a suite's cells stored
# on the old content refuse the new one (a run says so before it trains).
# The committed CrossQ medium / medium-replay levels alone, in minutes rather than hours:
# `hdbench data rebuild <robot>-medium-replay` (docs/data.md); `data generate` and a suite's
# cells do the same by themselves where the robot's whole run is not on the machine.
ROBOTS := hopper walker2d halfcheetah
LEVELS := medium medium-replay medium-expert expert random
TIER   ?= cpu
# LEARNER=crossq: the data at D4RL's levels (docs/data.md); unset: SAC, the committed cells' data.
LEARNER ?=
DATA_ROBOTS := $(addprefix data-,$(ROBOTS))
.PHONY: $(DATA_ROBOTS)
$(DATA_ROBOTS): data-%: $(STAMP)
	for level in $(LEVELS); do \
	  OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 $(PY) -m hdbench.cli data generate $*-$$level --tier $(TIER) $(if $(LEARNER),--learner $(LEARNER)) || exit 1; \
	done

data-locomotion: $(DATA_ROBOTS)
	$(PY) -m hdbench.cli data refs --family locomotion --tier $(TIER) --csv results/datasets/locomotion-$(TIER)-s0.csv

# Optuna over a suite's `sweep:` space. The default (sweep_smoke) finishes in about a minute;
# the paper's K x kernel study is `make sweep SUITE=table7_k_maze TRIALS=8` (hours).
SUITE  ?= sweep_smoke
sweep: $(STAMP)
	$(PY) -m hdbench.cli sweep suites/$(SUITE).yaml $(if $(TRIALS),--trials $(TRIALS))

# Optuna's dashboard over the sweeps' study store (installed into .venv on first use).
dashboard: $(STAMP)
	test -x .venv/bin/optuna-dashboard || $(PY) -m pip install -q optuna-dashboard
	.venv/bin/optuna-dashboard sqlite:///$(CURDIR)/optuna.db --host 127.0.0.1 --port 8080

# One worker and no job runner (`hdbench ui`): 2 processes instead of 12; it prints each
# suite's runs-table URL.
ui: $(CORE)
	$(PY) -m hdbench.cli ui

clean-venv:
	rm -rf .venv

# The plugin example (README "Benchmark your own planner"): install examples/hdbench-ddim-diffuser
# into .venv, run its suite (DDIM Diffuser beside Diffuser and HD, smoke tier) and render its
# report into reports/example_plugin/ (git-ignored, as the demo's: smoke numbers are not results).
example-plugin: $(CORE)
	$(PY) -m pip install -q -e examples/hdbench-ddim-diffuser
	$(PY) -m hdbench.cli run examples/hdbench-ddim-diffuser/suite.yaml --yes
	$(PY) -m hdbench.cli report examples/hdbench-ddim-diffuser/suite.yaml

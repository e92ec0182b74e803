# MIRACLE pipeline. `make demo` runs everything on the embedded (simulated) default data; `make test` runs all tests.
# Point targets at your own data with RAW=, DATASET=, RUN=, POLICY=, GO1=, BUNDLE=, KEY=.
SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV       ?= .venv
PY         := $(VENV)/bin/python
MIRACLE    := $(VENV)/bin/miracle
STAMP      := $(VENV)/.setup-stamp
RAY_STAMP  := $(VENV)/.ray-stamp
TORCH_SPEC ?= torch==2.13.0
# Debian's headless Chromium: `miracle collect --bots` and its tests drive it (installed by setup when missing).
CHROMIUM   ?= /usr/bin/chromium

OUT          ?= out
DEFAULT_RAW  := $(OUT)/raw
RAW          ?= $(DEFAULT_RAW)
TRUTH        ?= $(OUT)/truth/ground_truth.json
DATASET      ?= $(OUT)/dataset
RUN          ?= $(OUT)/run
POLICY       ?= $(OUT)/policy
GO1          ?= $(OUT)/go1
BUNDLE       ?= $(OUT)/bundle
SWEEP        ?= $(OUT)/sweep
KEY          ?= $(OUT)/secrets/pseudonym.key
PARTICIPANTS ?= 15
SEED         ?= 0
EXECUTOR     ?= local
WORKERS      ?= 2
FORMAT       ?= mcap
SCENARIOS    ?=
# The training sweep's grid (`miracle sweep --help`): each run a cross-validated `miracle train` (its defaults
# unless the grid sets them). Default: 3 runs, the sightings reward, the circle-fit ablation and the paper's cue-blind
# position features.
GRID         ?= tiers=3;features=sightings,circle,position
MENAGERIE_ROOT ?=
export MENAGERIE_ROOT

# Ground truth is only known for simulated data: pass it when RAW is the default simulated study.
TRUTH_ARG = $(if $(filter $(DEFAULT_RAW),$(RAW)),--truth $(TRUTH))
# ... and the simulator's marker (seed and settings), which the bundle's card states.
SIMULATION_MARKER = $(DEFAULT_RAW)/.miracle-simulate.json
SIMULATION_ARG = $(if $(filter $(DEFAULT_RAW),$(RAW)),$$(test -f $(SIMULATION_MARKER) && echo --simulation $(SIMULATION_MARKER)))
# A missing key is an error in `miracle ingest`; the Makefile asks for a new one only on the very first run.
KEY_ARG = --key $(KEY) $(if $(wildcard $(KEY)),,--new-key)

.PHONY: drive validate-go1-dds help setup chromium collect demo simulate ingest verify tiers train evaluate study study-demo results results-check export validate-go1 handoff sweep test lint format bench soak clean

help:  ## list the targets
	@grep -E '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-14s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "$(TORCH_SPEC)"
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

setup: $(STAMP) chromium  ## create .venv and install the project with its test extras (and Chromium)

# Idempotent: does nothing when Chromium is there; otherwise apt-get (as root, or through sudo).
chromium:  ## install Debian's chromium if it is missing (for miracle collect --bots and its tests)
	@test -x $(CHROMIUM) || { echo "installing Debian's chromium (apt-get)"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium >/dev/null; }
	@test -x $(CHROMIUM) || { echo "chromium: $(CHROMIUM) still missing; install Debian's chromium"; exit 1; }

# The optional Ray extra (pyarrow-free: plain `ray`, no ray[data]/[tune]); needed by EXECUTOR=ray and the Ray tests.
$(RAY_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e ".[ray]"
	touch $(RAY_STAMP)

RAY_IF_NEEDED = $(if $(filter ray,$(EXECUTOR)),$(RAY_STAMP))

# `make demo` trains on a budget that fits 2 cores (3 folds, at most 4 epochs per curriculum stage, BC at most 30);
# `make train` alone uses `miracle train`'s defaults (5 folds, 12 epochs per stage). TRAIN_ARGS overrides either.
DEMO_TRAIN_ARGS ?= --folds 3 --epochs 4 --bc-epochs 30
TRAIN_ARGS   ?=
# demo's Go1 part: the 24 hidden-goal rooms (the headline) whole, 6 static-light rooms, and 8 human trials run
# by the policy and the rules only (docs/GO1.md); `make validate-go1` alone runs the full suite. GO1_ARGS overrides.
DEMO_GO1_ARGS ?= --suite-size 6 --human-trials 8 --human-baselines chase,running_mean,circle_fit --chance-timeout 30
GO1_ARGS     ?=
demo: $(STAMP)  ## the whole pipeline on the embedded default data
	$(MAKE) --no-print-directory ingest
	$(MAKE) --no-print-directory train TRAIN_ARGS='$(or $(TRAIN_ARGS),$(DEMO_TRAIN_ARGS))'
	$(MAKE) --no-print-directory export validate-go1 handoff GO1_ARGS='$(or $(GO1_ARGS),$(DEMO_GO1_ARGS))'

$(DEFAULT_RAW)/.simulated: $(STAMP)
	$(MIRACLE) simulate --out $(DEFAULT_RAW) --truth-out $(TRUTH) --participants $(PARTICIPANTS) --seed $(SEED)
	touch $@

simulate: $(DEFAULT_RAW)/.simulated  ## write the simulated default study in DeFINE's format (out/raw)

COLLECT ?= $(OUT)/collected
BOTS    ?= 0
collect: $(STAMP) chromium  ## DeFINE's task as a browser game -> COLLECT (BOTS=N: N simulated players, then exit)
	$(MIRACLE) collect --out $(COLLECT) $(if $(filter-out 0,$(BOTS)),--bots $(BOTS))

ingest: $(STAMP) $(RAY_IF_NEEDED) $(if $(filter $(DEFAULT_RAW),$(RAW)),$(DEFAULT_RAW)/.simulated)  ## raw DeFINE logs -> anonymised MCAP episodes
	$(MIRACLE) ingest $(RAW) --out $(DATASET) $(KEY_ARG) $(TRUTH_ARG) --executor $(EXECUTOR) --workers $(WORKERS)

verify: $(STAMP)  ## re-hash and re-validate a dataset or bundle
	$(MIRACLE) verify $(DATASET)

tiers: $(STAMP)  ## assign curriculum tiers by trial index
	$(MIRACLE) tiers $(DATASET)

train: $(STAMP)  ## deep MaxEnt IRL per curriculum tier
	@test -f $(DATASET)/manifest.json || $(MAKE) --no-print-directory ingest
	$(MIRACLE) tiers $(DATASET)
	$(MIRACLE) train $(DATASET) --out $(RUN) $(TRAIN_ARGS)

# The study (issue 17): simulated populations x CV repeats x folds x models -> STUDY/summary.json, report.html.
# `make study` is the full study; `make study-demo` the reduced one `make demo` can run (two populations,
# fewer people, one repeat, fewer epochs: the same code, a smaller sample). REAL: a real DeFINE folder
# scored by every population's run.
STUDY        ?= $(OUT)/study
REAL         ?= ../shared/define-sample
STUDY_ARGS   ?=
REAL_ARG      = $(if $(wildcard $(REAL)/StreamingAssets),--real $(REAL))
study: $(STAMP) $(RAY_IF_NEEDED)  ## the whole study (populations x repeats x folds x models) -> STUDY/summary.json, report.html
	$(MIRACLE) study --out $(STUDY) --seed $(SEED) --executor $(EXECUTOR) --workers $(WORKERS) $(REAL_ARG) $(STUDY_ARGS)

study-demo: $(STAMP)  ## the reduced study for make demo (centre and mixed, 6 people, 1 repeat of 3 folds) -> STUDY/demo
	$(MIRACLE) study --out $(STUDY)/demo --seed $(SEED) --populations centre,mixed --participants 6 \
	  --trials 6 --repeats 1 --folds 3 --epochs 2 --bc-epochs 10 --executor $(EXECUTOR) --workers $(WORKERS) \
	  $(STUDY_ARGS)

results: $(STAMP)  ## regenerate README.md's result tables (between its results markers) from OUT's runs' JSON
	$(MIRACLE) results --readme README.md --out $(OUT)

results-check: $(STAMP)  ## fail when README.md's result tables differ from OUT's runs' JSON
	$(MIRACLE) results --readme README.md --out $(OUT) --check

EVALUATE     ?= $(OUT)/evaluate
evaluate: $(STAMP)  ## longer evaluation: every curriculum order x fold, and the oracle row (given the circle centre)
	@test -f $(DATASET)/manifest.json || $(MAKE) --no-print-directory ingest
	$(MIRACLE) tiers $(DATASET)
	$(MIRACLE) train $(DATASET) --out $(EVALUATE)/ablation --ablation
	$(MIRACLE) train $(DATASET) --out $(EVALUATE)/centre --features circle --stimulus centre

export: $(STAMP)  ## export the versioned policy artifact
	$(MIRACLE) export $(RUN) --out $(POLICY)

validate-go1: $(STAMP)  ## MuJoCo Unitree Go1 validation of the policy artifact
	@test -f $(POLICY)/policy.json || $(MAKE) --no-print-directory train export
	$(MIRACLE) validate-go1 $(POLICY) --out $(GO1) $(if $(SCENARIOS),--scenarios $(SCENARIOS)) $(if $(wildcard $(DATASET)/manifest.json),--humans $(DATASET)) $(GO1_ARGS)

# The policy on ROS 2's wire (docs/DEPLOY.md): `make drive` runs POLICY as a DDS node (/odom, /miracle/light in;
# /cmd_vel out), `make validate-go1-dds` the Go1 suite with the simulated robot and the node in two processes.
DRIVE_ARGS ?=
drive: $(STAMP)  ## POLICY as a ROS 2 node on DDS (cyclonedds, no ROS install): /cmd_vel from /odom and light detections
	$(MIRACLE) drive $(POLICY) $(DRIVE_ARGS)

validate-go1-dds: $(STAMP)  ## the Go1 suite with the robot and the policy node in separate processes over DDS (loopback)
	@test -f $(POLICY)/policy.json || $(MAKE) --no-print-directory train export
	$(MIRACLE) validate-go1 $(POLICY) --out $(OUT)/go1-dds --bridge dds --workers $(WORKERS) $(if $(SCENARIOS),--scenarios $(SCENARIOS))

handoff: $(STAMP)  ## bundle the dataset for other labs
	$(MIRACLE) handoff $(DATASET) --out $(BUNDLE) --format $(FORMAT) $(SIMULATION_ARG)

sweep: $(STAMP) $(RAY_IF_NEEDED)  ## grid of training runs on EXECUTOR (local|ray) -> SWEEP/table.{csv,md}, comparison.png
	@test -f $(DATASET)/manifest.json || $(MAKE) --no-print-directory ingest
	$(MIRACLE) sweep $(DATASET) --out $(SWEEP) --grid '$(GRID)' --executor $(EXECUTOR) --workers $(WORKERS)

test: $(STAMP) $(RAY_STAMP) chromium  ## lint and all tests (the Ray ones too)
	$(MAKE) --no-print-directory lint
	$(PY) -m pytest -n 2 -q

lint: $(STAMP)  ## ruff (lint + format check), mypy (strict where it passes: pyproject) and the layer contracts
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy
	$(VENV)/bin/lint-imports

format: $(STAMP)  ## apply ruff's formatting and fixes
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

bench: $(STAMP) $(RAY_STAMP)  ## benchmarks side by side with their peers (ratios)
	$(PY) -m bench

soak: $(STAMP)  ## long fault-injection soak (not part of make test)
	$(PY) -m pytest -q -m soak -p no:xdist

clean:  ## remove out/ (keeps .venv)
	rm -rf $(OUT)

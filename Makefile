# abs-hil: every target installs what it needs into .venv first.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
SCENARIO   ?= scenarios/paper.yaml
CONTROLLER ?= ablf
SET        ?=
PYTEST_ARGS ?=
# One pytest-xdist worker per core for the unit tests; UNIT_JOBS=0 runs them in pytest's own process.
# --dist loadgroup: tests of one xdist_group share a worker, and so a module fixture (one batch of landings).
UNIT_JOBS ?= auto
# The guest's time bound (scripts/vcan_exec.sh, default 1800 s) for the long runs: the fault matrix
# took about 50 min in one guest at the time scales these machines hold (0.1-0.2).
LONG_GUEST := ABS_HIL_UML_TIMEOUT_S=$${ABS_HIL_UML_TIMEOUT_S:-10800}

.PHONY: venv test lint unit native integration sim hil compare runways shell clean faults bench docs docs-paper campaign keys

venv: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,lint]'
	@touch $@

## test: lint, the unit tests, the integration tests on a real vcan0 (native, or inside UML guests),
## then the rig natively over udp_multicast. One after the other: the real-time landings must have
## the cores to themselves (unit tests beside them, even at idle priority, lowered the scale the
## guests hold by ~20 % and broke their real time)
test: lint unit integration native

## lint: ruff (pycodestyle + pyflakes) and mypy over the packages; config in pyproject.toml
lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m mypy

unit: $(STAMP)
	$(PY) -m pytest -m "not vcan and not native_bus" -n $(UNIT_JOBS) --dist loadgroup $(PYTEST_ARGS)

## native: the rig over udp_multicast on the host (no kernel CAN needed), in a private network namespace
native: $(STAMP)
	$(PY) -m pytest -m native_bus $(PYTEST_ARGS)

# On a native vcan0 one run; on a host kernel without CAN one UML guest per core, each with its
# share of the tests (ABS_HIL_TEST_GUESTS sets how many). pytest's exit 5 (no test) is not masked.
integration: $(STAMP)
	scripts/vcan_tests.sh $(PY) $(PYTEST_ARGS)

## sim: an in-process landing (no bus)
sim: $(STAMP)
	$(PY) -m abs_hil sim $(SCENARIO) --set controller.type=$(CONTROLLER) $(SET)

## hil: a landing of the three node processes over vcan0
hil: $(STAMP)
	scripts/vcan_exec.sh $(PY) -m abs_hil run $(SCENARIO) --set controller.type=$(CONTROLLER) $(SET)

## shell: a shell with vcan0 up (inside the UML guest where the host kernel has no CAN)
shell: $(STAMP)
	scripts/uml_shell.sh

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache

## compare: ABLF and PBM over vcan0 on the same scenario; Table 3 and Figures 6-11 (add SET=--sim for in-process)
compare: $(STAMP)
	scripts/vcan_exec.sh $(PY) -m abs_hil compare $(SCENARIO) $(SET)

## runways: every law on dry, wet, snow and patches over vcan0 in lock step (docs/runways); add SET=--sim for in-process
RUNWAYS ?= dry,wet,snow,patches
runways: $(STAMP)
	rm -rf runs/docs/runways
	$(LONG_GUEST) scripts/vcan_exec.sh $(PY) -m abs_hil compare --runway $(RUNWAYS) --lockstep --quiet --out runs/docs/runways \
		--set plant.max_time_s=60 $(SET)
	rm -rf docs/runways && mkdir -p docs/runways
	cp -r runs/docs/runways/runways.md runs/docs/runways/runways.json runs/docs/runways/figures docs/runways/

## campaign: the robustness campaign, its three worst landings replayed over vcan0 (docs/campaigns/robustness)
CAMPAIGN_RUN := runs/docs/robustness
campaign: $(STAMP)
	rm -rf $(CAMPAIGN_RUN)
	$(LONG_GUEST) scripts/vcan_exec.sh $(PY) -m abs_hil campaign campaigns/robustness.yaml --out $(CAMPAIGN_RUN) --replay 3; \
	rc=$$?; rm -rf docs/campaigns/robustness && mkdir -p docs/campaigns/robustness/replay && \
	cp -r $(CAMPAIGN_RUN)/campaign.md $(CAMPAIGN_RUN)/campaign.json $(CAMPAIGN_RUN)/landings.csv $(CAMPAIGN_RUN)/figures \
		docs/campaigns/robustness/ && \
	cp $(CAMPAIGN_RUN)/replay/replay.md $(CAMPAIGN_RUN)/replay/replay.json docs/campaigns/robustness/replay/; exit $$rc

## faults: the fault-injection matrix over vcan0 with ABLF, in FAULT_SHARDS UML guests side by side
## (default one per core), each a share of the rows; merged into FAULTS_OUT/faults.md and faults.json
FAULT_SHARDS ?= $(shell nproc)
FAULTS_OUT ?= runs/faults
faults: $(STAMP)
	rm -rf $(FAULTS_OUT) && mkdir -p $(FAULTS_OUT)/shards
	@pids=""; for k in $$(seq 1 $(FAULT_SHARDS)); do \
		echo "faults: shard $$k of $(FAULT_SHARDS) -> $(FAULTS_OUT)/shards/$$k.log"; \
		$(LONG_GUEST) scripts/vcan_exec.sh $(PY) -m abs_hil faults $(SCENARIO) --shard $$k/$(FAULT_SHARDS) \
			--out $(FAULTS_OUT)/shards/$$k $(SET) > $(FAULTS_OUT)/shards/$$k.log 2>&1 & pids="$$pids $$!"; \
	done; trap 'kill $$pids 2>/dev/null; wait; exit 130' INT TERM; for p in $$pids; do wait $$p || true; done
	$(PY) -m abs_hil faults --merge $$(for k in $$(seq 1 $(FAULT_SHARDS)); do echo $(FAULTS_OUT)/shards/$$k; done) \
		--out $(FAULTS_OUT)

## bench: model cost, real-time headroom, loop latency, deadline misses, bus load -> bench/results.{json,md}; the engine -> bench/engine/
# (in the UML guest /proc/cpuinfo says "UML": the host's CPU model and core count go in by the environment)
# The engine's part runs on the host first (bench/engine/): it spreads a campaign over both cores,
# and the guest has one CPU. Then real time at 1.0 natively over udp_multicast, in a network
# namespace of its own (bench/native/): the guest's clock and system calls are what it must not measure.
bench: $(STAMP)
	$(PY) -m abs_hil bench --only engine --out bench/engine
	scripts/netns_exec.sh $(PY) -m abs_hil bench --only native --out bench/native
	ABS_HIL_HOST_CPU="$$(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -n 1)" ABS_HIL_HOST_CORES="$$(nproc)" \
	$(LONG_GUEST) scripts/vcan_exec.sh $(PY) -m abs_hil bench --skip engine,native

## keys: regenerate the reference pages from the code: docs/scenario-keys.md (the parameter dataclasses)
## and docs/exit-statuses.md (abs_hil/exit_status.py); a unit test compares them with the code
keys: $(STAMP)
	$(PY) -m abs_hil.generated_docs

## docs: regenerate every committed result from runs on this machine at one commit, each stamped with
## commit, machine and date: docs/surfaces (computed), docs/paper (compare), docs/cycle-cost.md,
## docs/runways (make runways), docs/campaigns/robustness (make campaign), bench/ (make bench),
## docs/faults.md (make faults), then docs/sim/sim.json and docs/results.md from them
## (abs_hil/rig/results_page.py). Hours. The paper's comparison, the cycle cost and the campaign run
## in one UML guest beside the runways in another (a core each, as the fault matrix's shards do); the
## bench then has the machine to itself, as it times the host; the fault matrix takes a guest per core.
DOCS_RUNS := runs/docs
docs: $(STAMP)
	rm -rf $(DOCS_RUNS) && mkdir -p $(DOCS_RUNS) && date +%s > $(DOCS_RUNS)/started
	$(PY) -m abs_hil surfaces --out docs/surfaces
	@echo "docs: the paper's comparison, the cycle cost, the campaign -> $(DOCS_RUNS)/paper.log, beside the runways"
	@$(MAKE) --no-print-directory docs-paper campaign > $(DOCS_RUNS)/paper.log 2>&1 & p=$$!; \
	trap 'kill $$p 2>/dev/null; wait; exit 130' INT TERM; \
	$(MAKE) --no-print-directory runways SET=; r=$$?; wait $$p; q=$$?; \
	test $$r = 0 && test $$q = 0 || { echo "docs: runways exit $$r, paper exit $$q (see $(DOCS_RUNS)/paper.log)"; exit 1; }
	$(MAKE) bench
	$(MAKE) faults FAULTS_OUT=$(DOCS_RUNS)/faults; cp $(DOCS_RUNS)/faults/faults.md docs/faults.md
	$(PY) -m abs_hil.rig.results_page --sim
	@echo "docs: done in $$(( ($$(date +%s) - $$(cat $(DOCS_RUNS)/started)) / 60 )) min at $$(git rev-parse --short HEAD)"

# docs' first lane: the paper's comparison (docs/paper) and the cycle cost (docs/cycle-cost.md)
docs-paper: $(STAMP)
	scripts/vcan_exec.sh $(PY) -m abs_hil compare $(SCENARIO) --quiet --out $(DOCS_RUNS)/compare $(SET)
	rm -rf docs/paper && mkdir -p docs/paper
	cp -r $(DOCS_RUNS)/compare/report.md $(DOCS_RUNS)/compare/report.json $(DOCS_RUNS)/compare/figures docs/paper/
	scripts/vcan_exec.sh $(PY) scripts/cycle_cost.py $(DOCS_RUNS)/cycle-cost
	cp $(DOCS_RUNS)/cycle-cost/cycle_cost.md docs/cycle-cost.md

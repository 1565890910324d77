# aibo-nav: the commands of the README's quick start, and the system packages they need.
#   make run   trains in the default simulated T-maze (NAC, the `robust` preset, seed 0) into
#              out/train, resuming a killed run (running it again continues it, or shows the
#              finished run), and ends with a line that says the outcome and where the files are
#   make test  runs the whole test suite
#   make python        makes a virtual environment ($(VENV), default .venv) with the Python
#                      package aibo_nav (built from python/ by maturin) and Gymnasium
#   make python-test   that, with pytest and Ray, then runs the Python suite (python/tests)
#                      against the cargo-built `aibo-nav` (VENV=DIR for another venv)
#   make mutants  mutation testing of the estimators and controllers (tools/mutants; hours on
#              two cores, not part of make test; needs `cargo install cargo-mutants --locked`)
# They install what they need on a fresh Debian/Ubuntu machine (run as root).

SHELL := /bin/bash
export PATH := $(HOME)/.cargo/bin:$(PATH)
OUT ?= out/train
CONFIG ?= robust
SYSTEM_PACKAGES := mesa-vulkan-drivers libvulkan1 ca-certificates curl build-essential pkg-config \
	python3 python3-venv
VENV ?= .venv
PYTHON ?= python3
TARGET_DIR := $(or $(CARGO_TARGET_DIR),$(CURDIR)/target)

.PHONY: run demo test python python-test mutants deps system-packages rust

SEED ?= 0

run: deps
	cargo run --release -- train --world worlds/tmaze.ron --config $(CONFIG) --seed $(SEED) --out $(OUT) --resume

# The open-loop demo drive of the navigation layer: down the stem, a 90° left turn, up the left arm.
DEMO_SCRIPT := walk 1,0,0 for 15s; walk 0,0,0.967 for 800ms; head pan=45 tilt=-15; \
	walk 1,0,0 for 5s; head pan=0 tilt=0; walk 0,0,0 for 1s

demo: deps
	cargo run --release -- drive --world worlds/tmaze.ron --seed $(SEED) --cmd "$(DEMO_SCRIPT)" --out out/demo

test: deps
	cargo test --workspace

# The wheel is built by pip through maturin (python/pyproject.toml), into the cargo target folder.
python: deps
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install "./python$(PYTHON_EXTRAS)"
	@echo "aibo_nav installed in $(VENV): $(VENV)/bin/python python/examples/random_agent.py"

# The CLI the suite compares against is the binary `cargo test` builds (built here by building
# one integration test: nothing to do after `make test`). Run from the repository root, so
# that `import aibo_nav` is the installed wheel, not the source folder python/aibo_nav.
python-test: PYTHON_EXTRAS = [test]
python-test: python
	cargo test --no-run --test learning_shard_merge
	AIBO_NAV_BIN=$(TARGET_DIR)/debug/aibo-nav $(VENV)/bin/python -m pytest -q python/tests

# Not part of `test`: every mutant is a rebuild (README, "Mutation testing"; TESTING.md).
# GROUPS="control steering" runs some; the default is every group but the learner's (rl).
mutants: deps
	@command -v cargo-mutants >/dev/null 2>&1 || cargo install cargo-mutants --locked
	tools/mutants $(GROUPS)

deps: system-packages rust

system-packages:
	@missing=""; for p in $(SYSTEM_PACKAGES); do \
		dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
		echo "installing:$$missing"; \
		apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	fi

rust:
	@command -v cargo >/dev/null 2>&1 || { \
		echo "installing the Rust toolchain (rustup)"; \
		curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal --component rustfmt,clippy; \
	}

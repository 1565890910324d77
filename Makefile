# aibo-nav: the two commands of the README's quick start, and the system packages they need.
#   make run   trains in the default simulated T-maze (for now: a demo drive) and says where the
#              outputs are
#   make test  runs the whole test suite
# Both install what they need on a fresh Debian/Ubuntu machine (run as root).

SHELL := /bin/bash
export PATH := $(HOME)/.cargo/bin:$(PATH)
OUT ?= out/demo
SYSTEM_PACKAGES := mesa-vulkan-drivers libvulkan1 ca-certificates curl build-essential pkg-config

.PHONY: run test deps system-packages rust

# The demo drive: open loop down the T-maze's stem, a 90° left turn at the crossbar (0.967 of the
# full turn rate for 0.8 s), a glance around, up the left arm towards the goal. With the default
# walk errors (seed 0) it ends near the goal; with other errors (SEED=3) open loop hits the walls.
SEED ?= 0
DEMO_SCRIPT := walk 1,0,0 for 15s; walk 0,0,0.967 for 800ms; head pan=45 tilt=-15; \
	walk 1,0,0 for 5s; head pan=0 tilt=0; walk 0,0,0 for 1s

run: deps
	cargo run --release -- drive --world worlds/tmaze.ron --seed $(SEED) --cmd "$(DEMO_SCRIPT)" --out $(OUT)

test: deps
	cargo test --workspace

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

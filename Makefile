# stickslip: `make fig3` regenerates Fig. 3, `make test` runs every test.
CARGO ?= cargo
BIN := target/release/stickslip
MANIFESTS := $(wildcard experiments/*.json)

STUDIES := fig3-alpha fig3-eps fig3-step fig3-window fig3-method
# Every manifest that is not a study or a schema (maps and the other kinds) but the onset
# map (`make onset`, about 22 minutes), and the kinds beside the map alone (friction, orbit,
# portrait).
FIGURE_MANIFESTS := $(filter-out experiments/fig3.json experiments/onset.json,$(shell grep -L '"study"' $(filter-out %.schema.json,$(MANIFESTS))))
KIND_MANIFESTS := $(shell grep -l '"kind": "\(friction\|orbit\|portrait\)"' $(MANIFESTS))

.PHONY: all build fig3 fig3-event studies indicators figures kinds golden basins onset test test-slow fuzz bench bench-ir bench-c mutants lint slurm-check viewer-check clean

all: fig3

# The crate alone: the test package's copy of the command line is built by `make test`.
build:
	$(CARGO) build --release --locked -p stickslip

# Runs (or reuses the verified cached result of) experiments/fig3.json, then writes reports/fig3/.
fig3: build
	$(BIN) run experiments/fig3.json
	$(BIN) report experiments/fig3.json

# Fig. 3 with the exact stick phase; its report compares with the rk4 map of `make fig3`.
fig3-event: fig3
	$(BIN) run experiments/fig3-event.json
	$(BIN) report experiments/fig3-event.json

# Every study in experiments/ (reuses the results of fig3 and fig3-event), then their reports.
studies: fig3-event
	for s in $(STUDIES); do $(BIN) run experiments/$$s.json && $(BIN) report experiments/$$s.json || exit 1; done

# Fig. 3 by three indicators (wandering, Lyapunov with saltation, 0-1 test), and the rk4
# two-trajectory artefact on every 5th node.
indicators: build
	for m in fig3-indicators fig3-indicators-rk4; do $(BIN) run experiments/$$m.json && $(BIN) report experiments/$$m.json || exit 1; done

# Every manifest in experiments/ of every kind (Fig. 3 first, so that fig3-event's report
# compares with it); the full fig3-indicators map takes about 50 s of it.
figures: fig3
	for m in $(FIGURE_MANIFESTS); do $(BIN) run $$m && $(BIN) report $$m || exit 1; done

# The manifests of the kinds beside the map: Fig. 2, the orbit diagrams, the portraits.
kinds: build
	for m in $(KIND_MANIFESTS); do $(BIN) run $$m && $(BIN) report $$m || exit 1; done

# Small golden records of the engine paths that no other report in CI covers (rk4-event with
# the Lyapunov exponent and the 0-1 test; the basin kind; the onset map, 2 columns x 3
# values): seconds to run, compared byte for byte in CI. golden-onset's report draws
# fig3-event's chaotic points, so fig3-event runs first.
GOLDEN := golden-indicators golden-basin golden-onset
golden: fig3-event
	for m in $(GOLDEN); do $(BIN) run experiments/$$m.json && $(BIN) report experiments/$$m.json || exit 1; done

# The integration tests (the workspace's tests/it package) and the doc tests (benches are
# run by `make bench` only): the default tier. The tests run their own build of the command
# line, so `build` first keeps target/release/stickslip as current as the library they test.
test: build
	$(CARGO) test --release --locked --workspace

# The slow tier: the long known-answer runs, marked #[ignore] (docs/architecture.md).
test-slow:
	$(CARGO) test --release --locked -p stickslip-it --test it -- --ignored

# The record and manifest fuzzers (tests/it/fuzz.rs) for FUZZ_SECONDS each (make test-slow
# runs them for 30 s); a panicking input is saved under target/fuzz-crashes/.
FUZZ_SECONDS ?= 600
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) $(CARGO) test --release --locked -p stickslip-it --test it fuzz -- --ignored --nocapture

# A one-node Slurm cluster (Debian's slurm-wlm and munge): the example job array, the merge,
# a killed and resubmitted shard, a failed shard that cancels the merge.
slurm-check: build
	bash .ci/slurm-check.sh

# Headless Chromium opens each kind's record with its layout in Foxglove Studio 1.48 and in
# Lichtblick 1.28 (LICHTBLICK=DIR, its web build: docs/record.md; skipped without it) and checks
# every panel: the Fig. 3 map (viewer/stickslip-layout.json), the portraits, Fig. 2, the
# gamma orbit diagram, a basin record and an onset map. Writes docs/viewer*.png.
VIEWER_RECORDS = fig3-points fig2 orbit-gamma golden-basin golden-onset
viewer-check: build
	for m in $(VIEWER_RECORDS); do $(BIN) run experiments/$$m.json > /dev/null || exit 1; done
	bash viewer/check/run.sh \
	  "results/$$($(BIN) key experiments/fig3.json).mcap" viewer/stickslip-layout.json docs/viewer.png \
	  "results/$$($(BIN) key experiments/fig3-points.json).mcap" viewer/portrait-layout.json docs/viewer-portrait.png \
	  "results/$$($(BIN) key experiments/fig2.json).mcap" viewer/friction-layout.json docs/viewer-friction.png \
	  "results/$$($(BIN) key experiments/orbit-gamma.json).mcap" viewer/orbit-layout.json docs/viewer-orbit.png \
	  "results/$$($(BIN) key experiments/golden-basin.json).mcap" viewer/basin-layout.json docs/viewer-basin.png \
	  "results/$$($(BIN) key experiments/golden-onset.json).mcap" viewer/onset-layout.json docs/viewer-onset.png

bench:
	$(CARGO) bench --locked --bench kernel

# The batch kernel's instruction counts under callgrind against benches/instructions.txt
# (docs/performance.md); exits 1 when one grows by more than BENCH_IR_TOLERANCE percent.
bench-ir: build
	bash benches/instructions.sh

# Fig. 3 by a plain C + OpenMP program of the same contract, timed against `stickslip run`
# alternately (needs gcc; about 5 minutes on 2 cores): MODE=paper (default) or MODE=event,
# the exact stick phase of fig3-event.
bench-c: build
	bash benches/c/compare.sh

# The basins of attraction and the uncertainty exponent at v* = 0.11: one basin at
# gamma = 0.74 and the scan across the Melnikov threshold (a few minutes on 2 cores).
BASINS := basin-gamma basins-gamma
basins: build
	for m in $(BASINS); do $(BIN) run experiments/$$m.json && $(BIN) report experiments/$$m.json || exit 1; done

# The onset map: 8 columns of v* x 9 values of gamma across each column's gamma_c, the
# basins and the uncertainty exponent at each (about 23 minutes on 2 cores; the same
# manifest runs as a Slurm job array: examples/slurm/). Its report draws fig3-event's
# chaotic points.
onset: fig3-event
	$(BIN) run experiments/onset.json
	$(BIN) report experiments/onset.json

# cargo-mutants (install: cargo install cargo-mutants --locked) over the numerics, with the
# incremental `mutants` profile; each mutant rebuilds the library and runs the tests. A pass
# takes hours on 2 cores, so it can be taken in sittings: MUTATED=src/classify.rs for one
# file, MUTANT_TESTS="kinds attractor" to run only the tests whose names hold those words
# (a mutant they miss must then be retried with every test), ITERATE=1 to skip the mutants
# an earlier sitting caught (cargo-mutants --iterate, from mutants.out/). NEXTEST=1 runs the
# tests with cargo-nextest (cargo install cargo-nextest --locked) and stops them at the first
# failure, so that a caught mutant costs its build and a second or two of tests.
MUTATED ?= src/indicators/*.rs src/classify.rs src/melnikov.rs src/real.rs src/integrate/*.rs src/integrate/event/*.rs
MUTANT_TESTS ?=
mutants:
	cargo mutants --profile mutants --test-workspace=true $(foreach f,$(wildcard $(MUTATED)),--file '$(f)') \
	  $(if $(ITERATE),--iterate) \
	  $(if $(NEXTEST),--test-tool nextest -- --locked --max-fail=1:immediate $(MUTANT_TESTS),-- --locked $(if $(MUTANT_TESTS),-- $(MUTANT_TESTS)))

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --locked --workspace --all-targets -- -D warnings

clean:
	rm -rf results

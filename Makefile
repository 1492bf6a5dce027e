# afford — top-level convenience targets. Every target installs what is missing first.
BUILD_DIR ?= build
PRESET    ?= release
JOBS      ?= $(shell nproc)
AFFORD    := $(BUILD_DIR)/apps/afford/afford

.PHONY: all deps configure build demo pilot test bench fuzz clean

all: build

deps:
	@scripts/install-deps

# PCL's CMake package announces optional I/O it leaves out ("io features related
# to pcap/png will be disabled") on stderr; those two notices are dropped, every
# other configure message (and the exit status) is kept.
configure: deps
	@err=$$(cmake --preset $(PRESET) 2>&1 > /dev/null); rc=$$?; \
	  printf '%s\n' "$$err" | grep -v -e 'io features related to' -e '^$$' >&2; exit $$rc

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@scripts/demo $(AFFORD)

# The browser pilot interface (docs/PILOT.md) on the walkman world, at
# http://127.0.0.1:8080/ until Ctrl-C.
pilot: build
	@$(AFFORD) pilot --world walkman

# Skipped tests (a dataset of $AFFORD_DATASETS missing) are listed by ctest; their reasons follow.
test: build
	@cd $(BUILD_DIR) && { ctest --output-on-failure -j $(JOBS) --timeout 900; status=$$?; \
	  grep -h '^needs dataset' Testing/Temporary/LastTest.log | sort -u | sed 's/^/skipped: /'; exit $$status; }

bench: build
	@scripts/bench $(BUILD_DIR)

fuzz:
	@scripts/fuzz

clean:
	rm -rf $(BUILD_DIR)

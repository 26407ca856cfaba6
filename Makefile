# cook_torrance — the two commands of the README are `make demo` and `make test`.
#
#   make test     every test: Rust value/ABI/bad-input tests, C programs, header drift, lint
#   make header   regenerate include/cook_torrance.h from src/ffi (cbindgen)
#   make build    release build of the shared and static libraries

CARGO ?= cargo

.PHONY: all build test lint header clean

all: build

build:
	$(CARGO) build --release

# The tests link C programs against target/debug/libcook_torrance.{a,so}: build them first.
test: lint
	$(CARGO) build --features test-hooks
	$(CARGO) test --no-fail-fast --features test-hooks

lint:
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --features test-hooks -- -D warnings
	$(CARGO) clippy --all-targets -- -D warnings

header:
	BLESS=1 $(CARGO) test --test header committed_header_is_current

clean:
	$(CARGO) clean
	rm -rf out

# cook_torrance — the two commands of the README are `make demo` and `make test`.
#
#   make demo      install Embree if missing, build the library and the Embree demo, render
#                  out/demo.png and out/textured.png (1280x720)
#   make test      every test: Rust value/ABI/bad-input tests, C programs, header drift, lint (fmt, clippy, rustdoc)
#   make install   PREFIX=/usr/local: shared and static library, header, pkg-config, CMake
#   make bench     throughput through the C ABI (c_examples/bench.c), JSON in target/bench.json
#   make header    regenerate include/cook_torrance.h from src/ffi (cbindgen)
#   make build     release build of the shared and static libraries

SHELL := /bin/bash
CARGO ?= cargo
PREFIX ?= /usr/local
LIBDIR ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
DESTDIR ?=
# Where install-files takes the built libraries from.
LIB_DIR ?= target/release

VERSION := $(shell sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)
MAJOR := $(word 1,$(subst ., ,$(VERSION)))
MINOR := $(word 2,$(subst ., ,$(VERSION)))
SOVER := $(if $(filter 0,$(MAJOR)),0.$(MINOR),$(MAJOR))
SONAME := libcook_torrance.so.$(SOVER)
# What the static library needs after it (rustc --print native-static-libs).
STATIC_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl

DEMO_ARGS ?= --width 1280 --height 720 --spp 16 --out out/demo.png
TEXTURED_ARGS ?= --scene textured --width 1280 --height 720 --spp 16 --out out/textured.png
FURNACE_ARGS ?= --scene furnace --mode path --width 960 --height 540 --spp 256 --out out/furnace.png

.PHONY: all build test test-deps lint header install install-files embree demo bench plot clean

all: build

build:
	$(CARGO) build --release

# The tests link C programs against the libcook_torrance.{a,so} that cargo test builds (in
# target/debug/deps): the crate and its kernels are compiled once. The value, bad-input, fuzz
# and kernel tests run again on each instruction-set path (COOK_TORRANCE_ISA; a path this CPU
# lacks falls back to the fastest it has).
ISA_TESTS := --test values --test bad_input --test fuzz_ffi --test kernels --test hits
test: test-deps lint
	COOK_TORRANCE_NO_SKIP=1 $(CARGO) test --no-fail-fast --features test-hooks
	for isa in portable avx2 avx512; do \
	    echo "== batch tests with COOK_TORRANCE_ISA=$$isa"; \
	    COOK_TORRANCE_ISA=$$isa $(CARGO) test --features test-hooks $(ISA_TESTS) || exit 1; \
	done

# What the tests build and run beside cargo: C and C++ compilers, binutils (nm, objdump),
# pkg-config, CMake, valgrind and Embree, installed with apt-get when missing; and the rustfmt
# and clippy components.
TEST_PACKAGES := cc:gcc c++:g++ make:make nm:binutils objdump:binutils pkg-config:pkg-config \
    cmake:cmake valgrind:valgrind \
    '/usr/include/embree3/rtcore.h|/usr/include/embree4/rtcore.h:libembree-dev'
test-deps:
	@scripts/ensure-packages "make test" $(TEST_PACKAGES)
	@for component in rustfmt clippy; do \
	    $(CARGO) $${component/rustfmt/fmt} --version >/dev/null 2>&1 || rustup component add $$component; \
	done

lint:
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --features test-hooks -- -D warnings
	$(CARGO) clippy --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps

header:
	BLESS=1 $(CARGO) test --test header committed_header_is_current

install: build install-files

# Installs what $(LIB_DIR) holds, without building.
install-files:
	install -d $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(LIBDIR)/cmake/cook_torrance $(DESTDIR)$(INCLUDEDIR)
	install -m 755 $(LIB_DIR)/libcook_torrance.so $(DESTDIR)$(LIBDIR)/libcook_torrance.so.$(VERSION)
	ln -sf libcook_torrance.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libcook_torrance.so
	install -m 644 $(LIB_DIR)/libcook_torrance.a $(DESTDIR)$(LIBDIR)/libcook_torrance.a
	install -m 644 include/cook_torrance.h $(DESTDIR)$(INCLUDEDIR)/cook_torrance.h
	for f in cook_torrance.pc:pkgconfig cook_torrance-config.cmake:cmake/cook_torrance \
	         cook_torrance-config-version.cmake:cmake/cook_torrance; do \
	    sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@LIBDIR@|$(LIBDIR)|g' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|g' \
	        -e 's|@VERSION@|$(VERSION)|g' -e 's|@MAJOR@|$(MAJOR)|g' -e 's|@MINOR@|$(MINOR)|g' \
	        -e 's|@SONAME@|$(SONAME)|g' -e 's|@STATIC_LIBS@|$(STATIC_LIBS)|g' \
	        -e 's|@STATIC_LIBS_CMAKE@|$(subst $() ,;,$(STATIC_LIBS))|g' \
	        packaging/$${f%%:*}.in > $(DESTDIR)$(LIBDIR)/$${f##*:}/$${f%%:*}; \
	done

# Embree 3 or 4 from Debian's packages, unless EMBREE_CFLAGS/EMBREE_LIBS point elsewhere.
embree:
	@if [ -z "$(EMBREE_LIBS)" ]; then \
	    scripts/ensure-packages "make demo" cc:gcc \
	        '/usr/include/embree3/rtcore.h|/usr/include/embree4/rtcore.h:libembree-dev' || { \
	        echo "  Elsewhere: make demo EMBREE_CFLAGS=-I/path/include EMBREE_LIBS='-L/path/lib -lembree4'" >&2; \
	        exit 1; }; \
	fi

demo: build embree
	$(MAKE) -B -C c_examples O=$(CURDIR)/target/c_examples \
	    CT_CFLAGS=-I$(CURDIR)/include \
	    CT_LIBS="$(CURDIR)/target/release/libcook_torrance.a $(STATIC_LIBS)" \
	    $(CURDIR)/target/c_examples/embree_demo
	mkdir -p out
	target/c_examples/embree_demo $(DEMO_ARGS)
	target/c_examples/embree_demo $(TEXTURED_ARGS)
	target/c_examples/embree_demo $(FURNACE_ARGS)
	@echo "make demo: the pictures are out/demo.png, out/textured.png and out/furnace.png"

# The fast-math peer is compiled on its own, as its author would; the rest as the examples are.
bench: build
	mkdir -p target/c_examples
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -O3 -march=native -ffast-math \
	    -c c_examples/bench_peer.c -o target/c_examples/bench_peer.o
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -O2 -Iinclude -Ic_examples/common \
	    c_examples/bench.c c_examples/common/check.c target/c_examples/bench_peer.o \
	    target/release/libcook_torrance.a $(STATIC_LIBS) -o target/c_examples/bench
	target/c_examples/bench target/bench.json

# The README's plot of the white-furnace albedo against roughness, NONE, SCALE and LOBE.
plot:
	$(CARGO) run --release --example albedo_plot -- docs/multiscatter_albedo.png

clean:
	$(CARGO) clean
	rm -rf out

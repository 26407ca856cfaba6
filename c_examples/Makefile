# Builds the examples against an installed cook_torrance, found with pkg-config:
#
#   make                      # shared library
#   make STATIC=1             # static library
#   make O=build              # binaries into build/
#
# Embree comes from the system (Debian's libembree-dev, Embree 3); for another install set
# EMBREE_CFLAGS=-I/path/include EMBREE_LIBS="-L/path/lib -lembree4".

PKG_CONFIG ?= pkg-config
CC ?= cc
CFLAGS ?= -O2
O ?= .
STRICT := -std=c99 -Wall -Wextra -Wpedantic -Werror

ifeq ($(STATIC),1)
CT_LIBS ?= $(shell $(PKG_CONFIG) --variable=libdir cook_torrance)/libcook_torrance.a \
           $(shell $(PKG_CONFIG) --static --libs-only-other --libs-only-l cook_torrance | sed 's/-lcook_torrance//')
else
CT_LIBS ?= $(shell $(PKG_CONFIG) --libs cook_torrance)
endif
CT_CFLAGS ?= $(shell $(PKG_CONFIG) --cflags cook_torrance)
EMBREE_CFLAGS ?=
EMBREE_LIBS ?= $(if $(wildcard /usr/include/embree4/rtcore.h),-lembree4,-lembree3)

.PHONY: all clean

all: $(O)/basic $(O)/embree_demo

$(O)/basic: basic.c
	@mkdir -p $(O)
	$(CC) $(STRICT) $(CFLAGS) $(CT_CFLAGS) $< $(CT_LIBS) -lm -o $@

# The demo: its parts in demo/, the helpers it shares with bench.c in common/.
DEMO_SOURCES := $(sort $(wildcard demo/*.c)) $(sort $(wildcard common/*.c))
$(O)/embree_demo: $(DEMO_SOURCES) $(wildcard demo/*.h common/*.h)
	@mkdir -p $(O)
	$(CC) $(STRICT) $(CFLAGS) $(CT_CFLAGS) -Icommon $(EMBREE_CFLAGS) $(DEMO_SOURCES) $(CT_LIBS) \
	    $(EMBREE_LIBS) -lpthread -lm -o $@

clean:
	rm -f $(O)/basic $(O)/embree_demo

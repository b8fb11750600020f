# A simulation built without CMake: the recipe of docs/insitu.md ("Makefile builds"), used as
# it stands by test_insitu.py (consumer/main.c built through pkg-config from an installation).
#     make PKG_CONFIG_PATH=<prefix>/lib/pkgconfig [SRC=main.c]
SRC ?= main.c
CC = mpicc
RAF_CFLAGS := $(shell pkg-config --cflags raf-insitu)
RAF_LIBS := $(shell pkg-config --libs raf-insitu)
# The library's directory as the run-time search path (an installation outside the loader's
# path); leave it out when the prefix is a system one.
RAF_RPATH := -Wl,-rpath,$(shell pkg-config --variable=libdir raf-insitu)

consumer: $(SRC)
	$(CC) $(CFLAGS) $(RAF_CFLAGS) -o $@ $< $(RAF_LIBS) $(RAF_RPATH) -lm

clean:
	rm -f consumer

.PHONY: clean

# make bake: set up (system packages, .venv) and bake the default example into out/.
# make test: the same set-up, then the whole test suite.
# Both are safe to run again: each step only does what is missing.

SYSTEM_PYTHON := /usr/bin/python3
VENV := .venv
PY := $(VENV)/bin/python
APT_PACKAGES := python3-openvdb python3-venv pocl-opencl-icd ocl-icd-libopencl1 \
                libopenvdb-tools openexr libegl1 libgl1-mesa-dri
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
export VTK_DEFAULT_OPENGL_WINDOW := vtkEGLRenderWindow

.PHONY: setup system venv bake test clean

setup: system venv

system:
	@missing=$$(for p in $(APT_PACKAGES); do \
	    dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	    echo "installing system packages:" $$missing; \
	    $(SUDO) apt-get update -q && \
	    DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

venv: $(VENV)/.installed

# Debian's interpreter, with system site-packages, is the one python3-openvdb is built for.
# voxbake and its core dependencies first; then the driver builds and caches every field's
# programs (each basis plain and summed, each texture: 2-4 s a field on PoCL, not in a user's
# first bake; the tests find them built too) on every core while pip installs the extras on
# one (the extras' requirements from pyproject.toml: voxbake is not reinstalled under the
# running warm-up, whose bakes import no extra; pytools tries attrs and siphash24, which the
# extras bring, in the first second of each process, before pip writes any: were one caught
# half-written, the warm-up would fail with a note and the first bakes compile instead).
EXTRAS := render usd synth dask test
PIP_INSTALL := $(PY) -m pip install -q --no-compile --disable-pip-version-check -c constraints.txt
$(VENV)/.installed: pyproject.toml constraints.txt
	@[ -x $(PY) ] || $(SYSTEM_PYTHON) -m venv --system-site-packages $(VENV)
	$(PIP_INSTALL) -e .
	@$(PY) -c 'import sys, tomllib; extras = tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]; \
	    print("\n".join(r for name in sys.argv[1:] for r in extras[name]))' $(EXTRAS) > $(VENV)/extras.txt
	@# pip byte-compiles every file one at a time, the packages' own tests included (12 s here);
	@# compileall compiles the rest, and voxbake, on every core (7 s), so no process compiles them
	@# again. A file that does not compile (pip ignores those) is compiled, or refused, when imported.
	@# (a background job of a script ignores SIGINT: a Ctrl-C or a TERM of the set-up ends it here)
	@$(PY) -m voxbake devices --warm > $(VENV)/warm.log 2>&1 & warm=$$!; \
	trap 'kill $$warm 2>/dev/null; exit 130' INT TERM; \
	echo "$(PIP_INSTALL) -r $(VENV)/extras.txt"; \
	$(PIP_INSTALL) -r $(VENV)/extras.txt; \
	installed=$$?; \
	[ $$installed != 0 ] || $(PY) -m compileall -qq -j 0 -x '/site-packages/.+/tests?/' \
	    "$$($(PY) -c 'import sysconfig; print(sysconfig.get_path("purelib"))')" voxbake \
	    || echo "note: some files did not byte-compile; they compile when imported"; \
	wait $$warm && cat $(VENV)/warm.log \
	    || { cat $(VENV)/warm.log; echo "note: could not build the programs ahead (see voxbake devices)"; }; \
	exit $$installed
	@touch $@

bake: setup
	$(PY) -m voxbake bake examples/presets/default.toml -o out/perlin.vdb

test: setup
	$(PY) -m pytest -n auto

clean:
	rm -rf $(VENV) out .pytest_cache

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
$(VENV)/.installed: pyproject.toml constraints.txt
	@[ -x $(PY) ] || $(SYSTEM_PYTHON) -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q --no-compile --disable-pip-version-check -c constraints.txt -e '.[render,usd,synth,dask,test]'
	@# pip byte-compiles every file one at a time, the packages' own tests included (12 s here);
	@# this compiles the rest, and voxbake, on every core (7 s), so no process compiles them again.
	@# A file that does not compile (pip ignores those) is compiled, or refused, when imported.
	@$(PY) -m compileall -qq -j 0 -x '/site-packages/.+/tests?/' \
	    "$$($(PY) -c 'import sysconfig; print(sysconfig.get_path("purelib"))')" voxbake \
	    || echo "note: some files did not byte-compile; they compile when imported"
	@# the driver caches every field's programs now (each basis plain and summed, each texture),
	@# not in a user's first bake (2-4 s a field on PoCL); the tests find them built too
	@$(PY) -m voxbake devices --warm || echo "note: could not build the programs ahead (see voxbake devices)"
	@touch $@

bake: setup
	$(PY) -m voxbake bake examples/presets/default.toml -o out/perlin.vdb

test: setup
	$(PY) -m pytest -n auto

clean:
	rm -rf $(VENV) out .pytest_cache

# The two commands (README): `make demo` and `make test`. Each sets up what it needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
VPY := $(VENV)/bin/python
# The pytest suite runs again on Blender's other LTS releases: 4.2 (the oldest supported;
# requirements-lts.txt) and 4.5 (requirements-lts45.txt).
LTS_VENVS := .venv-lts .venv-lts45
WHEEL_DIR := addon/wheels
# Blender's platforms, as the manifest lists them, each with its wheel (scripts/wheels.py);
# `make extension PLATFORMS=linux-x64` builds one zip.
ALL_PLATFORMS := linux-x64 linux-arm64 windows-x64 macos-arm64 macos-x64
PLATFORMS ?= $(ALL_PLATFORMS)
# The wheel this machine's venvs install.
HOST_WHEEL = $(WHEEL_DIR)/matcap_native-*-manylinux_2_28_x86_64.whl
NATIVE_SOURCES := Cargo.toml Cargo.lock $(shell find native -name '*.rs' -o -name '*.toml' -o -name '*.pyi') $(wildcard shaders/*.wgsl)

.PHONY: demo test check wheel extension bench report system-deps clean

demo: $(VENV)/.wheel system-deps
	$(VPY) scripts/demo.py

# Every platform's wheel is built first: tests/test_wheels.py checks each one's binary.
# MATCAP_REQUIRE_GPU: the GPU tests fail, not skip, without an adapter (lavapipe here).
test: check $(VENV)/.wheel $(VENV)/.wheels $(LTS_VENVS:%=%/.wheel) system-deps
	MATCAP_REQUIRE_GPU=1 cargo test --workspace
	MATCAP_REQUIRE_GPU=1 $(VPY) -m pytest tests
	for venv in $(LTS_VENVS); do MATCAP_REQUIRE_GPU=1 $$venv/bin/python -m pytest tests -p no:cacheprovider || exit 1; done

# The checks before the tests (well under 2 minutes once built): Rust's lints and format, the
# Python lint (ruff.toml), and the checked-in stub against the module built from the same source
# (stubtest; what it cannot see is in the allowlist, each with why).
check: $(VENV)/.wheel
	cargo clippy --workspace --all-targets -- -D warnings
	cargo fmt --all -- --check
	$(VENV)/bin/ruff check addon tests scripts
	MYPYPATH=native/python $(VPY) -m mypy.stubtest matcap_native --allowlist native/python/stubtest-allowlist.txt

bench:
	cargo bench -p matcap_core --features reference
	python3 scripts/bench_table.py

# Speed against error, the seed's Gouraud sphere (the per-vertex method of the WebGL tool this
# project grew from) and Blender's renders, measured in one run on this
# machine (10–20 minutes on 2 cores): docs/speed.md, docs/images/speed_vs_error.png, the README's line.
report: $(VENV)/.wheel $(VENV)/.report system-deps
	$(VPY) scripts/report.py

$(VENV)/.report: $(VENV)/.installed requirements-report.txt
	$(VPY) -m pip install --quiet -r requirements-report.txt
	touch $@

wheel: $(VENV)/.wheel

# The installable extension, one zip per platform in dist/, built and validated by Blender's own
# extension tool.
extension: $(VENV)/.installed
	rm -rf dist
	$(VPY) scripts/wheels.py $(PLATFORMS)
	$(VPY) scripts/extension.py $(PLATFORMS)

system-deps:
	scripts/system-deps.sh

$(VENV)/.installed: requirements-dev.txt
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11) and "bpy 5.0 needs Python 3.11, found " + sys.version)'
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements-dev.txt
	touch $@

# (Kept: make would otherwise delete a pattern rule's in-between target, the venv's .installed.)
.PRECIOUS: .venv-%/.installed
.venv-%/.installed: requirements-%.txt
	$(PYTHON) -m venv $(@D)
	$(@D)/bin/python -m pip install --quiet --upgrade pip
	$(@D)/bin/python -m pip install --quiet -r $<
	touch $@

.venv-%/.wheel: .venv-%/.installed $(VENV)/.wheel
	$(@D)/bin/python -m pip install --quiet --force-reinstall --no-deps $(HOST_WHEEL)
	touch $@

# This machine's wheel (linux-x64), built for the add-on under the name the manifest gives it and
# installed in the venv.
$(VENV)/.wheel: $(VENV)/.installed $(NATIVE_SOURCES) addon/blender_manifest.toml scripts/wheels.py
	$(VPY) -m pip install --quiet --force-reinstall --no-deps $$($(VPY) scripts/wheels.py linux-x64)
	touch $@

# The other platforms' wheels, cross-built (a few minutes each on 2 cores; cargo reuses the work).
$(VENV)/.wheels: $(VENV)/.wheel
	$(VPY) scripts/wheels.py $(filter-out linux-x64,$(ALL_PLATFORMS))
	touch $@

clean:
	rm -rf $(VENV) $(LTS_VENV) $(WHEEL_DIR) out target dist

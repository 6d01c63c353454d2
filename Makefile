# The two commands (README): `make demo` and `make test`. Each sets up what it needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
VPY := $(VENV)/bin/python
# The pytest suite runs again on Blender 4.2 LTS, the oldest supported.
LTS_VENV := .venv-lts
WHEEL_DIR := addon/wheels
NATIVE_SOURCES := Cargo.toml Cargo.lock $(shell find native -name '*.rs' -o -name '*.toml' -o -name '*.pyi')

.PHONY: demo test wheel extension bench report system-deps clean

demo: $(VENV)/.wheel system-deps
	$(VPY) scripts/demo.py

test: $(VENV)/.wheel $(LTS_VENV)/.wheel system-deps
	cargo test --workspace
	$(VPY) -m pytest tests
	$(LTS_VENV)/bin/python -m pytest tests -p no:cacheprovider

bench:
	cargo bench -p matcap_core --features reference
	python3 scripts/bench_table.py

# Speed against error, the seed's Gouraud sphere and Blender's renders, measured in one run on this
# machine (10–20 minutes on 2 cores): docs/speed.md, docs/images/speed_vs_error.png, the README's line.
report: $(VENV)/.wheel $(VENV)/.report system-deps
	$(VPY) scripts/report.py

$(VENV)/.report: $(VENV)/.installed requirements-report.txt
	$(VPY) -m pip install --quiet -r requirements-report.txt
	touch $@

wheel: $(VENV)/.wheel

# The installable extension zip, built and validated by Blender's own extension tool.
BLENDER_EXT = $(VENV)/lib/python3.11/site-packages/bpy/5.0/scripts/addons_core/bl_pkg/cli/blender_ext.py
extension: $(VENV)/.wheel
	rm -rf dist && mkdir -p dist
	$(VPY) $(BLENDER_EXT) build --source-dir addon --output-dir dist
	$(VPY) $(BLENDER_EXT) validate dist/matcap_creator-*.zip

system-deps:
	scripts/system-deps.sh

$(VENV)/.installed: requirements-dev.txt
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11) and "bpy 5.0 needs Python 3.11, found " + sys.version)'
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements-dev.txt
	touch $@

$(LTS_VENV)/.installed: requirements-lts.txt
	$(PYTHON) -m venv $(LTS_VENV)
	$(LTS_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(LTS_VENV)/bin/python -m pip install --quiet -r requirements-lts.txt
	touch $@

$(LTS_VENV)/.wheel: $(LTS_VENV)/.installed $(VENV)/.wheel
	$(LTS_VENV)/bin/python -m pip install --quiet --force-reinstall --no-deps $(WHEEL_DIR)/*.whl
	touch $@

# The native wheel, built for the add-on (the manifest names it) and installed in the venv.
$(VENV)/.wheel: $(VENV)/.installed $(NATIVE_SOURCES) addon/blender_manifest.toml
	rm -rf $(WHEEL_DIR) && mkdir -p $(WHEEL_DIR)
	$(VENV)/bin/maturin build --release --quiet -m native/python/Cargo.toml -o $(WHEEL_DIR)
	@wheel=$$(sed -n 's|^wheels = \["\./wheels/\(.*\)"\]|\1|p' addon/blender_manifest.toml); \
	  test -f "$(WHEEL_DIR)/$$wheel" || { echo "addon/blender_manifest.toml names wheels/$$wheel but the build made: $$(ls $(WHEEL_DIR))"; exit 1; }
	$(VPY) -m pip install --quiet --force-reinstall --no-deps $(WHEEL_DIR)/*.whl
	touch $@

clean:
	rm -rf $(VENV) $(LTS_VENV) $(WHEEL_DIR) out target dist

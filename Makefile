# Lafal — one-command entry points. `make demo` and `make test` set up .venv themselves.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.lafal-installed
# 4.5 LTS: the newest bpy 4.5.x wheel for Python 3.11, numpy below 2 (bpy pins it).
LTS_VENV  ?= .venv-lts
LTS_PY    := $(LTS_VENV)/bin/python
LTS_STAMP := $(LTS_VENV)/.lafal-installed
DEMO_TEXT ?= ayah membaca koran setiap pagi sebelum berangkat kerja
EXT_ARGS  ?=

.PHONY: venv test test-core test-lts demo ext bench clean

venv: $(STAMP)
$(STAMP): requirements.txt
	bash tools/install_system_deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip >/dev/null
	$(PY) -m pip install -r requirements.txt
	touch $@

# pytest exit code 5 means "no tests collected": not a failure for us.
test: $(STAMP)
	$(PY) -m pytest -q tests; rc=$$?; if [ $$rc -eq 5 ]; then exit 0; fi; exit $$rc

test-core: $(STAMP)
	$(PY) -m pytest -q tests/core; rc=$$?; if [ $$rc -eq 5 ]; then exit 0; fi; exit $$rc

$(LTS_STAMP): requirements.txt
	bash tools/install_system_deps.sh
	$(PYTHON) -m venv $(LTS_VENV)
	$(LTS_PY) -m pip install --upgrade pip >/dev/null
	$(LTS_PY) -m pip install "bpy>=4.5,<4.6" "numpy>=1.26,<2" $$(grep -v -e '^bpy' -e '^numpy' -e '^#' requirements.txt)
	touch $@

test-lts: $(LTS_STAMP)
	$(LTS_PY) -m pytest -q tests; rc=$$?; if [ $$rc -eq 5 ]; then exit 0; fi; exit $$rc

# The extension zip (all platforms in one zip; EXT_ARGS="--split-platforms" for one per platform).
ext: $(STAMP)
	$(PY) tools/build_extension.py $(EXT_ARGS)

# The paper's sentence rendered with sound (guide voice) into out/demo.mp4, plus out/demo.blend.
demo: ext
	$(PY) -m addon.batch --text "$(DEMO_TEXT)" --guide-voice --out out/demo.blend --render out/demo.mp4
	@ls -l out/demo.mp4 out/demo.blend

bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit $$?; done

clean:
	rm -rf build dist out .pytest_cache

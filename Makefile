# Two entry points (see README): `make demo` and `make test`. Both create .venv on first use.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export PYOPENGL_PLATFORM ?= egl

.PHONY: demo test lint setup gl-deps browser-deps bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	# The CPU build of torch first: an unpinned torch (pulled in by sentence-transformers) is a CUDA build.
	$(BIN)/python -m pip install -q torch==2.13.0
	$(BIN)/python -m pip install -q -e '.[dev,dask,export]'
	touch $(STAMP)

setup: $(STAMP)

# Headless GL for previews (Mesa llvmpipe through EGL). Installed when running as root and missing;
# otherwise the GL tests skip and say why.
gl-deps:
	@if ldconfig -p 2>/dev/null | grep -q 'libEGL_mesa'; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "installing libegl1 libegl-mesa0 libgl1-mesa-dri"; \
	  (apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null 2>&1 || \
	   (apt-get update -qq >/dev/null && apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null)) || \
	  echo "warning: could not install the EGL packages; GL tests will be skipped"; \
	else echo "note: EGL packages (libegl1 libegl-mesa0 libgl1-mesa-dri) missing; GL tests will be skipped"; fi

# Headless Chromium for the HTML report's browser tests (Debian's chromium), installed when running as root.
browser-deps:
	@if command -v chromium >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "installing chromium (headless browser tests)"; \
	  (apt-get install -y -qq chromium >/dev/null 2>&1 || \
	   (apt-get update -qq >/dev/null && apt-get install -y -qq chromium >/dev/null)) || \
	  echo "warning: could not install chromium; browser tests will be skipped"; \
	else echo "note: chromium missing; browser tests will be skipped"; fi

demo: $(STAMP) gl-deps
	mkdir -p out
	$(BIN)/usd-text2mat apply samples/kitchen/kitchen.usda --text-file samples/kitchen/description.txt \
	    -o out/kitchen.looks.usda --report out/kitchen.report.json --preview out/kitchen.png --before-after \
	    --html out/kitchen.report.html
	@echo "demo outputs in out/: kitchen.looks.usda, kitchen.report.json, kitchen.png, kitchen.report.html"

test: $(STAMP) gl-deps browser-deps
	$(BIN)/python -m pytest -q
	$(BIN)/ruff check usd_text2mat tests samples bench
	$(BIN)/mypy

lint: $(STAMP)
	$(BIN)/ruff check usd_text2mat tests samples bench
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache

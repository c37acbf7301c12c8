# Two commands for a fresh machine: `make run` and `make test`.
# Both create the virtual environment .venv when it is missing.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test suite typecheck lint docs bench figures dist dist-test clean

# The compiled engine's sources: a change to one rebuilds the extension modules.
ENGINE := $(shell find polyform_gui -name '*.pyx' -o -name '*.pxd' -o -name '*.h')
# What building the extension modules needs (pyproject.toml's [build-system]): installed
# into the venv first, so that the editable install builds them there, without a second
# download into an isolated build environment.
BUILD_REQS := "setuptools>=77" wheel "Cython>=3.1" "numpy>=2.0"
PIP := $(PY) -m pip install --quiet --disable-pip-version-check

# The dependencies with the test and docs extras (pyproject.toml's), as a requirements file.
DEPS = $(PY) -c "import tomllib; p = tomllib.load(open('pyproject.toml', 'rb'))['project']; \
	x = p['optional-dependencies']; print('\n'.join(p['dependencies'] + x['test'] + x['docs']))"

# The dependencies' byte code is compiled on every core (compileall -j 0), not one file
# after another by pip, while the engine's extension modules compile beside them, and not
# for the packages' own tests, which nothing here imports. Some packages ship files that
# are not Python 3 (templates, old tests): compileall's errors are not ours.
PURELIB = $(PY) -c "import sysconfig; print(sysconfig.get_path('purelib'))"

# When the dependencies fail to install, the recipe waits for the editable install to end
# before it fails: no build is left writing into the tree.
$(STAMP): pyproject.toml setup.py $(ENGINE)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) $(BUILD_REQS)
	$(DEPS) > $(VENV)/requirements.txt
	@echo "pip installing the package, editable, which compiles its engine's extension modules"
	@echo "in place (Cython, then gcc, on every core), beside the dependencies"
	$(PIP) --no-build-isolation --no-deps -e . > $(VENV)/editable-install.log 2>&1 & build=$$!; \
	$(PIP) --no-compile -r $(VENV)/requirements.txt || { wait $$build; exit 1; }; \
	$(PY) -m compileall -qq -j 0 -x '/tests?/' "$$($(PURELIB))" || true; \
	wait $$build || { cat $(VENV)/editable-install.log; exit 1; }
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/polyform-gui $(ARGS)

# The suite, the type check and the manual side by side: the suite keeps both cores busy
# but for its last tests, where mypy and Sphinx fill them. make reports every failure.
test: $(STAMP)
	$(PY) -m ruff check .
	$(MAKE) --no-print-directory -j 3 suite typecheck docs

suite: $(STAMP)
	QT_QPA_PLATFORM=offscreen $(PY) -m pytest -n auto --dist loadgroup $(PYTEST_ARGS)

typecheck: $(STAMP)
	$(PY) -m mypy

# The manual (Sphinx): docs/_build/html/index.html, read afresh (-E). Warnings are errors;
# --keep-going reports all of them before failing.
docs: $(STAMP)
	QT_QPA_PLATFORM=offscreen $(PY) -m sphinx -E -W --keep-going -q -b html docs docs/_build/html

lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy
	$(PY) -m mypy --strict polyform_gui/api.py polyform_gui/core

bench: $(STAMP)
	$(PIP) --no-build-isolation -e ".[test,docs,bench]"
	for b in benchmarks/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

# The Fig. 10 sweeps under both profiles, their plots and the manual's tables (long:
# 31,200 runs at 200 trials). ARGS="--tables-only" redraws from the CSVs already there.
figures: $(STAMP)
	$(PY) docs/fig10/make_figures.py $(ARGS)

# Wheel, sdist and the standalone PyInstaller folder dist/polyform/ (for this platform):
# the executables polyform and polyform-gui over one _internal folder; on Linux also the
# tarball dist/polyform-VERSION-linux-ARCH.tar.gz. packaging/sizes.py prints what the
# folder's parts cost.
DIST_STAMP := $(VENV)/.installed-dist

# The dist extra's requirements (pyproject.toml), without a second editable install (it
# would compile the engine again).
DIST_REQS = $(PY) -c "import tomllib; print(' '.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['dist']))"

$(DIST_STAMP): $(STAMP) pyproject.toml
	$(PIP) $$($(DIST_REQS))
	touch $(DIST_STAMP)

dist: $(DIST_STAMP)
	rm -rf dist/polyform dist/polyform_sim-* dist/polyform-*.tar.gz build/pyinstaller
	$(PY) -m build --no-isolation --outdir dist .
	$(PY) -m PyInstaller --noconfirm --clean --log-level WARN \
		--distpath dist --workpath build/pyinstaller packaging/polyform.spec
	if [ "$$(uname -s)" = Linux ]; then $(PY) packaging/tarball.py dist/polyform; fi
	$(PY) packaging/sizes.py dist/polyform --top 8

# Checks what `make dist` built (minutes): both commands of the unpacked app, their first
# start under an empty HOME, and the wheel in a fresh venv (packaging/smoke_test.py). The
# dist workflow runs it on every push to main.
dist-test: dist
	$(PY) packaging/smoke_test.py

clean:
	rm -rf $(VENV) build dist *.egg-info docs/_build docs/_generated docs/_autosummary
	find polyform_gui \( -name "*.so" -o -name "*.pyd" -o -name "*.c" \) -delete

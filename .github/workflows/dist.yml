# Binary wheels of the compiled engine (cibuildwheel), and the sdist and the standalone
# app with their smoke test (make dist-test), per platform.
name: dist

on:
  push:
    branches: [main]
    tags: ["v*"]
  workflow_dispatch:

jobs:
  wheels:
    name: wheels / ${{ matrix.os }}
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-latest, ubuntu-24.04-arm, macos-13, macos-latest, windows-latest]
    steps:
      - uses: actions/checkout@v4
      - uses: pypa/cibuildwheel@v2.23
        env:
          # CPython 3.11-3.13, 64-bit only; the same flags everywhere (setup.py): no
          # -march=native, no fast-math, floating-point contraction off.
          CIBW_BUILD: "cp311-* cp312-* cp313-*"
          CIBW_SKIP: "*-win32 *-manylinux_i686 *-musllinux_*"
          # Each wheel is installed in a fresh environment and the compiled engine is
          # checked against its numpy references and for the same bytes on every run.
          CIBW_TEST_REQUIRES: "pytest pytest-qt hypothesis pytest-timeout"
          CIBW_TEST_COMMAND: >-
            python -m pytest -p no:cacheprovider -q
            {project}/tests/core/test_libm.py {project}/tests/core/test_kernels.py
      - uses: actions/upload-artifact@v4
        with:
          name: wheels-${{ matrix.os }}
          path: wheelhouse/*.whl

  # `make dist-test` on every push to main: the wheel, the sdist and the standalone app
  # (both commands, on Linux through its tarball), then packaging/smoke_test.py. It is
  # not in .ci/run, whose `make test` already takes about 8 of its 10 minutes.
  dist:
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-latest, macos-latest, windows-latest]
    env:
      QT_QPA_PLATFORM: offscreen
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - name: Qt's system libraries (Linux)
        if: runner.os == 'Linux'
        run: |
          sudo apt-get update
          sudo apt-get install -y libegl1 libgl1 libxkbcommon0 libxcb-cursor0 libfontconfig1 libdbus-1-3
      - name: make dist-test
        if: runner.os != 'Windows'
        run: make dist-test
      - name: build and smoke-test (Windows)
        if: runner.os == 'Windows'
        shell: bash
        run: |
          python -m venv .venv
          .venv/Scripts/python -m pip install -e '.[test,dist]'
          .venv/Scripts/python -m build --outdir dist .
          .venv/Scripts/python -m PyInstaller --noconfirm --clean --distpath dist --workpath build/pyinstaller packaging/polyform.spec
          .venv/Scripts/python packaging/smoke_test.py
      - uses: actions/upload-artifact@v4
        with:
          name: dist-${{ matrix.os }}
          path: |
            dist/*.whl
            dist/*.tar.gz
            dist/polyform/

# Wheel, sdist and the standalone app, then their smoke test (make dist-test), per platform.
name: dist

on:
  push:
    tags: ["v*"]
  workflow_dispatch:

jobs:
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

# Render regression check, split over two machines and merged into one report.
# Each shard runs the README's two install commands ("Use it in your project"),
# checks its half of the work units, and uploads its harness-out/; the merge job
# downloads them all, runs `harness merge`, and uploads the merged report.
name: render-regression

on:
  push:
  pull_request:

permissions:
  contents: read

jobs:
  check:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install OSMesa
        run: sudo apt-get update -qq && sudo apt-get install -y -qq libosmesa6
      - name: Install the harness (the README's two commands)
        run: |
          python -m pip install .
          python -m pip install PyOpenGL==3.1.10
      - name: Check shard ${{ matrix.shard }} of 2
        run: harness check -j 0 --shard ${{ matrix.shard }}/2 --out harness-out --junit harness-out/junit.xml
      - name: Upload this shard's evidence
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: harness-out-${{ matrix.shard }}
          path: harness-out/
          include-hidden-files: true
          if-no-files-found: error

  merge:
    needs: check
    if: always()
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the harness
        run: |
          python -m pip install .
          python -m pip install PyOpenGL==3.1.10
      - uses: actions/download-artifact@v4
        with:
          pattern: harness-out-*
          path: shards
      - name: Merge the shards
        run: harness merge shards/harness-out-1 shards/harness-out-2 --out harness-out
      - name: Upload the merged report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: harness-report
          path: harness-out/
          include-hidden-files: true

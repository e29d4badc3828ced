# Render regression check, split over two machines and merged into one report.
# Every job runs in the Debian 12 container the committed goldens were made on
# (Mesa 22.3.6 llvmpipe, Python 3.11), pinned by digest, and sets up as the
# README's `make check` does: scripts/bootstrap.sh, which installs libosmesa6 with
# apt and the exact pins of requirements/ into .venv.  Each shard checks its half
# of the work units and uploads its harness-out/; the merge job downloads them all,
# runs `harness merge`, and uploads the merged report.  tests/test_workflow.py holds
# this file to the container and to the Makefile's set-up.
name: render-regression

on:
  push:
  pull_request:

permissions:
  contents: read

jobs:
  check:
    runs-on: ubuntu-latest
    # debian:bookworm-20251020 (Debian 12.12)
    container:
      image: debian:12.12@sha256:26f2a7cab45014541c65f9d140ccfa6aaefbb49686c6759bea9c6f7f5bb3d72f
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2]
    steps:
      - name: Install what the set-up needs
        run: |
          apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
            python3 python3-venv git ca-certificates
      - uses: actions/checkout@v4
      - name: Set up as make check does (libosmesa6, .venv with the pins)
        run: bash scripts/bootstrap.sh runtime
      - name: Check shard ${{ matrix.shard }} of 2
        run: .venv/bin/harness check -j 0 --shard ${{ matrix.shard }}/2 --out harness-out --junit harness-out/junit.xml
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
    container:
      image: debian:12.12@sha256:26f2a7cab45014541c65f9d140ccfa6aaefbb49686c6759bea9c6f7f5bb3d72f
    steps:
      - name: Install what the set-up needs
        run: |
          apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
            python3 python3-venv git ca-certificates
      - uses: actions/checkout@v4
      - name: Set up as make check does (libosmesa6, .venv with the pins)
        run: bash scripts/bootstrap.sh runtime
      - uses: actions/download-artifact@v4
        with:
          pattern: harness-out-*
          path: shards
      - name: Merge the shards
        run: .venv/bin/harness merge shards/harness-out-1 shards/harness-out-2 --out harness-out
      - name: Upload the merged report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: harness-report
          path: harness-out/
          include-hidden-files: true

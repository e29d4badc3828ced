"""Offscreen rendering regression harness for rotations.

The package is a stack of subpackages, one layer each, highest first:
:mod:`harness.cli` and :mod:`harness.pytest_plugin`, :mod:`harness.run`,
:mod:`harness.results`, :mod:`harness.store`, :mod:`harness.judge`,
:mod:`harness.render`, :mod:`harness.scene` (what scene scripts import), then
:mod:`harness.geometry` and :mod:`harness.files`; ``docs/architecture.md`` says
what each one holds.

Importing ``harness`` itself imports none of them (so it never starts OpenGL
and never imports pytest).
"""

__version__ = "0.1.0"

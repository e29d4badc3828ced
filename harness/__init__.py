"""Offscreen rendering regression harness for rotations.

The package is a set of small modules, each imported on its own:

* :mod:`harness.geometry.quaternion` and :mod:`harness.geometry.matrices`: two independent ways
  to rotate, which every scene renders side by side;
* :mod:`harness.scene.scene`, :mod:`harness.render.renderer`, :mod:`harness.judge.compare`,
  :mod:`harness.store.golden` and :mod:`harness.run.runner`: scenes, headless rendering,
  image comparison, the golden store and the check/update job;
* :mod:`harness.cli`: the ``harness`` command.

Importing ``harness`` itself imports none of them (so it never starts OpenGL
and never imports pytest).
"""

__version__ = "0.1.0"

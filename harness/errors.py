"""The harness's exceptions: each message names the file, scene or argument at fault."""

from __future__ import annotations


class HarnessError(Exception):
    """Base class: a problem the harness reports in one line instead of a traceback."""


class SceneError(HarnessError):
    """A scene script cannot be loaded, or declares something invalid."""


class GoldenError(HarnessError):
    """A golden file is missing, unreadable, corrupt or of the wrong size or channels."""


class ImageFileError(HarnessError):
    """An image file cannot be read or written."""


class RendererUnavailable(HarnessError):
    """The OpenGL backend cannot be started."""


class UsageError(HarnessError):
    """The command line asks for something that cannot be done (exit status 2)."""

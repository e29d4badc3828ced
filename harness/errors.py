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


class RenderFailed(HarnessError):
    """A render was lost: its process failed or died (:mod:`harness.render.render_process`)."""


class UsageError(HarnessError):
    """The command line asks for something that cannot be done (exit status 2)."""


class UpdateInterrupted(KeyboardInterrupt):
    """Ctrl-C during ``update``: each scene's goldens are wholly old or wholly new."""

    def __init__(self, updated: tuple[str, ...]) -> None:
        super().__init__()
        self.updated = updated

    def state(self) -> str:
        """What the interrupted update left, truthfully, in one line."""
        if not self.updated:
            return "no scene's goldens were changed"
        return (
            f"the goldens of {', '.join(self.updated)} are updated (each scene whole); "
            "every other scene's are unchanged"
        )

"""Putting a scene's new folder in place of the old in one step, and finishing what a killed
update began.

An update builds a scene's complete new folder beside ``golden/<scene>/``
(:func:`staging_folder`); :func:`swap_in` puts it in place with two renames,
:func:`recover`, which every writer runs first, finishes or removes what a killed update
left, and :func:`reading` holds a scene's folder for a ``check`` while it judges it.  The
design, and why a scene is always wholly old or wholly new: ``docs/internals.md``,
"How a scene folder is swapped".
"""

from __future__ import annotations

import fcntl
import os
import secrets
import shutil
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from harness.errors import GoldenError, SceneError
from harness.files.atomic import STAGED_PREFIX, fsync_folder
from harness.scene.names import check_name

STAGED, OLD = ".harness-staged-", ".harness-old-"
LEGACY_STAGED = STAGED_PREFIX  # files of updates made before scene folders were swapped whole
READERS_WAIT_S = 60.0
_POLL_S = 0.02

# Step names, in order, for replacing, first writing and removing a scene's folder.
# ``on_step`` is called with each one just before it.
EXCHANGE_STEPS = ("move-old-aside", "move-new-in", "remove-old")
CREATE_STEPS = ("move-new-in",)
REMOVE_STEPS = ("move-old-aside", "remove-old")


def _no_fault(step: str) -> None:
    """Between the steps of a commit nothing happens (tests replace :data:`on_step`)."""


on_step: Callable[[str], None] = _no_fault


def new_token() -> str:
    """A name part unique to one update: no two updates ever touch each other's files."""
    return f"{os.getpid()}-{secrets.token_hex(4)}"


def staging_folder(root: Path, scene: str, token: str) -> Path:
    return root / f"{STAGED}{scene}-{token}"


def swap_in(root: Path, scene: str, staged: Path | None, token: str) -> None:
    """Make the complete folder ``staged`` the scene's folder in one step (``None``: remove
    the scene's folder).  The caller holds the golden lock and has flushed ``staged``'s files."""
    live, old = root / scene, root / f"{OLD}{scene}-{token}"
    if staged is not None:
        fsync_folder(staged)
    with _exclusive(live):
        with _flocked(root, fcntl.LOCK_EX):  # no check opens the scene between the renames
            aside = os.path.lexists(live)
            if aside:
                on_step("move-old-aside")
                os.rename(live, old)
            if staged is not None:
                try:
                    on_step("move-new-in")
                except BaseException:
                    if aside:  # the old folder is aside: the new one goes in, even on Ctrl-C
                        os.rename(staged, live)
                    raise
                os.rename(staged, live)
        fsync_folder(root)
        if os.path.lexists(old):
            on_step("remove-old")
            remove_tree(old)
    fsync_folder(root)


def recover(root: Path) -> list[str]:
    """Finish what killed updates left in ``root``; say what was done.

    Under the golden lock: a scene killed between its two renames gets its
    new folder, and every other staged or old name is removed, as are the
    ``.staged-*`` files older versions left inside scene folders.
    """
    done: list[str] = []
    if not root.is_dir():
        return done
    for old in sorted(root.glob(f"{OLD}*")):
        token_part = old.name.removeprefix(OLD)
        scene, staged = token_part.rsplit("-", 2)[0], root / f"{STAGED}{token_part}"
        if _valid_scene(scene) and staged.is_dir() and not os.path.lexists(root / scene):
            os.rename(staged, root / scene)
            done.append(f"finished the interrupted update of {scene}: its new goldens are in place")
    leftovers = [p for p in root.iterdir() if p.name.startswith((STAGED, OLD))]
    for folder in root.iterdir():
        if folder.is_dir() and not folder.is_symlink() and _valid_scene(folder.name):
            leftovers += folder.glob(f"{LEGACY_STAGED}*")
    for leftover in leftovers:
        remove_tree(leftover)
    if leftovers:
        done.append(f"removed {len(leftovers)} leftovers of interrupted updates")
    fsync_folder(root)
    return done


@contextmanager
def reading(folder: Path) -> Iterator[None]:
    """Hold the scene folder as it is now: no update swaps it out while the block runs."""
    while True:
        with _flocked(folder.parent, fcntl.LOCK_SH):  # never between a swap's two renames
            descriptor = _open_folder(folder)
        if descriptor is None:
            yield  # no folder: nothing to hold
            return
        try:
            fcntl.flock(descriptor, fcntl.LOCK_SH)
            if _same(descriptor, folder):
                yield
                return
        finally:
            os.close(descriptor)  # the name moved while we waited: open the new folder


def remove_tree(path: Path) -> None:
    """Delete ``path`` and, if it is a real folder, everything in it; never follows a link."""
    if path.is_symlink() or not path.is_dir():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path)  # on Linux rmtree never follows symbolic links inside


def _valid_scene(name: str) -> bool:
    try:
        check_name("scene", name)
    except SceneError:
        return False
    return True


def _open_folder(folder: Path, flags: int = 0) -> int | None:
    try:
        return os.open(folder, os.O_RDONLY | os.O_DIRECTORY | flags)
    except OSError:
        return None


def _same(descriptor: int, folder: Path) -> bool:
    try:
        now = os.stat(folder)
    except OSError:
        return False
    held = os.fstat(descriptor)
    return (now.st_dev, now.st_ino) == (held.st_dev, held.st_ino)


@contextmanager
def _flocked(folder: Path, operation: int) -> Iterator[None]:
    """Hold ``flock(operation)`` on ``folder`` for the block (nothing, if it is not a folder)."""
    descriptor = _open_folder(folder)
    if descriptor is None:
        yield
        return
    try:
        fcntl.flock(descriptor, operation)
        yield
    finally:
        os.close(descriptor)


@contextmanager
def _exclusive(live: Path) -> Iterator[None]:
    """Wait until no check reads ``live``, and keep new ones out until the block ends."""
    descriptor = _open_folder(live, os.O_NOFOLLOW)
    if descriptor is None:
        yield  # no folder yet (or not a real one): there is no reader to wait for
        return
    try:
        deadline = time.monotonic() + READERS_WAIT_S
        while True:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    raise GoldenError(
                        f"{live}: a check has been reading this scene for "
                        f"{READERS_WAIT_S:.0f} s; its goldens were not changed, run update again"
                    ) from None
                time.sleep(_POLL_S)
        yield
    finally:
        os.close(descriptor)

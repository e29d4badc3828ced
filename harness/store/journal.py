"""Swapping a whole scene folder in one atomic step, and finishing what a killed swap began.

The design.  A scene's goldens are the folder ``golden/<scene>/``: its frame
files and its ``manifest.json``.  An update never edits that folder.  It
builds the complete new folder beside it, under a name unique to the update
(``golden/.harness-staged-<scene>-<pid>-<random>``): frames whose files stay
the same are hard links to the current files (so they are not rewritten),
the rest are written anew, then every file and the folder are ``fsync``'ed.
The commit is then one ``renameat2(RENAME_EXCHANGE)`` of the two folders
(:func:`swap_in`), after which the old folder, now under the staged name, is
removed and the golden root is ``fsync``'ed.  A scene seen by anyone at any
moment is wholly the old folder or wholly the new: there is no instant at
which a name points at a half-made folder, and a kill at any step leaves at
most a staged or trash folder that the next update deletes (:func:`recover`).

Where the kernel or the file system cannot exchange two names, the same
steps are journaled: ``golden/.harness-journal-<scene>-<token>.json`` is
written (and flushed) naming the complete staged folder before the old one
is moved aside; :func:`recover` then rolls forward any swap whose journal
exists (the new folder is complete, so it is put in place), and deletes the
leftovers of every other one.  Only then may the scene be briefly absent,
and a reader that finds it absent while a journal names it waits for it.

Readers (``check``) hold a shared ``flock`` on the scene folder they judge
(:func:`reading`); :func:`swap_in` takes the exclusive lock on the old folder
before the exchange and keeps it until the old folder is gone, so a check
that began on the old folder finishes on it, and one that opened it just
before the swap notices the name moved and opens the new one.

Writers are one at a time (:mod:`harness.store.lock`), so :func:`recover` may
treat every staged, trash or journal name it finds as a dead update's.
``on_step`` is called between the steps of a commit with the step's name;
it does nothing, except in the fault-injection tests, which kill or raise
there.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import json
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

PREFIX = ".harness-"
STAGED, TRASH, JOURNAL = f"{PREFIX}staged-", f"{PREFIX}trash-", f"{PREFIX}journal-"
LEGACY_STAGED = STAGED_PREFIX  # files of updates made before scene folders were swapped whole
READERS_WAIT_S = 60.0
JOURNAL_WAIT_S = 5.0
_POLL_S = 0.02

# Step names, in order, for an exchange, a fallback (journaled) swap, a first
# write and a removal.  ``on_step`` is called with each one just before it.
EXCHANGE_STEPS = ("exchange", "remove-old")
JOURNAL_STEPS = ("write-journal", "move-old-aside", "move-new-in", "remove-old", "remove-journal")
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
    live = root / scene
    if staged is not None:
        fsync_folder(staged)
    with _exclusive(live):
        if staged is None:
            trash = root / f"{TRASH}{scene}-{token}"
            _step("move-old-aside")
            os.rename(live, trash)
            fsync_folder(root)
            _step("remove-old")
            remove_tree(trash)
        elif not os.path.lexists(live):
            _step("move-new-in")
            _rename_noreplace(staged, live)
        elif _exchange(staged, live):
            fsync_folder(root)
            _step("remove-old")
            remove_tree(staged)  # the old folder, now under the staged name
        else:
            _journaled_swap(root, scene, staged, live, token)
    fsync_folder(root)


def recover(root: Path) -> list[str]:
    """Finish or undo what killed updates left in ``root``; say what was done.

    Under the golden lock: a journaled swap is rolled forward, every other
    staged, trash or journal name is removed, and so are the ``.staged-*``
    files older versions left inside scene folders.
    """
    done: list[str] = []
    if not root.is_dir():
        return done
    for journal in sorted(root.glob(f"{JOURNAL}*.json")):
        done += _roll_forward(root, journal)
    leftovers = [p for p in root.iterdir() if p.name.startswith((STAGED, TRASH, JOURNAL))]
    for scene_folder in _scene_folders(root):
        leftovers += [p for p in scene_folder.iterdir() if p.name.startswith(LEGACY_STAGED)]
    for leftover in leftovers:
        remove_tree(leftover)
    if leftovers:
        done.append(f"removed {len(leftovers)} leftovers of interrupted updates")
    fsync_folder(root)
    return done


@contextmanager
def reading(folder: Path) -> Iterator[None]:
    """Hold the scene folder as it is now: no update swaps it out while the block runs."""
    deadline = time.monotonic() + JOURNAL_WAIT_S
    while True:
        try:
            descriptor = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
        except OSError:
            if _journaled(folder) and time.monotonic() < deadline:
                time.sleep(_POLL_S)  # a fallback swap is putting the new folder in place
                continue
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


def _journaled_swap(root: Path, scene: str, staged: Path, live: Path, token: str) -> None:
    trash = root / f"{TRASH}{scene}-{token}"
    journal = root / f"{JOURNAL}{scene}-{token}.json"
    _step("write-journal")
    document = {"scene": scene, "staged": staged.name, "trash": trash.name}
    with open(journal, "x", encoding="utf-8") as stream:  # a torn one is a leftover: nothing
        stream.write(json.dumps(document) + "\n")  # has moved before it is complete
        stream.flush()
        os.fsync(stream.fileno())
    fsync_folder(root)
    _step("move-old-aside")
    os.rename(live, trash)
    _step("move-new-in")
    os.rename(staged, live)
    fsync_folder(root)
    _step("remove-old")
    remove_tree(trash)
    _step("remove-journal")
    journal.unlink()


def _roll_forward(root: Path, journal: Path) -> list[str]:
    try:
        document = json.loads(journal.read_text(encoding="utf-8"))
        scene = check_name("scene", document["scene"])
        staged, trash = root / document["staged"], root / document["trash"]
    except Exception:  # anything else is not a journal this harness wrote
        return []  # removed with the leftovers
    live = root / scene
    if not os.path.lexists(live) and staged.is_dir():
        os.rename(staged, live)
        fsync_folder(root)
        return [f"finished the interrupted update of {scene}: its new goldens are in place"]
    if not os.path.lexists(live) and trash.is_dir():
        os.rename(trash, live)
        fsync_folder(root)
        return [f"undid the interrupted update of {scene}: its old goldens are back"]
    return []


def _scene_folders(root: Path) -> list[Path]:
    folders = []
    for path in sorted(root.iterdir()):
        if path.is_dir() and not path.is_symlink() and _valid_scene(path.name):
            folders.append(path)
    return folders


def _valid_scene(name: str) -> bool:
    try:
        check_name("scene", name)
    except SceneError:
        return False
    return True


def _journaled(folder: Path) -> bool:
    return any(folder.parent.glob(f"{JOURNAL}{folder.name}-*.json"))


def _same(descriptor: int, folder: Path) -> bool:
    try:
        now = os.stat(folder)
    except OSError:
        return False
    held = os.fstat(descriptor)
    return (now.st_dev, now.st_ino) == (held.st_dev, held.st_ino)


@contextmanager
def _exclusive(live: Path) -> Iterator[None]:
    """Wait until no check reads ``live``, and keep new ones out until the block ends."""
    try:
        descriptor = os.open(live, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW)
    except OSError:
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


def _step(name: str) -> None:
    on_step(name)


_AT_FDCWD = -100
_RENAME_NOREPLACE, _RENAME_EXCHANGE = 1, 2
_UNSUPPORTED = {errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP}


def _renameat2(source: Path, target: Path, flags: int) -> bool:
    """``renameat2(2)``; ``False`` where the C library or the file system lacks it."""
    function = getattr(_libc(), "renameat2", None)
    if function is None:
        return False
    function.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
    function.argtypes += [ctypes.c_uint]
    result = function(_AT_FDCWD, os.fsencode(source), _AT_FDCWD, os.fsencode(target), flags)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in _UNSUPPORTED:
        return False
    raise OSError(code, os.strerror(code), str(source), None, str(target))


def _exchange(staged: Path, live: Path) -> bool:
    _step("exchange")
    return _renameat2(staged, live, _RENAME_EXCHANGE)


def _rename_noreplace(source: Path, target: Path) -> None:
    if not _renameat2(source, target, _RENAME_NOREPLACE):
        os.rename(source, target)  # the golden lock keeps anyone else from making ``target``


_LIBC: ctypes.CDLL | None = None


def _libc() -> ctypes.CDLL:
    global _LIBC
    if _LIBC is None:
        _LIBC = ctypes.CDLL(None, use_errno=True)
    return _LIBC

"""A folder handed out as a zip (a CI artifact), unpacked only when every member is safe.

:func:`unpacked` reads a zip of a folder's contents (as GitHub Actions' ``upload-artifact``
hands one back) into a fresh temporary folder, trusting nothing in it: every member a
regular file or a folder, under a relative name inside the folder, named once, within the
size caps, its declared size and compression ratio checked before a byte is inflated.  A
zip that breaks a rule is refused whole, in one line naming the zip and the member,
before anything is written.
"""

from __future__ import annotations

import shutil
import stat
import tempfile
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path, PurePosixPath

from harness.errors import HarnessError

#: The most one member may inflate to: twice the largest image file the harness reads.
MAX_MEMBER_BYTES = 1 << 30
#: The most the whole zip may inflate to.
MAX_TOTAL_BYTES = 4 << 30
#: The most a member over :data:`RATIO_FROM_BYTES` may inflate per byte stored.  What a
#: check writes is compressed already (PNG, EXR) or JSON text; deflate's own limit is
#: about 1,000, which only a bomb's runs of one byte approach.
MAX_RATIO = 100
RATIO_FROM_BYTES = 1 << 20
MAX_MEMBERS = 100_000
_CHUNK = 1 << 20


class ZipRefused(HarnessError):
    """A zip that is not a plain folder's contents (the message names the zip and member)."""


def is_zip(path: Path) -> bool:
    """Whether ``path`` is a regular file that holds a zip archive."""
    return path.is_file() and zipfile.is_zipfile(path)


@contextmanager
def unpacked(path: Path) -> Iterator[Path]:
    """The zip at ``path`` unpacked into a temporary folder, removed after the block."""
    folder = Path(tempfile.mkdtemp(prefix="harness-zip-"))
    try:
        try:
            with zipfile.ZipFile(path) as archive:
                members = _checked(path, archive)
                for member in members:
                    _extract(path, archive, member, folder)
        except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError, OSError) as exc:
            raise ZipRefused(f"{path}: not a readable zip: {exc}") from None
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _checked(path: Path, archive: zipfile.ZipFile) -> list[zipfile.ZipInfo]:
    """Every member, each one checked; the first that breaks a rule raises."""
    members = archive.infolist()
    if len(members) > MAX_MEMBERS:
        raise ZipRefused(f"{path}: holds {len(members)} members; at most {MAX_MEMBERS} are read")
    seen: set[str] = set()
    total = 0
    for member in members:
        name = member.filename
        where = f"{path}: member {name!r}"
        pure = PurePosixPath(name)
        if "\\" in name or pure.is_absolute() or ":" in name.partition("/")[0]:
            raise ZipRefused(f"{where} has an absolute name")
        if any(part == ".." for part in pure.parts):
            raise ZipRefused(f"{where} leaves the folder (..)")
        if any(not 0x20 <= ord(c) != 0x7F for c in name):
            raise ZipRefused(f"{where} holds a control character")
        mode = member.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise ZipRefused(f"{where} is a symbolic link")
        if stat.S_IFMT(mode) not in (0, stat.S_IFREG, stat.S_IFDIR):  # 0: no Unix type
            raise ZipRefused(f"{where} is not a regular file")
        key = str(pure)
        if key in seen:
            raise ZipRefused(f"{where} is named twice")
        seen.add(key)
        if member.is_dir():
            continue
        if member.file_size > MAX_MEMBER_BYTES:
            raise ZipRefused(f"{where} inflates to {member.file_size} bytes, over the cap")
        if (
            member.file_size > RATIO_FROM_BYTES
            and member.file_size > MAX_RATIO * member.compress_size
        ):
            raise ZipRefused(f"{where} inflates {member.file_size} bytes from "
                             f"{member.compress_size}: a decompression bomb")  # fmt: skip
        total += member.file_size
        if total > MAX_TOTAL_BYTES:
            raise ZipRefused(f"{path}: inflates to more than {MAX_TOTAL_BYTES} bytes")
    return members


def _extract(path: Path, archive: zipfile.ZipFile, member: zipfile.ZipInfo, into: Path) -> None:
    """Write one checked member, counting what it inflates to (a size can lie)."""
    target = into.joinpath(*PurePosixPath(member.filename).parts)
    if member.is_dir():
        target.mkdir(parents=True, exist_ok=True)
        return
    target.parent.mkdir(parents=True, exist_ok=True)
    written = 0
    with archive.open(member) as source, target.open("xb") as sink:
        while chunk := source.read(_CHUNK):
            written += len(chunk)
            if written > member.file_size:
                raise ZipRefused(
                    f"{path}: member {member.filename!r} inflates past the size it declares"
                )
            sink.write(chunk)

"""Reading files that may be hostile: only regular files, and never more than a cap.

A golden folder is data anyone can commit to, so a "PNG" may be a FIFO
(reading it blocks for ever), a symbolic link to ``/dev/zero`` (reading it
never ends), or simply huge.  Every file the harness hashes, parses or
decodes is first opened non-blocking, checked with ``fstat`` to be a regular
file no larger than its cap, and then read no further than the cap, so a
file that grows while it is read is refused too.
"""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

from harness.errors import HarnessError

MAX_FILE_BYTES = 256 * 2**20  # far above any golden of the largest scene size
_CHUNK = 2**20


class FileRefused(HarnessError):
    """A file is not a regular file, is too large, or cannot be opened."""


def check_regular_file(path: Path, limit: int = MAX_FILE_BYTES) -> int:
    """The size of ``path`` if it is a readable regular file of at most ``limit`` bytes."""
    descriptor = _open(path)
    try:
        return _checked_size(path, descriptor, limit)
    finally:
        os.close(descriptor)


def read_bounded(path: Path, limit: int = MAX_FILE_BYTES) -> bytes:
    """All bytes of the regular file ``path``; refused beyond ``limit`` bytes."""
    descriptor = _open(path)
    try:
        _checked_size(path, descriptor, limit)
        chunks, total = [], 0
        while chunk := os.read(descriptor, _CHUNK):
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise FileRefused(f"{path}: grew past {limit} bytes while being read")
        return b"".join(chunks)
    finally:
        os.close(descriptor)


def read_head(path: Path, count: int, limit: int = MAX_FILE_BYTES) -> bytes:
    """The first ``count`` bytes of the regular file ``path`` (all of it, if shorter);
    refused, as :func:`read_bounded` refuses, beyond ``limit`` bytes."""
    descriptor = _open(path)
    try:
        _checked_size(path, descriptor, limit)
        chunks, total = [], 0
        while total < count and (chunk := os.read(descriptor, count - total)):
            chunks.append(chunk)
            total += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(descriptor)


def sha256_bounded(path: Path, limit: int = MAX_FILE_BYTES) -> str:
    """The SHA-256 of the regular file ``path``, read in chunks; refused beyond ``limit``."""
    digest, total = hashlib.sha256(), 0
    descriptor = _open(path)
    try:
        _checked_size(path, descriptor, limit)
        while chunk := os.read(descriptor, _CHUNK):
            digest.update(chunk)
            total += len(chunk)
            if total > limit:
                raise FileRefused(f"{path}: grew past {limit} bytes while being read")
    finally:
        os.close(descriptor)
    return digest.hexdigest()


def _open(path: Path) -> int:
    try:  # O_NONBLOCK: opening a FIFO for reading must not wait for a writer
        return os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileRefused(f"{path}: no such file") from None
    except OSError as exc:
        raise FileRefused(f"{path}: cannot be opened: {exc.strerror or exc}") from None


def _checked_size(path: Path, descriptor: int, limit: int) -> int:
    info = os.fstat(descriptor)
    if not stat.S_ISREG(info.st_mode):
        raise FileRefused(f"{path}: is {_kind(info.st_mode)}, not a regular file")
    if info.st_size > limit:
        raise FileRefused(f"{path}: is {info.st_size} bytes, more than the {limit} allowed")
    os.set_blocking(descriptor, True)
    return info.st_size


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "a special file"

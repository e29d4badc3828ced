"""harness.files.bounded_files: a FIFO, a device or a huge file is refused, never read for ever."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

from harness.files.bounded_files import (
    FileRefused,
    check_regular_file,
    read_bounded,
    read_head,
    sha256_bounded,
)


def test_a_regular_file_is_read_and_hashed(tmp_path: Path) -> None:
    path = tmp_path / "a.bin"
    path.write_bytes(b"x" * 3_000_000)  # more than one chunk
    assert check_regular_file(path) == 3_000_000
    assert read_bounded(path) == b"x" * 3_000_000
    assert sha256_bounded(path) == hashlib.sha256(b"x" * 3_000_000).hexdigest()


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    fifo = tmp_path / "a.png"
    os.mkfifo(fifo)
    for read in (check_regular_file, read_bounded, sha256_bounded):
        with pytest.raises(FileRefused, match=r"a\.png: is a FIFO, not a regular file"):
            read(fifo)


def test_a_link_to_a_device_or_a_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "zero.png").symlink_to("/dev/zero")
    with pytest.raises(FileRefused, match="is a character device"):
        read_bounded(tmp_path / "zero.png")
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(FileRefused, match="is a folder"):
        sha256_bounded(tmp_path / "folder.png")
    with pytest.raises(FileRefused, match="no such file"):
        read_bounded(tmp_path / "none.png")


def test_a_file_over_the_cap_is_refused_before_it_is_read(tmp_path: Path) -> None:
    path = tmp_path / "big.bin"
    path.write_bytes(b"x" * 101)
    with pytest.raises(FileRefused, match="is 101 bytes, more than the 100 allowed"):
        read_bounded(path, limit=100)
    assert read_bounded(path, limit=101) == b"x" * 101


def test_the_head_of_a_file_is_read_no_further(tmp_path: Path) -> None:
    path = tmp_path / "f"
    path.write_bytes(b"0123456789")
    assert read_head(path, 4) == b"0123"
    assert read_head(path, 64) == b"0123456789"
    with pytest.raises(FileRefused, match="not a regular file"):
        read_head(tmp_path, 4)
    with pytest.raises(FileRefused, match="more than the 5 allowed"):
        read_head(path, 4, limit=5)

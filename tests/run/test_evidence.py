"""harness.run.evidence: the --out folder, refused unless it is ours, and the images left in it."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from harness.errors import UsageError
from harness.files.image_files import read_exr, read_png, write_png
from harness.files.out_folder import MARKER
from harness.judge.compare import diff_image
from harness.render.image import RenderedImage
from harness.run.evidence import EvidenceFolder
from harness.scene.tolerance import Tolerance


def image(value: int) -> RenderedImage:
    color = np.zeros((16, 16, 3), np.uint8)
    depth = np.zeros((16, 16), np.float32)
    color[4:12, 4:12], depth[4:12, 4:12] = value, 5.0
    return RenderedImage(color=color, depth=depth)


def test_a_folder_inside_the_goldens_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="never written inside the golden folder"):
        EvidenceFolder(tmp_path / "golden" / "out", golden_root=tmp_path / "golden")
    with pytest.raises(UsageError, match="never written inside"):
        EvidenceFolder(tmp_path / "golden", golden_root=tmp_path / "golden")


def test_a_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "out").write_text("mine")
    with pytest.raises(UsageError, match="exists and is not a folder"):
        EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")


def test_a_folder_of_someone_else_is_refused_and_left_alone(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(UsageError, match="not empty and was not made by harness"):
        EvidenceFolder(out, golden_root=tmp_path / "golden")
    assert (out / "notes.txt").read_text() == "mine"


def test_reset_empties_our_own_folder_and_marks_it(tmp_path: Path) -> None:
    out = tmp_path / "out"
    folder = EvidenceFolder(out, golden_root=tmp_path / "golden")  # absent: fine
    folder.reset()
    assert [p.name for p in out.iterdir()] == [MARKER]
    (out / "scene").mkdir()
    (out / "scene" / "old.png").write_bytes(b"old")
    again = EvidenceFolder(out, golden_root=tmp_path / "golden")  # marked: ours to empty
    again.reset()
    assert [p.name for p in out.iterdir()] == [MARKER]


def test_an_empty_folder_is_accepted(tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden").reset()
    assert (tmp_path / "out" / MARKER).is_file()


def test_frame_without_a_golden_writes_the_actual_images_only(tmp_path: Path) -> None:
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    found = folder.frame("spin", "f1", image(200), None, Tolerance())
    assert found.actual == tmp_path / "out" / "spin" / "f1.actual.png"
    assert (found.golden, found.diff) == (None, None)
    color = read_png(found.actual)
    np.testing.assert_array_equal(color, image(200).color)
    assert sorted(p.name for p in (tmp_path / "out" / "spin").iterdir()) == [
        "f1.actual.depth.exr",
        "f1.actual.png",
    ]


def test_frame_with_a_golden_writes_actual_expected_and_diff(tmp_path: Path) -> None:
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    actual, expected = image(200), image(100)
    found = folder.frame("spin", "f1", actual, expected, Tolerance())
    folder.finish()
    assert found.golden is not None
    assert found.actual is not None
    assert found.diff is not None
    np.testing.assert_array_equal(read_png(found.golden), expected.color)
    np.testing.assert_array_equal(read_png(found.actual), actual.color)
    np.testing.assert_array_equal(read_png(found.diff), diff_image(actual, expected, Tolerance()))
    # the golden's depth too, so that a downloaded out folder alone shows the depth difference
    kept_depth = tmp_path / "out" / "spin" / "f1.expected.depth.exr"
    np.testing.assert_array_equal(read_exr(kept_depth), expected.depth)


def test_a_kept_render_is_written_as_a_golden_is_and_its_hashes_are_its_files(
    tmp_path: Path,
) -> None:
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    found = folder.frame("spin", "f1", image(200), image(100), Tolerance())
    assert found.actual is not None
    assert found.actual_hashes is not None
    reference = tmp_path / "reference.png"
    write_png(reference, image(200).color)  # the encoding goldens get
    assert found.actual.read_bytes() == reference.read_bytes()
    assert found.actual_hashes.png_sha256 == hashlib.sha256(reference.read_bytes()).hexdigest()


def test_an_image_kept_by_several_checks_is_written_once(tmp_path: Path) -> None:
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    shared, first, second = image(100), image(150), image(200)
    one = folder.pair("spin", "a__vs__b", first, shared, Tolerance())
    two = folder.pair("spin", "a__vs__c", second, shared, Tolerance())
    folder.finish()
    assert one.golden is not None
    assert two.golden is not None
    assert one.golden != two.golden  # each check names its own file ...
    assert one.golden.samefile(two.golden)  # ... and the second is a link to the first
    for kept in (one, two):
        assert kept.golden is not None
        np.testing.assert_array_equal(read_png(kept.golden), shared.color)
    assert one.actual is not None
    assert two.actual is not None
    assert not one.actual.samefile(two.actual)  # other images: files of their own
    np.testing.assert_array_equal(read_png(two.actual), second.color)


def test_equal_pixels_of_another_image_are_written_again(tmp_path: Path) -> None:
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    one = folder.pair("spin", "a", image(100), None, Tolerance())
    two = folder.pair("spin", "b", image(100), None, Tolerance())
    folder.finish()
    assert one.actual is not None
    assert two.actual is not None
    assert not one.actual.samefile(two.actual)
    assert one.actual.read_bytes() == two.actual.read_bytes()


def test_pictures_are_written_beside_the_caller_and_complete_after_finish(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The byte thread writes them (harness.render.background); finish waits, and raises what a
    write raised."""
    import threading

    from harness.results.report.files import write_rgb

    writers: list[str] = []

    def recording(path: Path, pixels: NDArray[np.uint8]) -> None:
        writers.append(threading.current_thread().name)
        if path.name == "broken.actual.png":
            raise OSError(28, "No space left on device")
        write_rgb(path, pixels)

    monkeypatch.setattr("harness.run.evidence.write_rgb", recording)
    folder = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    folder.reset()
    found = folder.pair("spin", "a__vs__b", image(150), image(100), Tolerance())
    folder.finish()
    assert found.actual is not None
    assert found.diff is not None
    assert found.actual.is_file()
    assert found.diff.is_file()
    assert len(writers) == 3
    assert all(name.startswith("harness-bytes") for name in writers)
    folder.pair("spin", "broken", image(150), None, Tolerance())
    after = folder.pair("spin", "after", image(120), None, Tolerance())
    with pytest.raises(OSError, match="No space left"):
        folder.finish()
    assert after.actual is not None
    assert after.actual.is_file()  # finish waited for every job, not only up to the failure
    folder.finish()  # reported once

"""harness.render.image: a rendered frame and the hashes of its pixels."""

from __future__ import annotations

import hashlib
import pickle

import numpy as np

from harness.render.image import RenderedImage


def rendered(seed: int) -> RenderedImage:
    rng = np.random.default_rng(seed)
    color = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    return RenderedImage(color=color[::-1], depth=rng.random((48, 64), dtype=np.float32))


def test_the_hashes_cover_shape_dtype_and_c_order_bytes() -> None:
    image = rendered(1)
    expected = hashlib.sha256(b"(48, 64, 3)|u1")
    expected.update(np.ascontiguousarray(image.color).tobytes())
    assert image.color_sha256 == expected.hexdigest()
    expected = hashlib.sha256(b"(48, 64)<f4")
    expected.update(image.depth.tobytes())
    assert image.depth_sha256 == expected.hexdigest()


def test_hashing_in_background_gives_the_same_hashes_and_pickles_them_done() -> None:
    direct, early = rendered(2), rendered(2)
    early.hash_in_background()
    copy = pickle.loads(pickle.dumps(early))  # a worker's render on its way to the parent
    for image in (early, copy):
        assert (image.color_sha256, image.depth_sha256) == (
            direct.color_sha256,
            direct.depth_sha256,
        )
    assert "_pending_hashes" not in copy.__dict__
    assert copy.same_pixels(direct)


def test_same_pixels_is_bit_for_bit_whether_or_not_the_images_share_arrays() -> None:
    image = rendered(3)
    shared = RenderedImage(color=image.color, depth=image.depth)
    assert shared.same_pixels(image)
    depth = image.depth.copy()
    depth[1, 1] = np.nextafter(depth[1, 1], np.float32(np.inf))
    assert not RenderedImage(color=image.color, depth=depth).same_pixels(image)
    color = image.color.copy()
    color[0, 0, 2] ^= 1
    assert not RenderedImage(color=color, depth=image.depth).same_pixels(image)

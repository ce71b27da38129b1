import os

import numpy as np
import pytest

from generators import media


@pytest.mark.parametrize("shape,dtype", [((17, 23), np.uint8), ((17, 23, 3), np.uint8),
                                         ((17, 23, 4), np.uint8), ((9, 11), np.uint16)])
def test_png_round_trip_is_exact_and_deterministic(shape, dtype):
    rng = np.random.default_rng(0)
    pixels = rng.integers(0, np.iinfo(dtype).max, size=shape, dtype=dtype)
    data = media.encode_png(pixels)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data == media.encode_png(pixels.copy())
    back = media.decode_png(data)
    assert back.dtype == dtype and np.array_equal(back, pixels)


def test_png_keeps_rgb_order():
    pixels = np.zeros((2, 2, 3), np.uint8)
    pixels[..., 0] = 255  # pure red
    import io

    import PIL.Image

    decoded_by_pillow = np.asarray(PIL.Image.open(io.BytesIO(media.encode_png(pixels))))
    assert np.array_equal(decoded_by_pillow, pixels)


def test_png_rejects_float():
    with pytest.raises(ValueError):
        media.encode_png(np.zeros((4, 4), np.float32))


def test_exr_single_channel_is_exact_in_openexr_and_opencv():
    import cv2
    import OpenEXR

    depth = np.random.default_rng(1).uniform(0.1, 5.0, (31, 47)).astype(np.float32)
    depth[0, 0] = 0.0
    data = media.encode_exr(depth)
    assert np.array_equal(media.decode_exr(data), depth)
    assert os.environ.get("OPENCV_IO_ENABLE_OPENEXR") == "1"
    by_cv2 = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    assert by_cv2.dtype == np.float32 and np.array_equal(by_cv2, depth)
    import io

    with OpenEXR.File(io.BytesIO(data), separate_channels=True) as exr:
        channels = exr.channels()
        assert list(channels) == ["Y"]
        assert np.array_equal(channels["Y"].pixels, depth)
        assert exr.header()["compression"] == OpenEXR.ZIP_COMPRESSION


def test_exr_multi_channel_round_trip():
    normals = np.random.default_rng(2).normal(size=(8, 9, 3)).astype(np.float32)
    data = media.encode_exr(normals, ("X", "Y", "Z"))
    assert np.array_equal(media.decode_exr(data, ("X", "Y", "Z")), normals)
    with pytest.raises(ValueError):
        media.encode_exr(normals, ("Y",))

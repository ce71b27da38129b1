"""Encoding of images (PNG) and float maps (EXR) to bytes, and back.

PNG goes through OpenCV with a fixed compression level so that the bytes are a pure function of the
pixels. Float maps are written with OpenEXR, ZIP-compressed (lossless for float32), one channel per
named plane; single-channel maps are named ``Y`` because that is the only name OpenCV reads back.
"""

from __future__ import annotations

import io
import os

import numpy as np

os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
import cv2  # noqa: E402  (the variable above must be set before the import)

PNG_LEVEL = 6


def encode_png(pixels: np.ndarray) -> bytes:
    """Encode a HxW (grey), HxWx3 (RGB) or HxWx4 (RGBA) uint8/uint16 array as PNG."""
    if pixels.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"PNG needs uint8 or uint16 pixels, got {pixels.dtype}")
    if pixels.ndim == 3 and pixels.shape[2] == 3:
        pixels = cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR)
    elif pixels.ndim == 3 and pixels.shape[2] == 4:
        pixels = cv2.cvtColor(pixels, cv2.COLOR_RGBA2BGRA)
    elif pixels.ndim != 2:
        raise ValueError(f"PNG needs HxW, HxWx3 or HxWx4 pixels, got shape {pixels.shape}")
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(pixels), [cv2.IMWRITE_PNG_COMPRESSION, PNG_LEVEL])
    if not ok:
        raise ValueError("OpenCV could not encode the PNG")
    return buf.tobytes()


def decode_png(data: bytes) -> np.ndarray:
    """Decode PNG bytes to HxW, HxWx3 (RGB) or HxWx4 (RGBA), keeping the bit depth."""
    pixels = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if pixels is None:
        raise ValueError("not a PNG image")
    if pixels.ndim == 3 and pixels.shape[2] == 3:
        return cv2.cvtColor(pixels, cv2.COLOR_BGR2RGB)
    if pixels.ndim == 3 and pixels.shape[2] == 4:
        return cv2.cvtColor(pixels, cv2.COLOR_BGRA2RGBA)
    return pixels


def encode_exr(values: np.ndarray, channels: tuple[str, ...] = ("Y",)) -> bytes:
    """Encode a HxW (one channel) or HxWxC float32 map as a ZIP-compressed EXR file."""
    import OpenEXR

    values = np.asarray(values, dtype=np.float32)
    planes = values[..., None] if values.ndim == 2 else values
    if planes.ndim != 3 or planes.shape[2] != len(channels):
        raise ValueError(f"EXR map of shape {values.shape} does not match channels {channels}")
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    data = {name: np.ascontiguousarray(planes[..., i]) for i, name in enumerate(channels)}
    stream = io.BytesIO()
    with OpenEXR.File(header, data) as exr:
        exr.write(stream)
    return stream.getvalue()


def decode_exr(data: bytes, channels: tuple[str, ...] = ("Y",)) -> np.ndarray:
    """Decode EXR bytes written by `encode_exr` to float32 HxW (one channel) or HxWxC."""
    import OpenEXR

    with OpenEXR.File(io.BytesIO(data), separate_channels=True) as exr:
        stored = exr.channels()
        planes = [np.array(stored[name].pixels, dtype=np.float32) for name in channels]
    return planes[0] if len(planes) == 1 else np.stack(planes, axis=-1)

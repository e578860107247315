"""The visual prompt: four coloured arrows on the image, one per image direction, and a legend."""

from __future__ import annotations

import base64
import io

import numpy as np
from PIL import Image, ImageDraw

# colour name, RGB, image direction the arrow points to
ARROWS: tuple[tuple[str, tuple[int, int, int], str], ...] = (
    ("red", (230, 40, 40), "left"),
    ("green", (40, 190, 60), "right"),
    ("blue", (50, 90, 240), "up"),
    ("yellow", (245, 210, 30), "down"),
)


def draw_arrows(rgb: np.ndarray) -> np.ndarray:
    """A copy of the HxWx3 uint8 image with the four arrows from the centre outwards and a legend."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an HxWx3 uint8 RGB image, got {rgb.shape} {rgb.dtype}")
    image = Image.fromarray(rgb.copy())
    draw = ImageDraw.Draw(image)
    h, w = rgb.shape[:2]
    cx, cy = w / 2, h / 2
    length, width = 0.38 * min(w, h), max(2, int(0.012 * min(w, h)))
    for _, colour, direction in ARROWS:
        dx, dy = {"left": (-1, 0), "right": (1, 0), "up": (0, -1), "down": (0, 1)}[direction]
        start = (cx + dx * 0.12 * min(w, h), cy + dy * 0.12 * min(w, h))
        tip = (cx + dx * length, cy + dy * length)
        draw.line([start, tip], fill=colour, width=width)
        head = 3.5 * width
        side = (-dy, dx)
        draw.polygon([tip, (tip[0] - dx * head + side[0] * head / 1.6, tip[1] - dy * head + side[1] * head / 1.6),
                      (tip[0] - dx * head - side[0] * head / 1.6, tip[1] - dy * head - side[1] * head / 1.6)],
                     fill=colour)
    line_h = max(12, h // 30)
    draw.rectangle([4, 4, 4 + 11 * line_h, 8 + line_h * len(ARROWS)], fill=(255, 255, 255))
    for k, (name, colour, direction) in enumerate(ARROWS):
        y = 6 + k * line_h
        draw.rectangle([8, y + 2, 8 + line_h - 4, y + line_h - 2], fill=colour)
        draw.text((12 + line_h, y), f"{name}: {direction}", fill=(0, 0, 0))
    return np.asarray(image)


def legend_text() -> str:
    return "; ".join(f"the {name} arrow points to the image's {direction}" for name, _, direction in ARROWS)


def png_data_url(rgb: np.ndarray) -> str:
    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")

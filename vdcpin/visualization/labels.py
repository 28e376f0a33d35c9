"""Text labels for the viewer: a plane textured with the text, drawn with Pillow."""

from __future__ import annotations

import io

import meshcat.geometry as mg
from PIL import Image, ImageDraw, ImageFont

FONT_PIXELS = 64
"""Height of the rendered glyphs, px."""


class _Plane(mg.Geometry):
    """three.js's ``PlaneGeometry``: a ``width`` by ``height`` rectangle in the local x-y plane."""

    def __init__(self, width: float, height: float) -> None:
        super().__init__()
        self.width = width
        self.height = height

    def lower(self, object_data: dict) -> dict:
        """The geometry's three.js JSON."""
        return {
            "uuid": self.uuid,
            "type": "PlaneGeometry",
            "width": self.width,
            "height": self.height,
        }


def _text_png(text: str) -> tuple[bytes, float]:
    """``text`` in black on a translucent white background, as PNG.

    Returns:
        The PNG bytes and the image's width over its height.
    """
    font = ImageFont.load_default(size=FONT_PIXELS)
    left, top, right, bottom = font.getbbox(text)
    margin = FONT_PIXELS // 4
    size = (right - left + 2 * margin, bottom - top + 2 * margin)
    image = Image.new("RGBA", size, (255, 255, 255, 160))
    ImageDraw.Draw(image).text((margin - left, margin - top), text, font=font, fill="black")
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return buffer.getvalue(), size[0] / size[1]


def text_label(text: str, height: float) -> mg.Mesh:
    """A label reading ``text``, ``height`` m tall, in its local x-y plane, read from +z."""
    png, aspect = _text_png(text)
    texture = mg.ImageTexture(image=mg.PngImage(png))
    material = mg.MeshBasicMaterial(map=texture, transparent=True)
    return mg.Mesh(_Plane(aspect * height, height), material)

"""The one definition of a floor tag: geometry, palette, value <-> colours <-> bits, circles.

Everything that draws, prints, renders or reads a tag uses this module (docs/tags.md).
A tag is four filled circles whose centres form a 100 mm square on a 200 mm white square. In the
tag frame (x right, y up, mm from the tag centre, the printed page read upright):

- A, black, top-left (-50, +50): orientation and the darkest reference;
- B, top-right (+50, +50): the most significant bit pair;
- C, bottom-left (-50, -50): the middle pair;
- D, bottom-right (+50, -50): the least significant pair.

Bits per coded colour: blue 00, red 01, green 10, gray 11; value = B * 16 + C * 4 + D.
"""

from __future__ import annotations

from dataclasses import dataclass

TAG_SIZE_MM = 200.0
CIRCLE_DIAMETER_MM = 60.0
CIRCLE_RADIUS_MM = CIRCLE_DIAMETER_MM / 2
CIRCLE_OFFSET_MM = 50.0
SIDE_MM = 2 * CIRCLE_OFFSET_MM          # centre-to-centre distance of neighbouring circles
WHITE_CENTRE_DIAMETER_MM = 60.0
MIN_SPACING_MM = 400.0
MARGIN_MM = 20.0                        # outer band where the page's annotations may go
VALUE_COUNT = 64

#: sRGB of the reference palette, by colour name
PALETTE: dict[str, tuple[int, int, int]] = {
    "black": (0, 0, 0),
    "blue": (0, 70, 200),
    "red": (215, 25, 30),
    "green": (0, 150, 70),
    "gray": (128, 128, 128),
    "white": (255, 255, 255),
}

#: the four coded colours in the order of their bits (index = 2-bit code)
CODED_COLOURS: tuple[str, str, str, str] = ("blue", "red", "green", "gray")
BITS_OF: dict[str, int] = {name: code for code, name in enumerate(CODED_COLOURS)}

#: circle labels in the contract's order, with their centre in the tag frame (mm)
CIRCLE_NAMES: tuple[str, str, str, str] = ("A", "B", "C", "D")
CIRCLE_POSITIONS: dict[str, tuple[float, float]] = {
    "A": (-CIRCLE_OFFSET_MM, CIRCLE_OFFSET_MM),
    "B": (CIRCLE_OFFSET_MM, CIRCLE_OFFSET_MM),
    "C": (-CIRCLE_OFFSET_MM, -CIRCLE_OFFSET_MM),
    "D": (CIRCLE_OFFSET_MM, -CIRCLE_OFFSET_MM),
}
CIRCLE_ROLES: dict[str, str] = {
    "A": "top-left", "B": "top-right", "C": "bottom-left", "D": "bottom-right",
}


@dataclass(frozen=True, slots=True)
class Circle:
    """One circle of a tag: its label (A..D), centre in the tag frame (mm), colour and sRGB."""

    label: str
    x_mm: float
    y_mm: float
    colour: str
    rgb: tuple[int, int, int]

    @property
    def radius_mm(self) -> float:
        """The circle's radius in mm."""
        return CIRCLE_RADIUS_MM


def check_value(value: int) -> int:
    """The value itself when it is a tag value (0..63); ValueError otherwise."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < VALUE_COUNT:
        raise ValueError(f"tag value must be an integer 0..63, got {value!r}")
    return value


def colours(value: int) -> tuple[str, str, str]:
    """The coded colours of circles B, C, D for ``value``."""
    check_value(value)
    return (CODED_COLOURS[(value >> 4) & 3], CODED_COLOURS[(value >> 2) & 3], CODED_COLOURS[value & 3])


def value_of(colour_b: str, colour_c: str, colour_d: str) -> int:
    """The value coded by the colours of circles B, C, D (KeyError for a non-coded colour)."""
    return BITS_OF[colour_b] * 16 + BITS_OF[colour_c] * 4 + BITS_OF[colour_d]


def bits(value: int) -> str:
    """The six bits of ``value`` as text, B's pair first: 7 -> '000111'."""
    return format(check_value(value), "06b")


def circles(value: int) -> tuple[Circle, Circle, Circle, Circle]:
    """The four circles of tag ``value`` in the order A (black), B, C, D, in the tag frame."""
    names = ("black",) + colours(value)
    out = []
    for label, colour in zip(CIRCLE_NAMES, names):
        x, y = CIRCLE_POSITIONS[label]
        out.append(Circle(label, x, y, colour, PALETTE[colour]))
    return (out[0], out[1], out[2], out[3])


def describe(value: int) -> str:
    """One line naming the value, colours and bits: '7: B blue, C red, D gray (00 01 11)'."""
    b, c, d = colours(value)
    s = bits(value)
    return f"{value}: B {b}, C {c}, D {d} ({s[0:2]} {s[2:4]} {s[4:6]})"

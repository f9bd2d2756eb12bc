"""The braille canvas of the map: world to dots, dot bits, glyphs, headings and bounds."""

from __future__ import annotations

from ardrone_gcs.ui.canvas import Canvas, bounds_of, heading_arrow


def test_heading_arrows_follow_the_yaw_convention():
    """0 = up the page (+Y), clockwise positive: 90 is east, -90 west, 180 south."""
    assert [heading_arrow(a) for a in (0, 45, 90, 180, -90, 359, 23, 22)] == \
        ["↑", "↗", "→", "↓", "←", "↑", "↗", "↑"]


def test_corners_map_to_the_corner_dots_with_y_up():
    """The world rectangle spans the dot grid; +Y is the top row."""
    c = Canvas(10, 5, (0.0, 0.0, 1900.0, 1900.0))       # 20 x 20 dots, square world
    assert c.to_dot(0, 1900) == (0, 0)
    assert c.to_dot(1900, 0) == (19, 19)
    assert c.to_cell(1900, 1900) == (9, 0)


def test_a_dot_sets_its_braille_bit_and_a_glyph_replaces_the_cell():
    """One dot in the top-left cell is U+2801; a glyph wins over dots; outside is ignored."""
    c = Canvas(2, 1, (0.0, 0.0, 300.0, 300.0))          # 4 x 4 dots
    c.dot(0, 300, "red")
    c.dot(5000, 5000, "red")                              # outside: no effect, no error
    assert c.render().plain == "\u2801 "
    c.glyph(300, 0, "5", "bold")
    assert c.render().plain == "\u28015"
    c.line((0, 300), (0, 0), "cyan")                      # the left column: dots 1,2,3,7
    assert c.render().plain[0] == chr(0x2800 + 0x01 + 0x02 + 0x04 + 0x40)


def test_render_keeps_styles_per_cell():
    """Cells keep their own style even when runs of one style are joined."""
    c = Canvas(3, 1, (0.0, 0.0, 500.0, 100.0))
    c.glyph(0, 50, "a", "red")
    c.glyph(500, 50, "b", "blue")
    text = c.render()
    styles = {text.plain[s.start:s.end]: str(s.style) for s in text.spans}
    assert styles == {"a": "red", "b": "blue"}


def test_bounds_of_adds_a_margin_and_a_minimum():
    """A margin around the points; a single point still gives a 1 m square."""
    assert bounds_of([(0, 0), (3000, 3000)], margin=300) == (-300, -300, 3300, 3300)
    assert bounds_of([(1000, 1000)]) == (500, 500, 1500, 1500)
    assert bounds_of([]) == (-500, -500, 500, 500)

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


def test_polyline_sets_exactly_the_dots_of_its_lines():
    """The vectorised polyline (a map's trail is up to 600 points) draws what drawing each pair
    with ``line`` draws: same bits and styles in every cell, points outside included; pairs with
    a non-finite end are skipped."""
    import random

    rng = random.Random(7)
    for trial in range(40):
        w, h = rng.randint(1, 30), rng.randint(1, 20)
        bounds = (-rng.uniform(0, 3000), -rng.uniform(0, 3000), rng.uniform(1, 4000), rng.uniform(1, 4000))
        pts = [(rng.uniform(-4000, 5000), rng.uniform(-4000, 5000)) for _ in range(rng.randint(2, 80))]
        if trial % 3 == 0:                               # a trail: small steps
            x, y = pts[0]
            pts = [(x := x + rng.uniform(-150, 150), y := y + rng.uniform(-150, 150)) for _ in range(300)]
        fast, slow = Canvas(w, h, bounds), Canvas(w, h, bounds)
        for c in (fast, slow):
            c.polyline([(0.0, 0.0), (1000.0, 500.0)], "grey50")       # an earlier layer
        fast.polyline(pts, "cyan")
        for a, b in zip(pts, pts[1:]):
            slow.line(a, b, "cyan")
        assert fast._dots == slow._dots
        assert fast.render() == slow.render()
    c = Canvas(10, 5, (0.0, 0.0, 1000.0, 1000.0))
    c.polyline([(0.0, 0.0), (float("nan"), 5.0), (500.0, 500.0), (1000.0, 1000.0)], "red")
    ref = Canvas(10, 5, (0.0, 0.0, 1000.0, 1000.0))
    ref.line((500.0, 500.0), (1000.0, 1000.0), "red")
    assert c._dots == ref._dots


def test_render_gives_the_text_that_appending_each_run_gives():
    """``render`` builds its string and spans at once; the same Text as appending each run."""
    from rich.text import Text

    c = Canvas(12, 4, (0.0, 0.0, 2000.0, 1000.0))
    c.shade_disc(500, 500, 400)
    c.polyline([(0, 0), (2000, 1000), (2000, 0)], "cyan")
    c.glyph(1000, 500, "5", "bold black on cyan")
    c.glyph(0, 1000, "·", "grey62")
    ref = Text(no_wrap=True, overflow="crop")
    for row in range(c.height):
        for col in range(c.width):
            if (col, row) in c._glyphs:
                char, style = c._glyphs[(col, row)]
            elif (col, row) in c._dots:
                bits, style = c._dots[(col, row)]
                char = chr(0x2800 + bits)
            else:
                char, style = " ", ""
            if (col, row) in c._shaded:
                style = f"{style} {c.shade_style}".strip()
            ref.append(char, style)
        if row < c.height - 1:
            ref.append("\n")
    got = c.render()
    assert got.plain == ref.plain
    assert [(s.start, s.end, str(s.style)) for s in got.spans if s.end > s.start] == \
        _merged([(s.start, s.end, str(s.style)) for s in ref.spans])


def _merged(spans):
    out = []
    for s in spans:
        if out and out[-1][1] == s[0] and out[-1][2] == s[2]:
            out[-1] = (out[-1][0], s[1], s[2])
        else:
            out.append(s)
    return out

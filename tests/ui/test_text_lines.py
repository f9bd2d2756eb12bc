"""TextLines gives Rich's own lines (``Segment.split_lines(text.render(console))``), line by line.

Random texts (newlines anywhere, empty lines, spans overlapping, nested, empty, across lines,
styles as names and as Style objects, a style on the whole text) are rendered in turn through
one TextLines, so that both its fresh lines and the lines it keeps from the text before are
compared; and every panel's text through a flight (tests/ui/test_panel_lines.py compares the
panels' final lines with Textual's)."""

from __future__ import annotations

import random

import pytest
from rich.console import Console
from rich.style import Style
from rich.text import Span, Text

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.panel import Panel
from ardrone_gcs.ui.text_lines import TextLines, rich_lines

STYLES = ["", "bold", "dim", "red", "bold cyan", "black on yellow", "green", "on grey19",
          "italic red on blue", Style(color="magenta"), Style(bold=True, bgcolor="blue")]


def _random_text(rng: random.Random, last: Text | None) -> Text:
    if last is not None and rng.random() < 0.5:          # a small change of the last text
        plain = list(last.plain)
        if plain:
            plain[rng.randrange(len(plain))] = rng.choice("ab7 \n")
        text = Text("".join(plain), style=last.style)
        for span in last.spans:
            text.spans.append(span if rng.random() < 0.9 else
                              Span(span.start, span.end, rng.choice(STYLES)))
        return text
    plain = "".join(rng.choice("abc de\n") for _ in range(rng.randrange(0, 40)))
    text = Text(plain, style=rng.choice(STYLES[:4]))
    for _ in range(rng.randrange(0, 8)):
        a = rng.randrange(0, len(plain) + 1)
        b = rng.randrange(a, len(plain) + 1) if rng.random() < 0.9 else a
        text.spans.append(Span(a, b, rng.choice(STYLES)))
    return text


def test_random_texts_render_as_rich_renders_them():
    console = Console(color_system="truecolor", force_terminal=True)
    rng = random.Random(7)
    lines = TextLines()
    last = None
    reused = 0
    for n in range(3000):
        text = _random_text(rng, last)
        before = lines._lines
        ours = lines.render(text, console)
        assert ours == rich_lines(text, console), f"text {n}: {text!r}"
        reused += sum(1 for line in ours if any(line is old for old in before) and line)
        last = text
    assert reused > 500                     # the kept lines were compared too


def test_edge_texts():
    console = Console(color_system="truecolor", force_terminal=True)
    for text in [Text(""), Text("\n"), Text("a\n"), Text("\n\na"), Text("", style="bold"),
                 Text("ab", spans=[Span(1, 1, "red")]), Text("ab\n", spans=[Span(0, 3, "red")]),
                 Text("ab", spans=[Span(0, 9, "red")]),        # beyond the text: Rich's own
                 Text("a\nb", spans=[Span(1, 1, "red"), Span(2, 2, "bold")])]:
        assert TextLines().render(text, console) == rich_lines(text, console), repr(text)


@pytest.mark.ui
async def test_the_panels_texts_through_a_flight(sim_runtime):
    app = GcsApp(sim_runtime, poll_s=3600.0)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        assert sim_runtime.start_autopilot()
        checked = 0
        for _ in range(12):
            sim_runtime.step(0.25)
            app.poll()
            await pilot.pause()
            for panel in app.query(Panel):
                assert panel._lines == rich_lines(panel.text, app.console), panel.id
                checked += 1
    assert checked >= 100

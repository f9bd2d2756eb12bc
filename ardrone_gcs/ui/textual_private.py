"""Every use of Textual's private API, in one module, for the Textual range it was tested with.

Textual does not promise these names: a new Textual may move them. ``TESTED_TEXTUAL`` is the
range pyproject.toml pins and ``tests/ui/test_textual_private.py`` fails loudly outside it, so
that whoever moves Textual on reads this module first. Used by ``ui/footer.py`` (the footer's
leak of recomposed keys), ``ui/app.py`` (whether the app died of an exception) and the
frame-cost tests (counting stray widgets).
"""

from __future__ import annotations

from typing import Any

from textual._styles_cache import StylesCache
from textual.widgets._footer import FooterKey

#: the Textual versions this module was checked against (pyproject.toml pins the same range)
TESTED_TEXTUAL = ("8.2", "8.3")          # >= first, < second

__all__ = ["TESTED_TEXTUAL", "FooterKey", "StylesCache", "app_exception", "clear_styles_cache",
           "drop_watchers_of_removed", "styles_cache_of"]


def drop_watchers_of_removed(widget: Any) -> None:
    """Forget the reactive watchers ``widget`` keeps for nodes that were removed (Textual's
    ``__watchers`` attribute, filled by ``reactive._watch``, pruned only on a change)."""
    watchers = getattr(widget, "__watchers", None)
    for entries in (watchers or {}).values():
        entries[:] = [(node, callback) for node, callback in entries
                      if not (getattr(node, "_closing", False) or getattr(node, "_closed", False))]


def clear_styles_cache() -> None:
    """Empty ``StylesCache.get_inner_outer``'s lru_cache (its key holds widgets' caches)."""
    clear = getattr(StylesCache.get_inner_outer, "cache_clear", None)
    if clear is not None:
        clear()


def app_exception(app: Any) -> BaseException | None:
    """The exception the app died of (Textual's ``App._exception``), None if it did not."""
    exc = getattr(app, "_exception", None)
    return exc if isinstance(exc, BaseException) else None


def styles_cache_of(widget: Any) -> Any:
    """A widget's own line cache (Textual's ``Widget._styles_cache``)."""
    return widget._styles_cache

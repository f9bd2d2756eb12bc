"""GcsFooter: Textual's Footer without its leak of the keys it recomposes."""

from __future__ import annotations

from textual.widgets import Footer

from ardrone_gcs.ui.textual_private import clear_styles_cache, drop_watchers_of_removed


class GcsFooter(Footer):
    """The key footer. Textual's own (8.2) recomposes its keys on every screen change (help,
    palette, plan prompt), and each new key binds the footer's ``compact`` with a watcher that
    is only pruned when ``compact`` changes, which it never does here. So every screen change
    kept ~8 removed keys alive, with their styles and strips: after 15 opened help pages the
    collector had 85,000 objects to scan instead of 10,000, and a full collection took 50 ms.
    Besides, ``StylesCache.get_inner_outer`` is an ``lru_cache`` whose key holds the widget's
    ``StylesCache`` itself, so it kept up to 1024 removed widgets' rendered lines alive. This
    footer drops the watchers of removed keys after each recompose and empties that cache (it
    holds a few background styles, cheap to compute again).
    """

    async def recompose(self) -> None:
        await super().recompose()
        drop_watchers_of_removed(self)
        clear_styles_cache()

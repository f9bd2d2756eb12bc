"""The Textual terminal UI (reads runtime Snapshots only)."""

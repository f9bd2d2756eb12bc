"""The flight recorder: an append-only log of what crossed the wire and what the station decided."""

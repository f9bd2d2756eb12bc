"""The UVLC video codec of the AR.Drone 1.0: a bit-exact fast decoder and the matching encoder."""

from __future__ import annotations

from ardrone_gcs.protocol.uvlc.color import bgr_to_ycbcr, to_bgr, to_rgb, ycbcr_to_bgr
from ardrone_gcs.protocol.uvlc.decoder import decode_picture
from ardrone_gcs.protocol.uvlc.encoder import encode_bgr, encode_picture
from ardrone_gcs.protocol.uvlc.picture import Picture

__all__ = ["Picture", "decode_picture", "encode_picture", "encode_bgr", "to_bgr", "to_rgb",
           "ycbcr_to_bgr", "bgr_to_ycbcr"]

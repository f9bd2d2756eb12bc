"""The simulated drone's navdata packets: bootstrap, demo and full mode, built with our codec.

Bootstrap: header + checksum (24 bytes). Demo mode: the options selected by
``general:navdata_options`` (bit n = tag n) among those implemented here. Full mode: all of
them. Implemented options: demo (0), time (1), raw_measures (2, battery voltage), euler_angles
(5), references (6), altitude (10), vision_detect (16, nothing detected: the drone's own
detection is off), watchdog (17) and video_stream (19: quant, size and number of the last
picture, and the AT*REF cadence).
"""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.protocol.navdata import Demo, encode_navdata, join_time
from ardrone_gcs.protocol.navdata_options import encode_option
from ardrone_gcs.sim.sensors import Reading

TAG_DEMO, TAG_TIME, TAG_RAW, TAG_EULER, TAG_REFS = 0, 1, 2, 5, 6
TAG_ALTITUDE, TAG_DETECT, TAG_WATCHDOG, TAG_VIDEO = 10, 16, 17, 19
IMPLEMENTED = (TAG_DEMO, TAG_TIME, TAG_RAW, TAG_EULER, TAG_REFS, TAG_ALTITUDE, TAG_DETECT,
               TAG_WATCHDOG, TAG_VIDEO)
FULL_MASK = sum(1 << t for t in IMPLEMENTED)
#: the vision_detect payload with nothing detected (the same 116 bytes in every packet: built
#: once, 4.7 us of a demo packet's 13 us)
NO_DETECTION = encode_option(TAG_DETECT, {"nb_detected": 0})


@dataclass(frozen=True, slots=True)
class Telemetry:
    """Everything one navdata packet reports (besides the sensor reading)."""

    state: int
    sequence: int
    vision_defined: int
    bootstrap: bool
    mask: int                  # option tags to send (bit n = tag n)
    ctrl_state: int
    battery_pct: float
    num_frames: int
    time_s: float              # since boot
    ref_theta_mdeg: float = 0.0
    ref_phi_mdeg: float = 0.0
    ref_yaw_mdeg_s: float = 0.0
    altitude_ref_mm: float = 0.0
    frame_size: int = 0
    ref_seq: int = 0
    ref_gap_ms: int = 0
    watchdog: int = 0


def battery_mv(pct: float) -> int:
    """The pack voltage for a charge: 9.0 V empty (general:vbat_min) to 12.5 V full."""
    return int(9000 + 35 * max(0.0, min(100.0, pct)))


def time_word(seconds: float) -> int:
    """The time option word: 11 bits of seconds (wrapping), 21 bits of microseconds."""
    s = int(seconds)
    return join_time(s % 2048, min(int((seconds - s) * 1e6), 999_999))


def packet(t: Telemetry, r: Reading | None) -> bytes:
    """The navdata datagram for ``t`` and the sensor reading ``r``."""
    if t.bootstrap or r is None:
        return encode_navdata(t.state, t.sequence, t.vision_defined)
    m = t.mask
    demo = None
    if m & 1 << TAG_DEMO:
        demo = Demo(ctrl_state=t.ctrl_state, battery_pct=int(round(t.battery_pct)),
                    theta_mdeg=r.theta_mdeg, phi_mdeg=r.phi_mdeg, psi_mdeg=r.psi_mdeg,
                    altitude_mm=r.altitude_mm, vx_mm_s=r.vx_mm_s, vy_mm_s=r.vy_mm_s,
                    vz_mm_s=r.vz_mm_s, num_frames=t.num_frames, detection_camera_type=3)
    time_us = time_word(t.time_s) if m & 1 << TAG_TIME else None
    options: list[tuple[int, bytes]] = []
    if m & 1 << TAG_RAW:
        options.append((TAG_RAW, encode_option(TAG_RAW, {"vbat_raw": battery_mv(t.battery_pct)})))
    if m & 1 << TAG_EULER:
        options.append((TAG_EULER, encode_option(TAG_EULER, {"theta_a": r.theta_mdeg,
                                                             "phi_a": r.phi_mdeg})))
    if m & 1 << TAG_REFS:
        options.append((TAG_REFS, encode_option(TAG_REFS, {
            "ref_theta": int(t.ref_theta_mdeg), "ref_phi": int(t.ref_phi_mdeg),
            "ref_yaw": int(t.ref_yaw_mdeg_s), "ref_psi": int(r.psi_mdeg)})))
    if m & 1 << TAG_ALTITUDE:
        options.append((TAG_ALTITUDE, encode_option(TAG_ALTITUDE, {
            "altitude_vision": r.altitude_mm, "altitude_vz": r.vz_mm_s,
            "altitude_ref": int(t.altitude_ref_mm), "altitude_raw": r.altitude_mm})))
    if m & 1 << TAG_DETECT:
        options.append((TAG_DETECT, NO_DETECTION))
    if m & 1 << TAG_WATCHDOG:
        options.append((TAG_WATCHDOG, encode_option(TAG_WATCHDOG, {"watchdog": t.watchdog})))
    if m & 1 << TAG_VIDEO:
        options.append((TAG_VIDEO, encode_option(TAG_VIDEO, {
            "quant": 31, "frame_size": t.frame_size, "frame_number": t.num_frames,
            "atcmd_ref_seq": t.ref_seq, "atcmd_mean_ref_gap": t.ref_gap_ms,
            "atcmd_ref_quality": 0})))
    return encode_navdata(t.state, t.sequence, t.vision_defined, demo=demo, time_us=time_us,
                          options=options)

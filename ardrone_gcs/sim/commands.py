"""The simulated drone's AT input: decode a datagram, apply the sequence rule, run each command.

What real clients send is accepted (``protocol.at.decode_datagram``, here through its
``CachedDecoder``: the same batches; CR or LF, trailing commas,
several commands per datagram, REF with or without its constant bits); unknown and malformed
commands are counted, never fatal. The sequence filter (spec 4.2) restarts when commands come
from a new source address (a new client, or python-ardrone's socket per command).
"""

from __future__ import annotations

import math
from collections import deque

from ardrone_gcs.errors import ATError
from ardrone_gcs.protocol.at import ATCommand, ATSequenceFilter, CachedDecoder
from ardrone_gcs.sim.dynamics import Body
from ardrone_gcs.sim.firmware import Firmware, Pcmd
from ardrone_gcs.sim.sensors import Sensors

Address = tuple[str, int]
MAX_PCMDS = 256


class CommandInput:
    """Feeds the firmware from AT datagrams and keeps the REF cadence for navdata."""

    def __init__(self, firmware: Firmware, sensors: Sensors, counters: dict[str, int]) -> None:
        self.firmware = firmware
        self.sensors = sensors
        self.counters = counters
        self.filter = ATSequenceFilter()
        self.source: Address | None = None
        self.ref_seq = 0
        self._ref_times: deque[float] = deque(maxlen=16)
        self._decoder = CachedDecoder()
        #: PCMD arguments -> the Pcmd they make, or None when a fraction is not finite (a
        #: client repeats its last command every 30 ms; at most MAX_PCMDS kept)
        self._pcmds: dict[tuple[str, ...], Pcmd | None] = {}

    def ref_gap_ms(self) -> int:
        """Mean interval between the last AT*REF commands, in ms (0 before two of them)."""
        times = list(self._ref_times)
        if len(times) < 2:
            return 0
        return int(1000 * (times[-1] - times[0]) / (len(times) - 1))

    def on_datagram(self, data: bytes, src: Address, t: float, body: Body) -> None:
        """One datagram to port 5556 from ``src``, processed at time ``t``."""
        c = self.counters
        try:
            batch = self._decoder.decode(data)
        except ATError:
            c["at_malformed"] += 1
            return
        c["at_datagrams"] += 1
        c["at_unknown"] += batch.unknown
        c["at_malformed"] += batch.malformed
        if not batch.commands:
            return
        if src != self.source:             # a new client: its numbering starts afresh
            self.source = src
            self.filter.reset()
        self.firmware.on_input(t)
        for command in batch.commands:
            if not self.filter.accept(command.seq):
                c["at_rejected_seq"] += 1
                continue
            c["at_commands"] += 1
            try:
                self._execute(command, t, body)
            except (ValueError, ATError, IndexError):
                c["at_malformed"] += 1

    def _execute(self, cmd: ATCommand, t: float, body: Body) -> None:
        fw, name = self.firmware, cmd.name
        if name == "REF":
            fw.on_ref(cmd.int_arg(0), body)
            self.ref_seq = cmd.seq
            self._ref_times.append(t)
        elif name in ("PCMD", "PCMD_MAG"):
            if cmd.args in self._pcmds:
                pcmd = self._pcmds[cmd.args]
            else:
                values = [cmd.float_arg(i) for i in range(1, 5)]
                pcmd = (Pcmd(cmd.int_arg(0), *values) if all(math.isfinite(v) for v in values)
                        else None)
                if len(self._pcmds) >= MAX_PCMDS:
                    self._pcmds.clear()
                self._pcmds[cmd.args] = pcmd
            if pcmd is not None:
                fw.on_pcmd(pcmd)
            else:
                self.counters["at_malformed"] += 1
        elif name == "FTRIM":
            if fw.on_ftrim(body):
                self.sensors.flat_trim()
        elif name == "CONFIG":
            fw.on_config(cmd.str_arg(0), cmd.str_arg(1))
        elif name == "CTRL":
            fw.on_ctrl(cmd.int_arg(0))
        elif name == "COMWDG":
            fw.on_comwdg()
        elif name == "ZAP":
            fw.on_zap(cmd.int_arg(0))
        elif name == "MISC":
            fw.on_misc()
        # CONFIG_IDS, PMODE, LED, ANIM, CALIB: accepted, nothing to simulate

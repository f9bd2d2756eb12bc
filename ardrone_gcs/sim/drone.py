"""``SimDrone``: the simulated AR.Drone 1.0 as a sans-I/O core, stepped in time.

Datagrams to the drone's ports go in with ``on_datagram(port, data, src, now)``; ``advance(now)``
runs the 200 Hz control loop (firmware, dynamics, sensors, cameras) up to ``now``; ``outgoing()``
hands over what the drone sent since, as ``(src_port, data, dst)``. Nothing here reads a clock,
opens a socket or draws an unseeded random number: the same calls give the same bytes.

Wire behaviour: any datagram to 5554 (1 or 4 bytes, or anything) makes the drone stream navdata
to its source address and port, any datagram to 5555 starts the video to its source; AT
datagrams to 5556 are accepted from any source (CR or LF, several per datagram). Navdata goes
out in bootstrap and demo mode on each camera tick (15 Hz, ``video:camif_fps``), in full mode
on every control tick (200 Hz). Pictures are captured at 15 fps on a
control tick; ``Demo.num_frames`` carries the number of the latest picture, and the first
navdata packet that carries number N is measured on the very tick picture N was captured.
"""

from __future__ import annotations

import heapq
import math
import random
from collections import deque
from dataclasses import dataclass

from ardrone_gcs.cameramodel import CameraPose
from ardrone_gcs.protocol.wire import AT_PORT, NAVDATA_PORT, VIDEO_PORT
from ardrone_gcs.sim import telemetry
from ardrone_gcs.sim.camera import BottomCamera, FrontCamera, Lighting, encode, encode_planes
from ardrone_gcs.sim.commands import CommandInput
from ardrone_gcs.sim.dynamics import Body, DynamicsParams, Setpoint, decays, step
from ardrone_gcs.sim.optics import Motion
from ardrone_gcs.sim.firmware import Firmware
from ardrone_gcs.sim.scenario import Scenario
from ardrone_gcs.sim.sensors import TEXTURE_QUALITY, Sensors, SensorParams
from ardrone_gcs.sim.settings import Settings

TICK_S = 0.005                       # the firmware's 200 Hz control loop
FRAME_S = 1.0 / 15.0                 # video:camif_fps
GUST_TAU_S = 2.0                     # correlation time of the gusts
MAX_CLIENTS = 4
Address = tuple[str, int]


@dataclass(frozen=True, slots=True)
class Truth:
    """The true state of the simulated drone (for tests and reports, never the autopilot)."""

    time_s: float
    x: float
    y: float
    z: float
    yaw_deg: float
    roll_deg: float
    pitch_deg: float
    vx: float
    vy: float
    vz: float
    on_ground: bool
    flying: bool
    emergency: bool
    control_state: int
    battery_pct: float
    frame_number: int


@dataclass(frozen=True, slots=True)
class Capture:
    """One picture the drone took: its number, time, channel and the true camera pose."""

    frame_number: int
    time_s: float
    channel: int
    pose: CameraPose
    navdata_sequence: int      # the navdata packet measured on the same tick (0 if none)
    sent: bool                 # encoded and sent to at least one video client


class SimDrone:
    """The simulated drone: firmware + dynamics + sensors + cameras behind its three ports."""

    def __init__(self, scenario: Scenario | None = None, *, start_time: float = 0.0,
                 params: DynamicsParams | None = None) -> None:
        sc = scenario if scenario is not None else Scenario()
        self.scenario = sc
        self.params = params or sc.dynamics
        self.settings = Settings()
        self.firmware = Firmware(self.settings, self.params, sc.battery, now=start_time)
        self.sensors = Sensors(SensorParams(odometry_scale=sc.odometry_scale,
                                            yaw_drift_deg_s=sc.yaw_drift_deg_s,
                                            odometry_scale_per_m=sc.odometry_scale_per_m,
                                            hover_drift_mm_s=sc.hover_drift_mm_s,
                                            flow_bias_mm_s=(sc.odometry_bias_forward,
                                                            sc.odometry_bias_right),
                                            texture_quality=TEXTURE_QUALITY.get(sc.floor, 1.0)),
                               random.Random(sc.seed * 7919 + 1))
        self._loss_rng = random.Random(sc.seed * 7919 + 2)
        self._gust_rng = random.Random(sc.seed * 7919 + 4)
        self._gust = (0.0, 0.0)
        self.lighting = Lighting(sc.lighting, random.Random(sc.seed * 7919 + 3))
        self.bottom = BottomCamera(sc.tag_positions(), sc.floor, sc.seed, sc.image_noise, sc.camera,
                                   board=sc.board)
        self._front: FrontCamera | None = None
        self.body = Body(x=sc.start_x, y=sc.start_y, yaw_deg=sc.start_yaw)
        self._held: Body | None = None
        self.setpoint = Setpoint()
        p = self.params
        self._decay = decays(p, TICK_S)
        #: set-points wait command_delay_s before the body answers them; the sensors read the
        #: velocities and altitude of navdata_delay_s ago (sim/dynamics.py, tum_ardrone delays)
        self._sp_queue: deque[Setpoint] = deque(maxlen=max(1, int(round(p.command_delay_s / TICK_S))) + 1)
        self._bodies: deque[Body] = deque(maxlen=max(1, int(round(p.navdata_delay_s / TICK_S))) + 1)
        self._t0 = start_time
        self._ticks = 0
        self._latency = sc.latency_ms / 1000.0
        self._order = 0
        self._inbox: list[tuple[float, int, int, bytes, Address]] = []
        self._delayed: list[tuple[float, int, int, bytes, Address]] = []
        self._out: list[tuple[int, bytes, Address]] = []
        self.navdata_clients: list[Address] = []
        self.video_clients: list[Address] = []
        self._nav_seq = 0
        self.frame_number = 0
        self._next_frame = start_time
        self._until: float | None = None     # advance(newest_picture=True)'s end, while it runs
        self._frame_size = 0
        self.captures: deque[Capture] = deque(maxlen=64)
        self.counters = {"at_datagrams": 0, "at_commands": 0, "at_rejected_seq": 0,
                         "at_unknown": 0, "at_malformed": 0, "navdata_sent": 0,
                         "navdata_lost": 0, "video_sent": 0, "video_lost": 0,
                         "video_errors": 0, "video_skipped": 0, "ignored": 0}
        self.commands = CommandInput(self.firmware, self.sensors, self.counters)

    def hold(self, pose: CameraPose | None) -> None:
        """The pilot carries the landed drone by hand (motors off), as for a calibration over
        the link: from the next tick the body stays at ``pose`` (its camera at ``pose.altitude``
        over the floor, tilted and turned), at rest. ``None`` sets it down level where it is.
        Running motors end the hold (the firmware's body then answers the set-points)."""
        if pose is None:
            if self._held is not None:
                self.body = Body(x=self._held.x, y=self._held.y, yaw_deg=self._held.yaw_deg)
            self._held = None
            return
        self._held = Body(x=pose.x, y=pose.y, z=pose.altitude, yaw_deg=pose.yaw_deg,
                          roll_deg=pose.roll_deg, pitch_deg=pose.pitch_deg, on_ground=True)
        if not self.setpoint.motors:
            self.body = self._held

    # ---- time --------------------------------------------------------------------------
    @property
    def now(self) -> float:
        """Time of the last control tick."""
        return self._t0 + self._ticks * TICK_S

    def next_event_time(self) -> float:
        """When ``advance`` should next be called for the drone to send on time."""
        nxt = self._next_frame
        if not self.firmware.bootstrap and not self.settings.get("general:navdata_demo"):
            nxt = self.now + TICK_S
        for queue in (self._inbox, self._delayed):
            if queue:
                nxt = min(nxt, queue[0][0])
        return max(nxt, self.now + TICK_S)

    def next_wake_time(self) -> float:
        """``next_event_time`` for a real-time server: the picture and a queued datagram are
        taken on the control tick that reaches them, so their times are rounded up to that
        tick (woken earlier, ``advance`` would stop one tick short and the server wake twice);
        a delayed datagram is released at its own time."""
        nxt = self._tick_reaching(self._next_frame)
        if not self.firmware.bootstrap and not self.settings.get("general:navdata_demo"):
            nxt = self.now + TICK_S
        if self._inbox:
            nxt = min(nxt, self._tick_reaching(self._inbox[0][0]))
        if self._delayed:
            nxt = min(nxt, self._delayed[0][0])
        return max(nxt, self.now + TICK_S)

    def release_only(self, now: float) -> bool:
        """A wake for delayed datagrams alone (the video, 50 ms after its picture): when no
        control tick up to ``now`` sends anything (demo or bootstrap navdata, the next picture
        after ``now``), hand over the delayed datagrams due by ``now`` without running the
        ticks, and return True; else do nothing and return False.

        The ticks skipped here run at the next ``advance``, with every datagram that arrived
        meanwhile at its own arrival time, so what the drone sends, and when, is unchanged (the
        ticks in between send nothing); only ``truth()`` and the counters lag until then. A
        real-time server saves a wake's socket reads and its burst of cold ticks (measured:
        session 7, docs/STATUS.md); in full navdata mode every tick sends and this never holds.
        """
        if not self._delayed or self._delayed[0][0] > now + 1e-9:
            return False
        if not self.firmware.bootstrap and not self.settings.get("general:navdata_demo"):
            return False
        if self._tick_reaching(self._next_frame) <= now + 1e-9:
            return False
        self._release(now)
        return True

    def _tick_reaching(self, t: float) -> float:
        """The time of the first control tick after the current one that ``_tick`` runs for
        an event at ``t`` (the same ``t + 1e-9 >= event`` test)."""
        k = max(self._ticks + 1, math.ceil((t - self._t0) / TICK_S - 1e-6))
        while self._t0 + k * TICK_S + 1e-9 < t:
            k += 1
        while k - 1 > self._ticks and self._t0 + (k - 1) * TICK_S + 1e-9 >= t:
            k -= 1
        return self._t0 + k * TICK_S

    def advance(self, now: float, *, newest_picture: bool = False) -> None:
        """Run the control loop up to time ``now`` (never backward).

        ``newest_picture`` (the real-time server): of the pictures captured in this call, only
        the newest is rendered and sent; the older ones are counted (``video_skipped``, their
        frame numbers used: the station counts them as dropped), not rendered. A server that
        fell behind real time (a starved process) would otherwise render and encode every
        picture it missed, at up to ~28 ms of CPU each on the front camera (QVGA; session 9,
        docs/STATUS.md): more than the 67 ms they cover on a loaded 2-core machine, so its lag
        grew without end and its navdata, sent at the end of each catch-up, came ever later.
        A real drone's camera never catches up on the past either (spec 5.1: one datagram per
        encoded picture, at ``video:camif_fps``), and the station decodes only the newest of a
        backlog anyway (``VideoSession.on_datagrams``). Called once per frame or more often
        (the server keeping up, lockstep), it changes nothing.
        """
        self._until = now if newest_picture else None
        try:
            while self._t0 + (self._ticks + 1) * TICK_S <= now + 1e-9:
                self._ticks += 1
                self._tick(self.now)
        finally:
            self._until = None
        self._release(now)

    # ---- datagrams in and out --------------------------------------------------------------
    def on_datagram(self, port: int, data: bytes, src: Address, now: float) -> None:
        """A datagram from ``src`` to the drone's ``port`` (5554, 5555 or 5556) at ``now``."""
        self._order += 1
        heapq.heappush(self._inbox, (now + self._latency, self._order, port, bytes(data),
                                     (src[0], int(src[1]))))

    def outgoing(self) -> list[tuple[int, bytes, Address]]:
        """What the drone sent since the last call: (its source port, data, destination)."""
        out, self._out = self._out, []
        return out

    def forget_client(self, addr: Address) -> None:
        """Stop streaming to ``addr`` (the server calls this when sending to it fails)."""
        for clients in (self.navdata_clients, self.video_clients):
            if addr in clients:
                clients.remove(addr)

    def truth(self, now: float | None = None) -> Truth:
        """The true state at the last tick (``now`` is accepted for symmetry and ignored)."""
        b, fw = self.body, self.firmware
        return Truth(self.now, b.x, b.y, b.z, b.yaw_deg, b.roll_deg, b.pitch_deg, b.vx, b.vy,
                     b.vz, b.on_ground, fw.flying, fw.emergency, fw.major, fw.battery_pct,
                     self.frame_number)

    def config_dump(self) -> str:
        """The configuration as TCP 5559 would send it (``key = value`` lines, NUL-ended)."""
        return self.settings.dump()

    def _send(self, port: int, data: bytes, dst: Address, t: float, extra: float = 0.0) -> None:
        if self._latency + extra > 0:
            self._order += 1
            heapq.heappush(self._delayed, (t + self._latency + extra, self._order, port, data, dst))
        else:
            self._out.append((port, data, dst))

    def _release(self, now: float) -> None:
        while self._delayed and self._delayed[0][0] <= now + 1e-9:
            _, _, port, data, dst = heapq.heappop(self._delayed)
            self._out.append((port, data, dst))

    # ---- one control tick -------------------------------------------------------------------
    def _tick(self, t: float) -> None:
        while self._inbox and self._inbox[0][0] <= t + 1e-9:
            _, _, port, data, src = heapq.heappop(self._inbox)
            self._receive(port, data, src, t)
        self._release(t)
        late = self._bodies[0] if self._bodies else self.body
        sp = self.firmware.update(self.body, t, TICK_S, self.sensors.flow(late, noisy=False))
        self.setpoint = sp
        self._sp_queue.append(sp)
        # the body answers the set-point of command_delay_s ago (a motor cut at once)
        acting = self._sp_queue[0] if sp.motors else sp
        wind = self._wind()
        self.body = step(self.body, acting, TICK_S, self.params, wind, self._decay)
        if self._held is not None and not acting.motors:
            self.body = self._held
        self._bodies.append(self.body)
        self.sensors.update(self._bodies[0], t, TICK_S)
        captured = t + 1e-9 >= self._next_frame
        if captured:
            self._next_frame += FRAME_S
            if self._next_frame <= t:
                self._next_frame = t + FRAME_S
            self.frame_number += 1
        full = not self.firmware.bootstrap and not self.settings.get("general:navdata_demo")
        seq = self._navdata(t) if (captured or full) else 0
        if captured:
            until = self._until           # a newer picture before it is sent: not rendered
            self._capture(t, seq, until is not None
                          and self._tick_reaching(self._next_frame) <= until + 1e-9)

    def _wind(self) -> tuple[float, float]:
        """The steady wind plus the gust (an Ornstein-Uhlenbeck process of sigma ``gusts``)."""
        sc = self.scenario
        if sc.gusts > 0:
            a = math.exp(-TICK_S / GUST_TAU_S)
            b = sc.gusts * math.sqrt(1 - a * a)
            g = self._gust_rng.gauss
            self._gust = (a * self._gust[0] + b * g(0, 1), a * self._gust[1] + b * g(0, 1))
        return (sc.wind_x + self._gust[0], sc.wind_y + self._gust[1])

    def _receive(self, port: int, data: bytes, src: Address, t: float) -> None:
        if port == NAVDATA_PORT:
            self._add_client(self.navdata_clients, src)
        elif port == VIDEO_PORT:
            self._add_client(self.video_clients, src)
        elif port == AT_PORT:
            self.commands.on_datagram(data, src, t, self.body)
        else:
            self.counters["ignored"] += 1

    @staticmethod
    def _add_client(clients: list[Address], src: Address) -> None:
        if src in clients:
            return
        clients.append(src)
        del clients[:-MAX_CLIENTS]

    def _telemetry(self, t: float) -> telemetry.Telemetry:
        fw, sp = self.firmware, self.setpoint
        demo_mode = bool(self.settings.get("general:navdata_demo"))
        options = int(self.settings.number("general:navdata_options"))
        mask = options if demo_mode else telemetry.FULL_MASK
        return telemetry.Telemetry(
            state=fw.state_bits(), sequence=self._nav_seq, vision_defined=fw.vision_defined,
            bootstrap=fw.bootstrap, mask=mask, ctrl_state=fw.ctrl_state,
            battery_pct=fw.battery_pct, num_frames=self.frame_number, time_s=t - self._t0,
            ref_theta_mdeg=sp.pitch_deg * 1000, ref_phi_mdeg=sp.roll_deg * 1000,
            ref_yaw_mdeg_s=sp.yaw_rate_deg_s * 1000, altitude_ref_mm=fw.altitude_ref_mm,
            frame_size=self._frame_size, ref_seq=self.commands.ref_seq,
            ref_gap_ms=self.commands.ref_gap_ms())

    def _navdata(self, t: float) -> int:
        self._nav_seq += 1
        if not self.navdata_clients:
            return self._nav_seq
        reading = None if self.firmware.bootstrap else self.sensors.read(self.body, self._bodies[0])
        data = telemetry.packet(self._telemetry(t), reading)
        for dst in self.navdata_clients:
            if self.scenario.navdata_loss and self._loss_rng.random() < self.scenario.navdata_loss:
                self.counters["navdata_lost"] += 1
                continue
            self.counters["navdata_sent"] += 1
            self._send(NAVDATA_PORT, data, dst, t)
        return self._nav_seq

    def _capture(self, t: float, seq: int, superseded: bool = False) -> None:
        b, channel = self.body, self.firmware.video_channel
        pose = CameraPose(b.x, b.y, b.z, b.yaw_deg, b.roll_deg, b.pitch_deg)
        streaming = bool(self.video_clients) and bool(self.settings.get("general:video_enable"))
        if streaming and superseded:
            self.counters["video_skipped"] += 1
            streaming = False
        if streaming:
            gain = self.lighting.gain(t)
            try:
                if channel in (1, 3):
                    sp, tau = self.setpoint, self.params.tau_tilt_s
                    motion = Motion(b.vx, b.vy, b.vz, b.yaw_rate_deg_s,
                                    (sp.roll_deg - b.roll_deg) / tau if sp.motors else 0.0,
                                    (sp.pitch_deg - b.pitch_deg) / tau if sp.motors else 0.0)
                    planes = self.bottom.picture(pose, gain, motion, t)
                    data = encode_planes(*planes, self.frame_number,
                                         self.scenario.python_ardrone_video)
                else:
                    if self._front is None:
                        self._front = FrontCamera(self.scenario.seed, self.scenario.image_noise)
                    bgr = self._front.render(b.yaw_deg, b.pitch_deg, gain)
                    data = encode(bgr, self.frame_number, self.scenario.python_ardrone_video)
            except (ImportError, ValueError):
                self.counters["video_errors"] += 1
                streaming = False
            else:
                self._frame_size = len(data)
                for dst in self.video_clients:
                    if self.scenario.video_loss and self._loss_rng.random() < self.scenario.video_loss:
                        self.counters["video_lost"] += 1
                        continue
                    self.counters["video_sent"] += 1
                    self._send(VIDEO_PORT, data, dst, t, self.params.video_delay_s)
        self.captures.append(Capture(self.frame_number, t, channel, pose, seq, streaming))

"""Complete Command: joins the translation and rotation halves of one tick into one command."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import CommandType, MotionCommand, RotationCommand, TranslationCommand
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


class CompleteCommand(Context):
    """Keeps the last half of each kind; publishes when both carry the same tick."""

    spec_name = "CompleteCommand"

    def __init__(self) -> None:
        self.translation: TranslationCommand | None = None
        self.rotation: RotationCommand | None = None

    def _join(self) -> MotionCommand | None:
        t, r = self.translation, self.rotation
        if t is None or r is None or t.tick != r.tick:
            return None
        self.translation = self.rotation = None
        if t.type is CommandType.HOVER:
            return MotionCommand(type=CommandType.HOVER)
        return MotionCommand(type=t.type, roll=t.roll, pitch=t.pitch, gaz=t.gaz, yaw=r.yaw)

    def on_translation_speed(self, value: TranslationCommand, discover: Discover) -> MotionCommand | None:
        self.translation = value
        return self._join()

    def on_rotation_speed(self, value: RotationCommand, discover: Discover) -> MotionCommand | None:
        self.rotation = value
        return self._join()

"""CurrentData: a frozen snapshot; flying and emergency read from the raw navdata words."""

from __future__ import annotations

import dataclasses
import math

import pytest

from ardrone_gcs.position.current import CurrentData, control_major, is_flying, unknown_current_data
from ardrone_gcs.protocol.navdata import ControlState, NavdataState


def test_frozen_and_unknown_before_navdata() -> None:
    """A snapshot cannot be changed in place; before navdata it says: no fix, link down."""
    cd = unknown_current_data(3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cd.x = 1.0  # type: ignore[misc]
    assert not cd.link_ok and not cd.has_fix and math.isinf(cd.sigma_xy_mm) and cd.time_s == 3.0
    assert isinstance(cd, CurrentData) and cd.xyz == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("state,flying", [(ControlState.LANDED, False), (ControlState.FLYING, True),
                                          (ControlState.HOVERING, True), (ControlState.TRANS_TAKEOFF, True),
                                          (ControlState.TRANS_LANDING, True), (ControlState.DEFAULT, False),
                                          (ControlState.INIT, False)])
def test_flying_follows_the_major_control_state(state: ControlState, flying: bool) -> None:
    """The major state is the high 16 bits of ctrl_state; airborne ones count as flying."""
    raw = (int(state) << 16) | 3
    assert control_major(raw) == int(state)
    assert is_flying(raw) is flying


def test_emergency_bit_is_the_navdata_one() -> None:
    """The emergency bit used by the position layer is NavdataState.EMERGENCY."""
    from ardrone_gcs.position.current import EMERGENCY_BIT
    assert EMERGENCY_BIT == int(NavdataState.EMERGENCY)

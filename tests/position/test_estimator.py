"""Our position calculator: anchoring, late pictures, odometry scale, outliers, uncertainty."""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ardrone_gcs.position.estimator import EstimatorConfig, PositionEstimator
from ardrone_gcs.position.tagfix import wrap_deg
from position_synth import Flight, navdata, sighting, visible

LINE = {v: (1000.0 * v, 0.0) for v in range(6)}           # tags every metre along y = 0
DENSE = {v: (500.0 * v, 0.0) for v in range(12)}          # every 0.5 m: two in view at a time
DT = 1 / 30
#: the synthetic flights' odometry reads true distances (scale 1), unlike the drone's (0.87):
#: the estimator is told so, rather than starting from the drone's 1/0.87 prior
EXACT = EstimatorConfig(initial_scale=1.0)


@pytest.mark.parametrize("yaw,roll,pitch", [(0, 0, 0), (77, 12, -12), (-150, -8, 11), (180, 5, 5), (-33, -12, 0)])
def test_first_fix_anchors_the_estimate_exactly(yaw: float, roll: float, pitch: float) -> None:
    """The first accepted fix sets x, y within 1 mm and yaw within 0.1 deg, whatever the
    drone's own heading reference says."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(2040.0, -60.0, yaw, psi_offset=40.0)
    f.roll, f.pitch = roll, pitch
    est.on_navdata(f.nav(), 0.0)
    cd = est.current(0.0)
    assert cd.fix_age_s is None and not cd.has_fix
    fix = est.on_sightings(visible(LINE, f.pose()), f.nav(), 0.0, 0.0)
    assert fix is not None
    cd = est.current(0.0)
    assert f.error(cd) < 1.0 and abs(wrap_deg(cd.yaw_deg - yaw)) < 0.1
    assert cd.fix_age_s == 0.0 and cd.fixes_accepted == 1


def test_a_late_picture_is_applied_at_its_capture_time() -> None:
    """A picture delivered 0.3 s late, with the navdata of its capture (tilted then, level
    now), anchors the estimate as of the capture instant and the odometry since then is
    replayed: exact now. Applied as if taken now it would be ~150 mm behind and tilted wrong."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(1000.0, 0.0, 90.0, psi_offset=10.0)
    f.vx_world = 500.0                                      # fly east at 0.5 m/s
    f.roll = 8.0
    est.on_navdata(f.nav(), f.t)
    for _ in range(3):
        est.on_navdata(f.step(DT), f.t)
    seen, nav_c, t_c = visible(LINE, f.pose()), f.nav(), f.t
    f.roll = 0.0
    for _ in range(9):                                      # 0.3 s later it arrives
        est.on_navdata(f.step(DT), f.t)
    assert est.on_sightings(seen, nav_c, t_c, f.t) is not None
    cd = est.current(f.t)
    assert f.error(cd) < 1.0 and abs(wrap_deg(cd.yaw_deg - f.yaw)) < 0.1
    assert cd.fix_age_s == pytest.approx(0.3, abs=1e-6)
    naive = PositionEstimator(LINE, EXACT)
    naive.on_navdata(f.nav(), f.t)
    naive.on_sightings(seen, f.nav(), f.t, f.t)
    assert f.error(naive.current(f.t)) > 140.0


def test_capture_navdata_defaults_to_the_history() -> None:
    """Without nav_at_capture the estimator uses its stored navdata nearest the capture time."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(1000.0, 30.0, 0.0)
    f.roll = 10.0
    est.on_navdata(f.nav(), 0.0)
    seen = visible(LINE, f.pose())
    f.roll = 0.0
    est.on_navdata(f.step(DT), f.t)
    assert est.on_sightings(seen, None, 0.0, f.t) is not None
    assert f.error(est.current(f.t)) < 1.0


def _fly_line(scale: float, drift: float, table: dict | None = None) -> tuple[PositionEstimator, Flight]:
    """Fly east along the tag line at 400 mm/s, a picture every frame while tags are in view."""
    table = LINE if table is None else table
    est = PositionEstimator(table)
    f = Flight(0.0, 0.0, 90.0, scale=scale, drift_deg_s=drift, psi_offset=-25.0)
    est.on_navdata(f.nav(), f.t)
    f.vx_world = 400.0
    for i in range(int(8.0 / DT)):
        nav = f.step(DT)
        est.on_navdata(nav, f.t)
        if i % 2 == 0:
            est.on_sightings(visible(table, f.pose()), nav, f.t, f.t)
    return est, f


def test_the_odometry_scale_is_learnt_from_the_fixes() -> None:
    """Flying over tags with odometry that under-reads by 13 %, the corrected velocity
    (scale x (reported - flow bias)) tends to the true 400 mm/s and the position follows the
    truth within a few mm while tags are seen. (At one constant speed a scale error and a flow
    bias look alike, so the estimator may split the 13 % between them: issue 17 added the bias.)"""
    est, f = _fly_line(0.87, 0.3)
    cd = est.current(f.t)
    assert math.hypot(cd.vx, cd.vy) == pytest.approx(400.0, rel=0.03)
    assert 1.0 < cd.odometry_scale < 1 / 0.87 + 0.03
    assert f.error(cd) < 10.0


def test_three_seconds_without_tags_stay_close() -> None:
    """After the scale and heading offset are learnt, 3 s of odometry alone at 400 mm/s off
    the tags drift by far less than the raw scale error (13 % of 1.2 m = 156 mm)."""
    est, f = _fly_line(0.87, 0.3)
    f.vx_world, f.vy_world = 0.0, 400.0                         # turn off the line: no tags
    for _ in range(int(3.0 / DT)):
        est.on_navdata(f.step(DT), f.t)
    assert not visible(LINE, f.pose())
    cd = est.current(f.t)
    assert f.error(cd) < 60.0
    assert abs(wrap_deg(cd.yaw_deg - f.yaw)) < 1.5
    assert cd.fix_age_s == pytest.approx(3.0, abs=0.1)


def test_uncertainty_grows_without_fixes() -> None:
    """sigma_xy grows between fixes and shrinks again at the next one."""
    est, f = _fly_line(1.0, 0.0)
    s0 = est.current(f.t).sigma_xy_mm
    f.vx_world, f.vy_world = 0.0, 400.0
    for _ in range(60):
        est.on_navdata(f.step(DT), f.t)
    f.vy_world = -400.0                                        # and back over the tags
    for _ in range(60):
        est.on_navdata(f.step(DT), f.t)
    s1 = est.current(f.t).sigma_xy_mm
    assert s1 > 2 * s0
    est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t, f.t)
    assert est.current(f.t).sigma_xy_mm < 0.7 * s1


def test_a_far_off_fix_is_refused_and_counted() -> None:
    """A sighting that puts the drone a metre away from a confident estimate is refused,
    counted, and leaves the estimate unchanged."""
    est, f = _fly_line(1.0, 0.0)
    f.vx_world = 0.0
    est.on_navdata(f.step(DT), f.t)
    before = est.current(f.t)
    seen = visible(LINE, f.pose())
    wrong = [type(s)(s.value + 1 if s.value < 5 else s.value - 1, s.center, s.rotation_deg, s.circles)
             for s in seen]
    assert est.on_sightings(wrong, f.nav(), f.t, f.t) is None
    after = est.current(f.t)
    assert after.fixes_rejected == before.fixes_rejected + 1
    assert (after.x, after.y, after.yaw_deg) == (before.x, before.y, before.yaw_deg)


def test_repeated_refusals_re_anchor() -> None:
    """When every fix disagrees for a while (the estimate was wrong, e.g. a kidnapped drone),
    the filter re-anchors on the tags instead of refusing them for ever. (Two tags in view that
    agree with each other: a drifted drone, never a moved tag.)"""
    est, f = _fly_line(1.0, 0.0, DENSE)
    f.vx_world = 0.0
    assert len(visible(DENSE, f.pose())) == 2
    f.x += 1000.0                                            # moved a metre unbeknown to odometry
    n = est.config.reanchor_after
    for i in range(n):
        est.on_navdata(f.step(DT), f.t)
        fix = est.on_sightings(visible(DENSE, f.pose()), f.nav(), f.t, f.t)
        assert (fix is None) == (i < n - 1)
    assert f.error(est.current(f.t)) < 2.0


def test_a_small_disagreement_is_corrected_smoothly() -> None:
    """A fix a little off a confident estimate moves it part of the way, not all of it."""
    est, f = _fly_line(1.0, 0.0)
    f.vx_world = 0.0
    est.on_navdata(f.step(DT), f.t)
    x0 = est.current(f.t).x
    f.x += 15.0
    est.on_navdata(f.step(DT), f.t)
    est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t, f.t)
    moved = est.current(f.t).x - x0
    assert 0.5 < moved < 14.0


def test_pictures_older_than_the_history_are_counted_not_applied() -> None:
    """A picture older than the kept history (2 s) cannot be placed and is counted."""
    est = PositionEstimator(LINE, EstimatorConfig(history_s=0.5, initial_scale=1.0))
    f = Flight(1000.0, 0.0, 0.0)
    est.on_navdata(f.nav(), 0.0)
    seen, nav0 = visible(LINE, f.pose()), f.nav()
    for _ in range(60):
        est.on_navdata(f.step(DT), f.t)
    assert est.on_sightings(seen, nav0, 0.0, f.t) is None
    assert est.too_late == 1 and not est.anchored


def test_current_data_carries_the_navdata_and_link_health() -> None:
    """Battery, flying, emergency, altitude and world velocity come from the navdata; the
    link is reported down when the navdata is older than the timeout; bad packets are ignored."""
    est = PositionEstimator(LINE, EXACT)
    est.on_navdata(navdata(psi=90.0, vx=200.0, vy=0.0, battery=55, altitude=1234, state=1 << 31), 1.0)
    cd = est.current(1.1)
    assert cd.battery_pct == 55 and cd.flying and cd.emergency and cd.altitude_mm == 1234
    assert cd.vx == pytest.approx(200.0) and cd.vy == pytest.approx(0.0, abs=1e-9)   # nose east
    assert cd.link_ok and not est.current(2.0).link_ok
    est.on_navdata(navdata(battery=10, checksum_ok=False), 1.2)
    est.on_navdata(navdata(battery=10, demo=False), 1.3)
    assert est.current(1.3).battery_pct == 55


def test_raw_odometry_is_kept_apart() -> None:
    """odometry_x/y/yaw are the drone's own dead reckoning, untouched by the fixes."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(1000.0, 0.0, 0.0, psi_offset=30.0)
    f.vy_world = 300.0
    est.on_navdata(f.nav(), f.t)
    est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t, f.t)
    for _ in range(30):
        est.on_navdata(f.step(DT), f.t)
    cd = est.current(f.t)
    # the drone believes it heads -30 deg: it thinks it went 300 mm towards -30 deg
    assert cd.odometry_yaw_deg == pytest.approx(-30.0)
    assert (cd.odometry_x, cd.odometry_y) == pytest.approx((300 * math.sin(math.radians(-30)),
                                                            300 * math.cos(math.radians(-30))), abs=1e-6)
    assert f.error(cd) < 1.0


def test_current_is_predicted_to_now_within_a_limit() -> None:
    """current(now) moves the last navdata's state on by its velocity and turn rate, up to
    extrapolate_s past that navdata, never further."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(1000.0, 0.0, 90.0)
    f.vx_world = 500.0
    f.yaw_rate = 30.0
    est.on_navdata(f.nav(), f.t)
    est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t, f.t)
    est.on_navdata(f.step(DT), f.t)
    at_nav = est.current(f.t)
    later = est.current(f.t + 0.1)
    assert later.x - at_nav.x == pytest.approx(50.0, abs=3.0)
    assert wrap_deg(later.yaw_deg - at_nav.yaw_deg) == pytest.approx(3.0, abs=0.01)
    far = est.current(f.t + 5.0)
    assert far.x - at_nav.x == pytest.approx(500.0 * est.config.extrapolate_s, abs=5.0)
    assert not far.link_ok and far.navdata_age_s == pytest.approx(5.0)


GRID = {v: (500.0 * (v % 3), 500.0 * (v // 3)) for v in range(9)}      # 3x3, 500 mm apart


@settings(max_examples=60, deadline=None)
@given(yaw=st.floats(-180, 180), roll=st.floats(-12, 12), pitch=st.floats(-12, 12),
       dx=st.floats(-200, 200), dy=st.floats(-200, 200), alt=st.floats(900, 2200),
       offset=st.floats(-180, 180))
def test_estimator_recovers_exact_poses_from_one_or_several_tags(yaw: float, roll: float, pitch: float,
                                                                 dx: float, dy: float, alt: float,
                                                                 offset: float) -> None:
    """Through the estimator (first fix, then a second fix as a filter update), exact sightings
    of one or several tags give x, y within 1 mm and yaw within 0.1 deg, any yaw, tilt <= 12 deg."""
    f = Flight(500.0 + dx, 500.0 + dy, yaw, altitude=alt, psi_offset=offset)
    f.roll, f.pitch = roll, pitch
    seen = visible(GRID, f.pose())
    assume(seen)
    est = PositionEstimator(GRID, EXACT)
    est.on_navdata(f.nav(), 0.0)
    assert est.on_sightings(seen, f.nav(), 0.0, 0.0) is not None
    est.on_navdata(f.step(DT), f.t)
    assert est.on_sightings(seen, f.nav(), f.t, f.t) is not None        # hovering: same view
    cd = est.current(f.t)
    assert f.error(cd) < 1.0 and abs(wrap_deg(cd.yaw_deg - yaw)) < 0.1


def test_a_navdata_gap_widens_the_uncertainty() -> None:
    """After a 2 s silence of the navdata, the position is less certain than after 2 s of
    regular navdata (the speed in between was not measured)."""
    def run(gap: bool) -> float:
        est = PositionEstimator(LINE, EXACT)
        f = Flight(1000.0, 0.0, 0.0)
        f.vy_world = 300.0
        est.on_navdata(f.nav(), f.t)
        est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t, f.t)
        for i in range(60):
            nav = f.step(DT)
            if not gap or i == 59:
                est.on_navdata(nav, f.t)
        assert f.error(est.current(f.t)) < 1.0           # the speed did not change: still exact
        return est.current(f.t).sigma_xy_mm
    assert run(gap=True) > 3 * run(gap=False)


def test_a_capture_between_two_navdata_is_placed_in_time() -> None:
    """A picture taken between two navdata packets (no navdata of its own) is moved back to the
    earlier packet by the odometry of the fraction of the interval: still exact."""
    est = PositionEstimator(LINE, EXACT)
    f = Flight(1000.0, 0.0, 90.0)
    f.vx_world = 600.0
    est.on_navdata(f.nav(), f.t)
    for _ in range(3):
        est.on_navdata(f.step(DT), f.t)
    t_prev = f.t
    f.step(DT / 3)                                              # the capture instant, no navdata
    seen, t_c = visible(LINE, f.pose()), f.t
    est.on_navdata(f.step(2 * DT / 3), f.t)
    est.on_navdata(f.step(DT), f.t)
    assert t_prev < t_c < f.t
    assert est.on_sightings(seen, None, t_c, f.t) is not None
    assert f.error(est.current(f.t)) < 1.0


def test_a_known_link_latency_is_compensated() -> None:
    """With navdata_latency_s set, a navdata received at t counts as measured at t - latency,
    and current(t) is predicted over the latency: the estimate is of now, not 40 ms ago."""
    lat = 0.04
    est = PositionEstimator(LINE, EstimatorConfig(navdata_latency_s=lat, initial_scale=1.0))
    f = Flight(1000.0, 0.0, 90.0)
    f.vx_world = 500.0
    est.on_navdata(f.nav(), f.t + lat)
    est.on_sightings(visible(LINE, f.pose()), f.nav(), f.t + lat, f.t + lat)
    for _ in range(10):
        est.on_navdata(f.step(DT), f.t + lat)
    cd = est.current(f.t + lat)
    assert cd.x == pytest.approx(f.x + 500.0 * lat, abs=1.0)
    assert cd.fix_age_s == pytest.approx(10 * DT + lat, abs=1e-6)
    assert cd.navdata_age_s == pytest.approx(0.0, abs=1e-9)


def _fly_east(est: PositionEstimator, f: Flight, floor: dict, seconds: float) -> None:
    """Fly east at 400 mm/s for ``seconds`` over the tags really on the ``floor``."""
    f.vx_world = 400.0
    for i in range(int(seconds / DT)):
        nav = f.step(DT)
        est.on_navdata(nav, f.t)
        if i % 2 == 0:
            est.on_sightings(visible(floor, f.pose()), nav, f.t, f.t)


def test_a_moved_tag_is_found_and_no_longer_used() -> None:
    """Tag 4 lies 300 mm from where the table puts it: its single-tag sightings disagree with
    the estimate the other tags and the odometry keep; after a few in a row it is reported as
    moved (where it was seen) and ignored, and the estimate stays on the truth."""
    table = dict(LINE)
    table[4] = (4000.0, 300.0)
    est = PositionEstimator(table)
    f = Flight(0.0, 0.0, 90.0, scale=0.87, drift_deg_s=0.3, psi_offset=-25.0)
    est.on_navdata(f.nav(), f.t)
    _fly_east(est, f, LINE, 12.0)
    assert set(est.moved) == {4}
    m = est.moved[4]
    assert m.distance_mm == pytest.approx(300.0, abs=20.0) and m.dy_mm < 0
    assert m.sightings == est.config.moved_after and "tag 4" in m.text()
    assert 4 not in est.tags and f.error(est.current(f.t)) < 25.0


def test_a_kidnapped_drone_over_one_tag_is_not_a_moved_tag() -> None:
    """Moved a metre unbeknown to the odometry over a single tag, the drone first takes that tag
    for a moved one; the next tag disagrees the same way, so the verdict is withdrawn and the
    filter re-anchors: the drone, not the tags, had moved."""
    est, f = _fly_line(1.0, 0.0)                   # ends near x = 3200 over tag 3
    f.x += 800.0                                     # now over tag 4, the estimate still at 3200
    _fly_east(est, f, LINE, 3.0)
    assert est.moved == {} and [m.value for m, by, _ in est.revoked] == [4]
    assert est.revoked[0][1] == 5
    assert f.error(est.current(f.t)) < 5.0

"""Real-time helpers: thread priority (best effort, reported) and the GIL switch interval."""

from __future__ import annotations

import os
import sys
import threading

import pytest

from ardrone_gcs.link.realtime import SwitchInterval, raise_thread_priority


def _in_thread(**kwargs) -> tuple[str, object]:
    out: list = []

    def body():
        got = raise_thread_priority(**kwargs)
        tid = threading.get_native_id()
        policy = os.sched_getscheduler(tid) if hasattr(os, "sched_getscheduler") else None
        out.append((got, policy, os.getpriority(os.PRIO_PROCESS, tid)))

    t = threading.Thread(target=body)          # a throwaway thread: never the test's own
    t.start()
    t.join(5.0)
    return out[0]


def test_priority_reports_what_the_system_granted():
    """The result names the policy the thread really has afterwards."""
    got, policy, nice = _in_thread(realtime=True, nice=-5)
    if got == "fifo":
        assert policy == os.SCHED_FIFO
    elif got == "nice -5":
        assert nice == -5
    else:
        assert got == "normal"


def test_nothing_asked_means_normal():
    """realtime=False and nice=None leave the thread as it is: the nice level it was born with
    (the process's: 0, or more when the suite itself runs under ``nice``)."""
    born = os.getpriority(os.PRIO_PROCESS, 0)
    got, policy, nice = _in_thread(realtime=False, nice=None)
    assert got == "normal" and nice == born
    if policy is not None:
        assert policy == os.SCHED_OTHER


def test_switch_interval_is_applied_and_restored():
    """apply() sets the interval once; restore() puts the previous value back."""
    before = sys.getswitchinterval()
    s = SwitchInterval(0.002)
    s.apply()
    s.apply()
    assert sys.getswitchinterval() == pytest.approx(0.002)
    s.restore()
    assert sys.getswitchinterval() == pytest.approx(before)
    SwitchInterval(None).apply()
    assert sys.getswitchinterval() == pytest.approx(before)

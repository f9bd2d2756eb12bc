"""run_app: quitting stops every thread of the runtime, also when the app dies of an error."""

from __future__ import annotations

import argparse
import threading
import time

import pytest

from ardrone_gcs.runtime import Runtime, RuntimeConfig
from ardrone_gcs.ui import app as app_module
from ardrone_gcs.ui.app import GcsApp, run_app

from runtime.fakes import FakeFactory

pytestmark = pytest.mark.ui


def realtime_fake(**kw):
    return Runtime(RuntimeConfig(mode="realtime", sim=True), FakeFactory(**kw))


@pytest.fixture
def headless(monkeypatch):
    """GcsApp.run without a terminal, quitting by itself after ``quit_after`` seconds."""
    state = {"quit_after": 0.5}
    original_run, original_mount = GcsApp.run, GcsApp.on_mount

    def on_mount(self):
        original_mount(self)
        self.set_timer(state["quit_after"], self.exit)

    monkeypatch.setattr(GcsApp, "on_mount", on_mount)
    monkeypatch.setattr(GcsApp, "run", lambda self, *a, **kw: original_run(self, headless=True))
    return state


def test_quit_closes_the_runtime_and_its_threads(monkeypatch, headless):
    """A normal quit returns 0; the runtime is closed and its worker thread is gone."""
    made = []
    monkeypatch.setattr(app_module.Runtime, "from_args",
                        classmethod(lambda cls, args: made.append(realtime_fake()) or made[-1]))
    before = set(threading.enumerate())
    assert run_app(argparse.Namespace()) == 0
    rt = made[0]
    assert rt.pipe.bundle.link.closed and not rt.threads
    time.sleep(0.05)
    assert [t.name for t in set(threading.enumerate()) - before if t.is_alive()] == []


def test_an_error_in_the_app_still_closes_everything(monkeypatch, headless, capsys):
    """The app dies of an exception while polling: run_app still closes the runtime."""
    made = []

    def broken(cls, args):
        rt = realtime_fake()
        calls = {"n": 0}
        original = rt.snapshot

        def snapshot():
            calls["n"] += 1
            if calls["n"] > 3:
                raise RuntimeError("snapshot exploded")
            return original()
        rt.snapshot = snapshot
        made.append(rt)
        return rt
    monkeypatch.setattr(app_module.Runtime, "from_args", classmethod(broken))
    headless["quit_after"] = 5.0
    before = set(threading.enumerate())
    code = run_app(argparse.Namespace())
    assert code != 0
    rt = made[0]
    assert rt.pipe.bundle.link.closed and not rt.threads
    time.sleep(0.05)
    assert [t.name for t in set(threading.enumerate()) - before if t.is_alive()] == []


def test_the_tui_raises_textuals_frame_cap_before_importing_it():
    """TEXTUAL_FPS is read when Textual is first imported: the command line sets it before, and
    keeps a value of the user's own."""
    import os
    import subprocess
    import sys

    code = ("import importlib.util, os, sys, types\n"
            "import ardrone_gcs.cli as cli\n"
            "spec = importlib.util.find_spec('ardrone_gcs.ui.app')\n"
            "assert 'textual' not in sys.modules, 'imported Textual before the TUI starts'\n"
            "fake = types.ModuleType('ardrone_gcs.ui.app')\n"
            "fake.__spec__ = spec\n"
            "def run_app(args):\n"
            "    import textual.constants\n"
            "    print(os.environ['TEXTUAL_FPS'], textual.constants.MAX_FPS)\n"
            "    return 0\n"
            "fake.run_app = run_app\n"
            "sys.modules['ardrone_gcs.ui.app'] = fake\n"
            "cli._run_tui(None, None)\n")
    env = {k: v for k, v in os.environ.items() if k != "TEXTUAL_FPS"}
    for own, expected in ((None, ["120", "120"]), ("30", ["30", "30"])):
        if own is not None:
            env["TEXTUAL_FPS"] = own
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, check=True).stdout.split()
        assert out == expected

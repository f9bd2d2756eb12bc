"""Every case of tracker issue 15 as a new user meets it: a clear line and the right exit status,
nothing lost, no traceback (each was a traceback, a hang, a silent overwrite or a silent
acceptance before)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ardrone_gcs.cli import main

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "plans" / "square.yaml"
DEMO = ROOT / "tag_tables" / "demo.yaml"
UVLC = ROOT / "tests" / "fixtures" / "video" / "synthetic" / "uvlc_qcif_q31_random.uvlc"
NAVDATA = ROOT / "tests" / "fixtures" / "navdata" / "ardrone1-fw1.7.11-bootstrap.bin"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """``ardrone-gcs ARGV`` in this process: (exit status, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:                   # argparse's own exit (options)
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def spawn(*argv: str, stdout=subprocess.PIPE, close_stdout: bool = False, cwd=None):
    """``python -m ardrone_gcs ARGV`` in a child; with ``close_stdout`` its reader is gone."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "ardrone_gcs", *map(str, argv)], stdout=stdout,
                            stderr=subprocess.PIPE, env=env, cwd=cwd)
    if close_stdout:
        proc.stdout.close()                     # the reader went away before the first line
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    return proc.returncode, err


@pytest.fixture
def plan(tmp_path) -> Path:
    p = tmp_path / "p.yaml"
    p.write_text(PLAN.read_text().replace("../tag_tables/demo.yaml", str(DEMO)))
    return p


# -- data lost ------------------------------------------------------------------------------
def test_inspect_video_never_overwrites_its_capture(capsys, tmp_path):
    """``inspect video cap.uvlc --png cap.uvlc`` overwrote the capture with the PNG."""
    cap = tmp_path / "cap.uvlc"
    shutil.copy(UVLC, cap)
    code, out, err = run(capsys, "inspect", "video", cap, "--png", cap)
    assert code == 1 and cap.read_bytes() == UVLC.read_bytes()
    assert err == f"{cap}: is also an input of this command ({cap}): refusing to overwrite it " \
                  "with the PNG picture\n"


def test_report_never_overwrites_its_flight_log(capsys, small_log):
    """``report a.gcslog --csv a.gcslog`` replaced the log with the CSV and exited 0."""
    before = small_log.read_bytes()
    code, out, err = run(capsys, "report", small_log, "--csv", small_log)
    assert code == 1 and small_log.read_bytes() == before and "is also an input" in err


def test_fly_never_overwrites_its_plan(capsys, plan):
    """``fly p.yaml --record p.yaml`` / ``--report p.yaml`` overwrote the plan."""
    text = plan.read_text()
    for option in ("--record", "--report"):
        code, out, err = run(capsys, "fly", plan, "--sim", "--fast", "--quiet", option, plan)
        assert code == 1 and plan.read_text() == text
        assert err.startswith(f"{plan}: is also an input of this command")
        assert "success" not in out                 # refused before the flight


def test_fly_never_overwrites_an_earlier_flight_log(capsys, plan, small_log):
    """``fly p.yaml --record b.gcslog`` silently overwrote an earlier flight's log."""
    before = small_log.read_bytes()
    code, out, err = run(capsys, "fly", plan, "--sim", "--fast", "--quiet", "--record", small_log)
    assert code == 1 and small_log.read_bytes() == before
    assert "is an existing flight log" in err and "--force" in err


def test_an_unwritable_report_is_refused_before_the_flight(capsys, plan, unwritable_dir):
    """``fly --report ro/r.json`` failed with a traceback after the whole flight."""
    code, out, err = run(capsys, "fly", plan, "--sim", "--fast", "--quiet", "--no-record",
                         "--report", unwritable_dir / "r.json")
    assert code == 1 and out == "" and err.count("\n") == 1
    assert err.startswith(f"{unwritable_dir / 'r.json'}: cannot write")


def test_unwritable_outputs_are_one_line(capsys, small_log, unwritable_dir):
    """``report --csv ro/...``, ``tags --png ro/pngs``, ``diaspec --stubs ro/...``: PermissionError
    tracebacks before; now one line naming the path, exit 1."""
    for argv in (("report", small_log, "--csv", unwritable_dir / "t.csv"),
                 ("tags", "--print", "0-1", "--png", unwritable_dir / "pngs"),
                 ("diaspec", "--stubs", unwritable_dir / "stubs")):
        code, out, err = run(capsys, *argv)
        assert code == 1 and err.count("\n") == 1 and str(unwritable_dir) in err, argv


# -- hangs and tracebacks -------------------------------------------------------------------
def test_check_of_an_alias_bomb_and_of_binary_files(capsys, tmp_path):
    """``check bomb.yaml`` hung; a NUL or binary byte was a yaml ReaderError traceback."""
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("".join(f"{c}: &{c} [{', '.join(['*' + p] * 9) if p else 'x'}]\n"
                            for p, c in zip([""] + list("abcdefgh"), "abcdefghi")))
    nul = tmp_path / "nul.yaml"
    nul.write_bytes(b"name: x\x00\n")
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(bytes(range(256)))
    code, out, err = run(capsys, "check", bomb, nul, binary)
    assert code == 1
    assert f"{bomb}:" in out and "refused" in out
    assert f"{nul}:1: a NUL byte" in out and f"{binary}:1: " in out


def test_replay_speed_zero_or_negative_is_refused(capsys, small_log):
    """``replay LOG --headless --speed 0`` / ``-1`` hung and printed nothing."""
    for speed in ("0", "-1", "nan"):
        code, out, err = run(capsys, "replay", small_log, "--headless", f"--speed={speed}")
        assert code == 2 and err.count("\n") == 1 and "--speed" in err
    code, out, err = run(capsys, "replay", small_log, "--headless", "--fast", "--speed", "2")
    assert code == 2 and "do not go together" in err


@pytest.mark.parametrize("argv", [("sim", "--navdata-port", "99999"), ("sim", "--navdata-port=-1"),
                                  ("sim", "--at-port", "70000"), ("sim", "--seed=-1"),
                                  ("sim", "--duration=-5"), ("sim", "--duration", "nan"),
                                  ("fly", "p.yaml", "--sim", "--seed=-1"),
                                  ("fly", "p.yaml", "--sim", "--timeout", "nan"),
                                  ("fly", "p.yaml", "--sim", "--timeout=-1"),
                                  ("tags", "--grid", "2x2", "--spacing", "nan"),
                                  ("tags", "--grid", "2x2", "--spacing", "inf"),
                                  ("tags", "--grid", "2x2", "--origin=nan,0"),
                                  ("tags", "--print", "0-3", "--spacing", "1000"),
                                  ("tags", "--grid", "2x2", "--paper", "letter"),
                                  ("fly", "p.yaml", "--seed", "3"),
                                  ("--plan", "p.yaml", "check", "p.yaml")])
def test_bad_or_misplaced_options_are_one_line_and_exit_2(capsys, argv):
    """Ports out of range (an OverflowError traceback), negative seeds and durations (accepted;
    the flight failed or the simulator stopped at once), NaN spacings (nan coordinates written),
    options that do not apply (silently ignored): each one line, exit 2, nothing done."""
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and err.count("\n") == 1, err


def test_broken_pipes_exit_quietly(tmp_path):
    """``tags --png | head``, ``inspect navdata | head``, ``diaspec --graph | head``: a
    BrokenPipeError traceback before; now no output on stderr, as Unix tools."""
    for argv in (("tags", "--print", "0-63", "--png", tmp_path / "pngs"),
                 ("inspect", "navdata", NAVDATA), ("diaspec", "--graph")):
        code, err = spawn(*argv, close_stdout=True)
        assert err == "" and code in (0, 141), (argv, code, err)


def test_a_full_disk_is_one_line():
    """``diaspec --graph > /dev/full``: an OSError ENOSPC traceback before."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    with open("/dev/full", "wb") as full:
        code, err = spawn("diaspec", "--graph", stdout=full)
    assert code == 1 and err == "ardrone-gcs: standard output: no space left on the device\n"


def test_report_csv_to_a_full_device_is_one_line(capsys, small_log):
    """ENOSPC while writing a named output names it."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    code, out, err = run(capsys, "report", small_log, "--csv", "/dev/full")
    assert code == 1 and err == "/dev/full: cannot write: no space left on the device\n"


def test_diaspec_of_a_binary_file_is_one_line(capsys, tmp_path):
    """``diaspec --spec garbage.bin``: a UnicodeDecodeError traceback before."""
    garbage = tmp_path / "garbage.bin"
    garbage.write_bytes(b"device X {\n\xff\xfe\x00\x01")
    code, out, err = run(capsys, "diaspec", "--spec", garbage)
    assert code == 1 and err.startswith(f"{garbage}:2:") and err.count("\n") == 1


def test_a_huge_wind_is_refused_before_take_off(capsys, plan, tmp_path):
    """``--sim-config`` with ``wind: {x: 1.0e+300}`` was accepted, then failed after take-off."""
    scenario = tmp_path / "wind.yaml"
    scenario.write_text("wind: {x: 1.0e+300}\n")
    code, out, err = run(capsys, "fly", plan, "--sim", "--fast", "--no-record",
                         "--sim-config", scenario)
    assert code == 1 and out == ""
    assert err == f"{scenario}:1: wind.x: expected a number in -10000..10000, got 1e+300\n"


# -- silently wrong -------------------------------------------------------------------------
def test_replay_with_a_bad_plan_or_table_is_an_error(capsys, small_log, tmp_path):
    """``replay LOG --tags /missing.yaml``, ``--tags bad.yaml``, ``--plan bad.yaml``: exit 0, no
    message, 0 fixes before."""
    bad_table = tmp_path / "bad_table.yaml"
    bad_table.write_text("name: t\ntags:\n  99: {x: 0, y: 0}\n")
    bad_plan = tmp_path / "bad_plan.yaml"
    bad_plan.write_text(f"name: p\ntags: {DEMO}\nwaypoints: []\n")
    for argv, where in ((("--tags", tmp_path / "missing.yaml"), "missing.yaml: "),
                        (("--tags", bad_table), f"{bad_table}:3: "),
                        (("--plan", bad_plan), f"{bad_plan}:3: ")):
        code, out, err = run(capsys, "replay", small_log, "--headless", "--fast", *argv)
        assert code == 1 and where in err and out == "", (argv, err)


def test_fly_prints_every_problem_of_the_plan(capsys, tmp_path):
    """A plan with several problems: ``fly`` printed only the first (``check`` listed them all)."""
    p = tmp_path / "multi.yaml"
    p.write_text(f"name: m\ntags: {DEMO}\nwaypoints:\n  - {{x: 0, y: 0, z: 1}}\n"
                 "  - {x: 0, y: 0, z: 9}\n  - {x: 0}\n")
    code, out, err = run(capsys, "fly", p, "--sim", "--fast", "--no-record")
    assert code == 1 and out == "" and len(err.splitlines()) == 3
    assert [line.split(":")[1] for line in err.splitlines()] == ["4", "5", "6"]


def test_a_table_given_as_a_plan_and_a_directory_as_a_table(capsys, tmp_path):
    """``fly tag_tables/demo.yaml`` said "the plan is empty"; ``check`` of a plan whose tags is a
    directory said "does not exist"."""
    code, out, err = run(capsys, "fly", DEMO, "--sim", "--fast", "--no-record")
    assert code == 1 and "this is a tag table, not a flight plan" in err
    (tmp_path / "tables").mkdir()
    p = tmp_path / "p.yaml"
    p.write_text("name: t\ntags: tables\nwaypoints:\n  - {x: 0, y: 0}\n")
    code, out, err = run(capsys, "check", p)
    assert code == 1 and "is a directory" in out


def test_inspect_image_of_a_missing_path_or_a_directory(capsys, tmp_path):
    """``inspect image`` on a missing path or a directory printed an OpenCV warning and "not a
    picture OpenCV can read"; now what is wrong with the path."""
    code, out, err = run(capsys, "inspect", "image", tmp_path / "none.png")
    assert code == 1 and err == f"{tmp_path / 'none.png'}: file not found\n"
    code, out, err = run(capsys, "inspect", "image", tmp_path)
    assert code == 1 and err == f"{tmp_path}: is a directory, not a file\n"


def test_an_internal_error_is_short_and_the_traceback_needs_debug(capsys, monkeypatch):
    """An unexpected exception: a short message (no traceback); with --debug the traceback."""
    from ardrone_gcs.cli import check

    def boom(args):
        raise RuntimeError("an invariant broke")

    monkeypatch.setattr(check, "run", boom)
    code, out, err = run(capsys, "check", "x.yaml")
    assert code == 70 and err.count("\n") == 1
    assert "internal error: RuntimeError: an invariant broke" in err and "--debug" in err
    with pytest.raises(RuntimeError):
        main(["--debug", "check", "x.yaml"])


def test_the_seed_bounds_agree():
    """The command line's seed range is the scenario file's."""
    from ardrone_gcs.cli._options import SEED_MAX
    from ardrone_gcs.sim.scenario import SEED_MAX as FILE_SEED_MAX

    assert SEED_MAX == FILE_SEED_MAX

"""``tag_detect.py``'s read-rate sets, cached once and read again in a minute.

The realistic and harsh sets of ``benchmarks/tag_detect.py`` take minutes to render; a
detector change needs them read many times. ``build`` renders each set once (``run_realistic``
and ``run_photo_bare``'s exact draws, so the pictures are the benchmark's own) and keeps the
pictures with their truth in ``--cache`` (one ``.npz`` per set, ~46 MB for 600 pictures; an
existing file is kept, never overwritten); ``read`` reads every cached set with the detector on
``sys.path`` (this tree's) and prints, per set, the read rate per altitude band and the wrong
values, with the pictures missed (``--misses``). The figures are the benchmark's: the same
pictures and the same rules (``tag_detect._where_printed``).

Sets: NAME_SEED_N, NAME one of realistic, room (the harsh set, a lamp on the ceiling), tag
(the glare at the tag), blur, shadow, glare, no-glare (the harsh parts), photo-bare (N bare
photographic floors); the default list is the benchmark's (seed 11, 200 a band; 10,000 bare
floors, seed 13) and two more seeds of the realistic, room and tag sets (31: 200, 41: 300).

Usage: ``python benchmarks/tag_detect_cached.py build [--cache DIR] [--sets ...]``, then
``python benchmarks/tag_detect_cached.py read [--cache DIR] [--sets ...] [--misses] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import tag_detect as td  # noqa: E402

from ardrone_gcs.cameramodel import CameraPose  # noqa: E402

DEFAULT_SETS = [f"{n}_11_200" for n in ("realistic", "room", "tag", "blur", "shadow", "glare", "no-glare")] + [
    f"{n}_{s}" for s in ("31_200", "41_300") for n in ("realistic", "room", "tag")] + ["photo-bare_13_10000"]
KINDS = ("realistic", "room", "tag", "blur", "shadow", "glare", "no-glare", "photo-bare")


def _parse(name: str) -> tuple[str, int, int]:
    """A set's name, KIND_SEED_N, as (kind, seed, pictures per band)."""
    kind, _, rest = name.partition("_")
    seed, _, n = rest.partition("_")
    if kind not in KINDS or not seed.isdigit() or not n.isdigit() or int(n) < 1:
        raise SystemExit(f"unknown set {name!r}: KIND_SEED_N, KIND one of {', '.join(KINDS)}")
    return kind, int(seed), int(n)


def build(name: str, path: Path) -> int:
    """Render set ``name`` as the benchmark does and keep it at ``path``; the pictures' count."""
    kind, seed, n = _parse(name)
    imgs: list[np.ndarray] = []
    values: list[int] = []
    poses: list[tuple[float, ...]] = []
    pending: dict[str, object] = {}
    pose_of, detect = td._realistic_pose, td.detect_tags

    def record_pose(rng, fr, v, lo, hi, max_tilt):          # the benchmark's pose, kept
        p = pose_of(rng, fr, v, lo, hi, max_tilt)
        pending["v"], pending["p"] = v, p
        return p

    def record(img: np.ndarray) -> list:                    # the benchmark's picture, kept
        imgs.append(img.copy())
        p = pending.get("p")
        values.append(-1 if kind == "photo-bare" else int(pending["v"]))
        poses.append((0.0,) * 6 if kind == "photo-bare" else
                      (p.x, p.y, p.altitude, p.yaw_deg, p.roll_deg, p.pitch_deg))
        return []

    td._realistic_pose, td.detect_tags = record_pose, record
    try:
        if kind == "photo-bare":
            td.run_photo_bare(n, seed=seed)
        elif kind == "realistic":
            td.run_realistic(n, harsh=False, seed=seed)
        elif kind in ("room", "tag"):
            td.run_realistic(n, harsh=True, seed=seed, glare_at=kind)
        else:
            td.run_realistic(n, harsh=True, seed=seed, part=kind)
    finally:
        td._realistic_pose, td.detect_tags = pose_of, detect
    band = np.zeros(n, int) if kind == "photo-bare" else np.repeat(np.arange(len(td.BANDS)), n)
    tmp = path.with_suffix(".part.npz")
    np.savez(tmp, imgs=np.array(imgs), values=np.array(values), poses=np.array(poses, float), band=band)
    tmp.rename(path)
    return len(imgs)


def read(path: Path) -> dict[str, object]:
    """Read rates per band, wrong values and misses of one cached set with this tree's detector."""
    d = np.load(path)
    imgs, vals, poses, band = d["imgs"], d["values"], d["poses"], d["band"]
    ok, total = np.zeros(len(td.BANDS)), np.zeros(len(td.BANDS))
    wrong: list[tuple[int, list[int]]] = []
    misses: list[int] = []
    t0 = time.process_time()
    for i in range(len(imgs)):
        found = td.detect_tags(imgs[i])
        if vals[i] < 0:                                     # a bare floor: every tag is wrong
            if found:
                wrong.append((i, [s.value for s in found]))
            continue
        total[band[i]] += 1
        if any(s.value == vals[i] for s in found):
            ok[band[i]] += 1
        else:
            misses.append(i)
        pose = CameraPose(*poses[i])
        bad = [s.value for s in found if not td._where_printed(s, pose)]
        if bad:
            wrong.append((i, bad))
    rates = {f"{lo / 1000:.1f}-{hi / 1000:.1f}m": round(float(o / t), 4) if t else None
             for (lo, hi), o, t in zip(td.BANDS, ok, total)}
    return {"read_rate": rates, "wrong_values": sum(len(w) for _, w in wrong), "wrong": wrong,
            "misses": misses, "cpu_ms": round((time.process_time() - t0) / len(imgs) * 1e3, 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("build", "read"))
    ap.add_argument("--cache", type=Path, default=Path("/tmp/tag_detect_cache"))
    ap.add_argument("--sets", nargs="*", default=DEFAULT_SETS)
    ap.add_argument("--misses", action="store_true", help="list the pictures missed")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    for name in args.sets:
        _parse(name)
    if args.what == "build":
        args.cache.mkdir(parents=True, exist_ok=True)
        for name in args.sets:
            path = args.cache / f"{name}.npz"
            if path.exists():
                print(f"{name}: kept ({path})")
                continue
            print(f"{name}: {build(name, path)} pictures -> {path}", flush=True)
        return 0
    result: dict[str, object] = {}
    for name in args.sets:
        path = args.cache / f"{name}.npz"
        if not path.exists():
            raise SystemExit(f"{path} is not cached: run `tag_detect_cached.py build --sets {name}` first")
        r = result[name] = read(path)
        if not args.json:
            rates = " / ".join("-" if v is None else f"{100 * v:.1f}" for v in r["read_rate"].values())
            print(f"{name:22s} {rates:20s} % wrong {r['wrong_values']} {r['wrong'][:6]} ({r['cpu_ms']} ms)")
            if args.misses:
                print(f"  missed: {r['misses']}")
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Fuzzing: random and mutated datagrams give a decoded value or the typed protocol error, fast.

Each decoder gets at least 100,000 inputs from a seeded ``random.Random``: pure random bytes,
and mutations (bit flips, byte overwrites, cuts, insertions, deletions, splices, size-field
edits) of the real fixtures and of encoder output. Anything other than a decoded value or a
``ProtocolError`` fails the test; the pytest timeout bounds the time, so a hang fails too.
"""

from __future__ import annotations

import random
import struct

import pytest

from ardrone_gcs.errors import ATError, NavdataError, ProtocolError
from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import Demo, Navdata, decode_navdata, encode_navdata

N = 100_000


def mutate(rng: random.Random, data: bytes, pool: list[bytes]) -> bytes:
    """One to four random edits of ``data``."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(8)
        if op == 0 and b:                                   # flip a bit
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        elif op == 1 and b:                                 # overwrite a byte
            b[rng.randrange(len(b))] = rng.choice((0, 0xFF, 0x0D, 0x0A, 0x2C, 0x22, rng.randrange(256)))
        elif op == 2:                                       # cut the tail
            del b[rng.randrange(len(b) + 1):]
        elif op == 3:                                       # insert random bytes
            i = rng.randrange(len(b) + 1)
            b[i:i] = rng.randbytes(rng.randint(1, 8))
        elif op == 4 and b:                                 # delete a run
            i = rng.randrange(len(b))
            del b[i:i + rng.randint(1, 16)]
        elif op == 5:                                       # splice another sample in
            other = rng.choice(pool)
            i, j = rng.randrange(len(b) + 1), rng.randrange(len(other) + 1)
            b[i:] = other[j:]
        elif op == 6 and len(b) >= 20:                      # edit an option size field
            i = rng.randrange(16, len(b) - 3)
            struct.pack_into("<H", b, i, rng.choice((0, 1, 3, 4, 0xFFFF, rng.randrange(0x10000))))
        else:                                               # duplicate a slice
            i = rng.randrange(len(b) + 1)
            b[i:i] = b[i:i + rng.randint(1, 32)]
    return bytes(b)


def navdata_pool(fixtures_dir) -> list[bytes]:
    fixtures = fixtures_dir / "navdata"
    pool = [(fixtures / "node-ar-drone-navdata.bin").read_bytes(),
            (fixtures / "ardrone1-fw1.7.11-bootstrap.bin").read_bytes()]
    rng = random.Random(7)
    for k in range(20):
        demo = Demo(ctrl_state=(rng.randrange(9) << 16) | rng.randrange(12), battery_pct=rng.randrange(101),
                    theta_mdeg=rng.uniform(-3e4, 3e4), altitude_mm=rng.randrange(3000))
        opts = [(rng.randrange(2, 30), rng.randbytes(rng.randrange(60))) for _ in range(rng.randrange(4))]
        pool.append(encode_navdata(rng.getrandbits(32), k, k & 1, demo, rng.getrandbits(32), opts))
    return pool


def at_pool() -> list[bytes]:
    cmds = [at.ref(1, takeoff=True), at.pcmd(2, Motion(0.1, -0.8, 0.3, -1)), at.pcmd(3, None),
            at.ftrim(4), at.config(5, "general:navdata_demo", True), at.config_ids(6, "0", "1", "2"),
            at.ctrl(7, 5), at.comwdg(8), at.led(9, 3, 2.5, 4), at.anim(10, 6, 5000),
            at.pmode(11, 2), at.misc(12, 2, 20, 2000, 3000), at.zap(13, 1)]
    return at.pack(cmds) + cmds + [b"".join(cmds[:5]).replace(b"\r", b"\n")]


@pytest.mark.timeout(120)
def test_fuzz_navdata_decoder(fixtures_dir):
    """100,000 random/mutated datagrams: decode_navdata returns a Navdata or raises NavdataError."""
    rng = random.Random(20111)
    pool = navdata_pool(fixtures_dir)
    ok = errors = 0
    for i in range(N):
        if i % 10 == 0:
            data = rng.randbytes(rng.randrange(64))
            if rng.random() < 0.5:
                data = b"\x88\x77\x66\x55" + data
        else:
            data = mutate(rng, rng.choice(pool), pool)
        try:
            result = decode_navdata(data)
        except NavdataError:
            errors += 1
            continue
        assert isinstance(result, Navdata)
        ok += 1
    assert ok + errors == N
    assert ok > 1000 and errors > 1000      # both paths were really exercised


@pytest.mark.timeout(120)
def test_fuzz_at_decoder():
    """100,000 random/mutated datagrams: decode_datagram returns a batch, never raises or hangs."""
    rng = random.Random(1011)
    pool = at_pool()
    commands = unknown = malformed = 0
    for i in range(N):
        if i % 10 == 0:
            data = rng.randbytes(rng.randrange(128))
        else:
            data = mutate(rng, rng.choice(pool), pool)
        try:
            batch = at.decode_datagram(data)
        except ATError:
            continue
        commands += len(batch.commands)
        unknown += batch.unknown
        malformed += batch.malformed
        for c in batch.commands:                 # the typed accessors hold for what was accepted
            for k, kind in enumerate(at.SIGNATURES[c.name]):
                value = c.str_arg(k) if kind == "s" else c.float_arg(k) if kind == "f" else c.int_arg(k)
                assert value is not None
    assert commands > 10_000 and malformed > 1000 and unknown > 100


def test_fuzz_errors_are_protocol_errors():
    """The errors the fuzzers allow are the protocol branch of the error tree."""
    assert issubclass(NavdataError, ProtocolError) and issubclass(ATError, ProtocolError)


@pytest.mark.timeout(120)
def test_cached_decoder_gives_decode_datagrams_batches():
    """``CachedDecoder`` (the simulator's AT decoder) against ``decode_datagram`` on 40,000
    datagrams through one decoder, so that its cache fills and repeats: the pool's commands
    renumbered (plain, leading zeros, beyond 2**32 - 1, signed, with quotes or spaces in the
    number, empty), mutated and random ones; each batch equal, including the numbers."""
    rng = random.Random(808)
    pool = at_pool()
    decoder = at.CachedDecoder()
    decoder.MAX_CACHED = 64                       # it also empties itself along the way
    numbers = ["1", "7", "0", "007", "4294967295", "4294967296", "99999999999", "123456789012",
               "-3", "+3", "3 ", " 3", '"3"', "", "3a", "\u00b2", "\uff13"]
    cached = 0
    for i in range(40_000):
        kind = i % 4
        if kind == 0:
            data = rng.randbytes(rng.randrange(96))
        elif kind == 1:
            data = mutate(rng, rng.choice(pool), pool)
        else:                                      # a pool datagram with other numbers
            text = rng.choice(pool).decode("latin-1")
            pieces = []
            for piece in text.split("\r"):
                name, eq, rest = piece.partition("=")
                if eq:
                    _, comma, args = rest.partition(",")
                    number = rng.choice(numbers) if kind == 2 else str(rng.randrange(1, 10**6))
                    piece = name + eq + number + comma + args
                pieces.append(piece)
            data = "\r".join(pieces).encode("latin-1", "replace")
        try:
            want = at.decode_datagram(data)
        except ATError:
            with pytest.raises(ATError):
                decoder.decode(data)
            continue
        assert decoder.decode(data) == want, data
        cached += len(want.commands)
    assert cached > 15_000 and decoder._known

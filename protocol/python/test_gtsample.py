"""Tests for gtsample, the Python twin of protocol/gt_sample.c: the shared
vectors of protocol/vectors/sample.hex (tests/unit/test_sample.c checks the
same file against the C side), then round trips and the per-pixel sum of
weights that makes a sampled frame's pixels exact.

    python3 -m pytest -q protocol/python
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

import gtsample as gs
from gtvectors import read_vectors, split_line, split_values

VEC = Path(__file__).resolve().parent.parent / "vectors" / "sample.hex"
RECORDS = ("rng", "offset", "subpixel", "term", "reflect", "q12", "sampling", "sums", "lens",
           "point", "time", "square")


def _parse(lineno, line):
    t = split_line(f"{VEC.name}:{lineno}", line, RECORDS)
    if t is None:
        return None
    rec, name, values = t
    ints, blobs, err = split_values(f"{VEC.name}:{lineno}", values, ("hex",))
    return rec, name, ints, blobs.get("hex"), err


ALL = read_vectors(VEC, _parse)


def test_every_record_has_vectors():
    assert {v[0] for v in ALL} == set(RECORDS)


@pytest.mark.parametrize("v", ALL, ids=lambda v: f"{v[0]}:{v[1]}")
def test_vector(v):
    rec, _, f, data, err = v
    one = {k: x[0] for k, x in f.items() if len(x) == 1}
    if rec == "rng":
        assert gs.rng(one["px"], one["py"], one["sample"], one["depth"], one["purpose"]) == one["value"]
    elif rec == "offset":
        assert gs.sample_offset(one["sampler"], one["i"], one["k"], one["r"]) == one["value"]
    elif rec == "point":
        assert gs.sample_point(one["px"], one["py"], one["s"], one["k"], one["depth"],
                               one["purpose"], one["index"], bool(one["disc"])) == (one["x"],
                                                                                    one["y"])
    elif rec == "lens":
        assert gs.lens_point(one["px"], one["py"], one["s"], one["k"]) == (one["x"], one["y"])
    elif rec == "time":
        assert gs.motion_time(one["sx"], one["sy"], one["k"]) == one["value"]
    elif rec == "square":
        assert gs.FRANKLIN[one["y"] * 8 + one["x"]] == one["value"]
    elif rec == "subpixel":
        assert gs.subpixel(one["px"], one["py"], one["s"], one["k"]) == (one["sx"], one["sy"])
        assert gs.from_subpixel(one["sx"], one["sy"], one["k"]) == (one["px"], one["py"], one["s"])
    elif rec == "term":
        assert gs.sample_term(one["w"], one["value"]) == one["term"]
    elif rec == "reflect":
        assert gs.reflect(one["x"], one["n"]) == one["value"]
    elif rec == "q12":
        assert gs.sum_to_q12(one["sum"]) == one["value"]
    elif rec == "sampling":
        if err:
            with pytest.raises(gs.HostMsgError) as e:
                gs.decode_sampling(data)
            assert e.value.code == err
        else:
            got = gs.decode_sampling(data)
            assert got == (one["k"], one["sampler"], one["filter"], f["weight"])
            assert gs.encode_sampling(*got) == data
    else:
        if err:
            with pytest.raises(gs.HostMsgError) as e:
                gs.decode_sums(data)
            assert e.value.code == err
        else:
            y, x0, sums = gs.decode_sums(data)
            assert (y, x0, sums) == (one["y"], one["x0"], f["sum"])
            assert gs.encode_sums(y, x0, sums) == data


def test_encoders_refuse():
    w = [192, 320, 0, 64, 448, 0, 0, 448, 64, 0, 320, 192]
    for bad in ((0, 1, 1, w), (4, 3, 1, w), (4, 2, 1, w), (4, 1, 4, w), (4, 1, 1, w[:-1]),
                (4, 1, 1, [w[0] + 1] + w[1:]), (4, 1, 1, [w[0] + 1] + w[1:-1] + [w[-1] + 1])):
        with pytest.raises(gs.HostMsgError):
            gs.encode_sampling(*bad)
    for bad in ((0, 0, []), (0, 0, [1, 2]), (4100, 0, [1, 2, 3]), (0, 4099, [0] * 6),
                (0, 0, [0] * 51)):
        with pytest.raises(gs.HostMsgError):
            gs.encode_sums(*bad)


def test_rng_spreads():
    # a counter-based generator: neighbouring keys give unrelated numbers
    vals = {gs.rng(px, py, s, 1, 0) for px in range(8) for py in range(8) for s in range(16)}
    assert len(vals) == 8 * 8 * 16
    bits = sum(bin(gs.rng(1, 2, s, 1, 0) ^ gs.rng(1, 2, s + 1, 1, 0)).count("1")
               for s in range(1000)) / 1000
    assert 14 < bits < 18


def test_jittered_stays_in_its_subpixel():
    rnd = random.Random(5)
    for _ in range(2000):
        k = rnd.randint(1, 32)
        i = rnd.randrange(k)
        u = gs.sample_offset(gs.SAMPLER_JITTERED, i, k, rnd.getrandbits(32))
        assert i * 65536 <= u * k < (i + 1) * 65536
    assert gs.sample_offset(gs.SAMPLER_REGULAR, 0, 1, 12345) == 32768  # the pixel centre


def test_round_trips():
    rnd = random.Random(7)
    for _ in range(300):
        n = rnd.randint(1, 16)
        sums = [rnd.getrandbits(32) for _ in range(3 * n)]
        y, x0 = rnd.randrange(4096), rnd.randrange(4096 - n + 1)
        assert gs.decode_sums(gs.encode_sums(y, x0, sums)) == (y, x0, sums)


def test_lens_points_in_disc_and_uniform():
    # every point inside the unit disc; over many pixels the mean is near
    # the centre and the share inside radius 1/2 near 1/4 (uniform area)
    k, n, inner, sx, sy = 4, 0, 0, 0, 0
    for px in range(64):
        for s in range(k * k):
            x, y = gs.lens_point(px, 9, s, k)
            assert x * x + y * y < 1 << 32
            n += 1
            inner += x * x + y * y < 1 << 30
            sx += x
            sy += y
    assert abs(inner / n - 0.25) < 0.04
    assert abs(sx / n) < 3000 and abs(sy / n) < 3000


def test_franklin_square_is_magic():
    # Cook's figure 7: 1..64 once each, every row and column summing to 260,
    # and every half row and half column to 130
    sq = [gs.FRANKLIN[8 * y:8 * y + 8] for y in range(8)]
    assert sorted(gs.FRANKLIN) == list(range(1, 65))
    for i in range(8):
        row, col = sq[i], [sq[y][i] for y in range(8)]
        assert sum(row) == sum(col) == 260
        assert sum(row[:4]) == sum(row[4:]) == sum(col[:4]) == sum(col[4:]) == 130


def _times(k, px, py):
    return [gs.motion_time(px * k + i, py * k + j, k) for j in range(k) for i in range(k)]


def test_motion_time_in_its_stratum():
    # t in [0, 1), in the stratum [(M - 1)/64, M/64) of its cell's M, and the
    # jitter (the low 10 bits) uniform: about a quarter in each quarter
    rnd = random.Random(11)
    quarters = [0] * 4
    for _ in range(20000):
        k = rnd.choice((1, 2, 3, 4, 5, 8, 16, 32))
        sx, sy = rnd.randrange(4096), rnd.randrange(4096)
        t = gs.motion_time(sx, sy, k)
        m = gs.FRANKLIN[gs.square_index(sy, k) * 8 + gs.square_index(sx, k)]
        assert 0 <= t < 65536 and (m - 1) * 1024 <= t < m * 1024
        quarters[(t & 1023) >> 8] += 1
    assert all(abs(q / 20000 - 0.25) < 0.02 for q in quarters)


def test_motion_times_cover_the_shutter():
    # one sample per pixel: every 8 x 8 block of pixels takes all 64 strata
    for bx, by in ((0, 0), (3, 5), (511, 200)):
        cells = {gs.motion_time(8 * bx + x, 8 * by + y, 1) >> 10 for y in range(8) for x in range(8)}
        assert cells == set(range(64))
    # 16 samples: each pixel's 16 instants fall 4 in each quarter of the
    # shutter (the square's index strided by 2: Franklin's 4 x 4 quarters
    # would hold both ends of the shutter or its middle only)
    for px, py in ((0, 0), (1, 0), (0, 1), (7, 3), (100, 201)):
        q = [0] * 4
        for t in _times(4, px, py):
            q[t >> 14] += 1
        assert q == [4, 4, 4, 4], (px, py, q)
    # 64 samples: each pixel all 64 strata; 256: each four times
    assert {t >> 10 for t in _times(8, 5, 9)} == set(range(64))
    c = [0] * 64
    for t in _times(16, 2, 3):
        c[t >> 10] += 1
    assert c == [4] * 64
    # the quarter of the square a pixel would get from (s mod 8) alone: not
    # spread, which is why the index is strided
    corner = [gs.FRANKLIN[8 * y + x] for y in range(4) for x in range(4)]
    assert not any(17 <= m <= 48 for m in corner)


def test_lens_strata_cover_the_square():
    # the lens strata of a pixel's k x k samples are a permutation
    for k in (1, 2, 3, 4, 5, 8, 32):
        seen = {((i + j) % k, (i + 2 * j) % k) for j in range(k) for i in range(k)}
        assert len(seen) == k * k

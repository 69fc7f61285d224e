"""The Python twin of protocol/gt_sample.[ch]: stochastic sampling's shared
arithmetic (the counter-based random numbers, a sample's place in its
pixel, the subpixel coordinates the packets carry, the weighted sums) and
the SAMPLING and SUMS host messages. docs/sampling.md has the design;
protocol/vectors/sample.hex the vectors both sides check. The message
codecs raise gthostlink's HostMsgError, as the other host messages do."""

from gthostlink import HostMsgError

K_MAX = 32
SAMPLER_REGULAR, SAMPLER_JITTERED, SAMPLER_RANDOM = 0, 1, 2
SAMPLERS = 3
FILTER_BOX, FILTER_TENT, FILTER_GAUSSIAN, FILTER_MITCHELL = 0, 1, 2, 3
FILTERS = 4
FILTER_ONE = 2048
SUM_ONE_SHIFT = 20
RNG_JITTER, RNG_TIME, RNG_LENS, RNG_LIGHT, RNG_LOBE = 0, 1, 2, 3, 4
H_SAMPLING = 0x0E
H_SUMS = 0x88
SAMPLING_HEADER_BYTES = 4
SUMS_PER_MSG = 16
SUMS_HEADER_BYTES = 7
PIXEL_MAX = 4096
M32 = 0xFFFFFFFF


def filter_radius(filt: int) -> int:
    return 0 if filt == FILTER_BOX else 2 if filt == FILTER_MITCHELL else 1


def _mix32(x: int) -> int:
    """Chris Wellons' lowbias32 hash."""
    x ^= x >> 16
    x = (x * 0x7FEB352D) & M32
    x ^= x >> 15
    x = (x * 0x846CA68B) & M32
    x ^= x >> 16
    return x


def rng(px: int, py: int, sample: int, depth: int, purpose: int) -> int:
    """32 random bits keyed on (pixel, sample, ray depth, purpose); the
    sample field is 32 bits (the sample in the low 16, gt_sample_point's
    index and draw above)."""
    if not (0 <= px < 4096 and 0 <= py < 4096 and 0 <= sample < 1 << 32 and 0 <= depth < 16
            and 0 <= purpose < 16):
        raise ValueError("rng key out of range")
    key = px | py << 12 | depth << 24 | purpose << 28
    return _mix32(_mix32((key + 0x9E3779B9) & M32) ^ sample)


def sample_offset(sampler: int, i: int, k: int, r: int) -> int:
    """Sample i's place along an axis of its pixel, 1/65536 of a pixel."""
    r &= 0xFFFF
    if sampler == SAMPLER_RANDOM:
        return r
    if sampler == SAMPLER_REGULAR:
        r = 0x8000
    return ((i << 16) + r) // k


def _in_lens(x: int, y: int) -> bool:
    hx, hy = x >> 1, y >> 1
    return hx * hx + hy * hy < 1 << 30


def _stratum(t: int, k: int) -> tuple[int, int]:
    i, j = t % k, t // k
    return (i + j) % k, (i + 2 * j) % k


def sample_point(px: int, py: int, s: int, k: int, depth: int, purpose: int, index: int,
                 disc: bool) -> tuple[int, int]:
    """gt_sample_point: sample s's point of the unit square (each in
    [0, 65536)) or disc (each in [-65536, 65536)) for (depth, purpose, index)."""
    kk, t, a, b = k * k, s, 0, 0
    if kk > 1:
        shift = rng(px, py, 0xFFFF | index << 16, depth, purpose) >> 16
        t = (s + (shift * kk >> 16)) % kk
        a, b = _stratum(t, k)
    for draw in range(15):
        r = rng(px, py, s | index << 16 | draw << 24, depth, purpose)
        x = sample_offset(SAMPLER_JITTERED, a, k, r)
        y = sample_offset(SAMPLER_JITTERED, b, k, r >> 16)
        if not disc:
            return x, y
        x, y = 2 * x - 65536, 2 * y - 65536
        if _in_lens(x, y):
            return x, y
        a, b, k = 0, 0, 1  # after the first: the whole square
    return 0, 0


def lens_point(px: int, py: int, s: int, k: int) -> tuple[int, int]:
    """gt_lens_point: sample s's point of the lens, each in 2^-16 of its radius."""
    i, j = s % k, s // k
    a, b = (i + j) % k, (i + 2 * j) % k
    for depth in range(1, 16):
        r = rng(px, py, s, depth, RNG_LENS)
        x = 2 * sample_offset(SAMPLER_JITTERED, a, k, r) - 65536
        y = 2 * sample_offset(SAMPLER_JITTERED, b, k, r >> 16) - 65536
        if _in_lens(x, y):
            return x, y
        a, b, k = 0, 0, 1  # after the first: the whole square
    return 0, 0


# Franklin's 8 x 8 magic square (Cook, "Stochastic sampling", figure 7), row by row
FRANKLIN = (52, 61, 4, 13, 20, 29, 36, 45,
            14, 3, 62, 51, 46, 35, 30, 19,
            53, 60, 5, 12, 21, 28, 37, 44,
            11, 6, 59, 54, 43, 38, 27, 22,
            55, 58, 7, 10, 23, 26, 39, 42,
            9, 8, 57, 56, 41, 40, 25, 24,
            50, 63, 2, 15, 18, 31, 34, 47,
            16, 1, 64, 49, 48, 33, 32, 17)


def square_index(s: int, k: int) -> int:
    """gt_square_index: the square's column (row) for subpixel coordinate s."""
    p = s // k
    return (p + (s - p * k) * 8 // k) & 7


def motion_time(sx: int, sy: int, k: int) -> int:
    """gt_motion_time: the ray's instant of the shutter, Q16 in [0, 65536)."""
    m = FRANKLIN[square_index(sy, k) * 8 + square_index(sx, k)]
    return (m - 1) << 10 | (rng(sx, sy, 0, 1, RNG_TIME) & 1023)


def subpixel(px: int, py: int, s: int, k: int) -> tuple[int, int]:
    """The pixel fields of sample s of pixel (px, py) in a sampled frame."""
    return px * k + s % k, py * k + s // k


def from_subpixel(sx: int, sy: int, k: int) -> tuple[int, int, int]:
    """(px, py, s) back from the packets' pixel fields."""
    return sx // k, sy // k, (sy % k) * k + sx % k


def sample_term(w: int, value: int) -> int:
    """floor(w * value / 2^14), as the nodes compute it in 32 bits."""
    a, b = w * (value >> 8), w * (value & 255)
    return (a + (b >> 8)) >> 6


def reflect(x: int, n: int) -> int:
    while x < 0 or x >= n:
        x = -1 - x if x < 0 else 2 * n - 1 - x
    return x


def sum_to_q12(total: int) -> int:
    """A pixel's final sum (u32, two's complement) as Q4.12, negatives 0."""
    s = total - (1 << 32) if total & 0x80000000 else total
    return 0 if s <= 0 else (s + (1 << (SUM_ONE_SHIFT - 13))) >> (SUM_ONE_SHIFT - 12)


def sampling_bytes(k: int, filt: int) -> int:
    if not 1 <= k <= K_MAX or not 0 <= filt < FILTERS:
        return 0
    return SAMPLING_HEADER_BYTES + 2 * k * (2 * filter_radius(filt) + 1)


def _check_sampling(k: int, sampler: int, filt: int, weights: list[int]) -> None:
    n = sampling_bytes(k, filt)
    if not n:
        raise HostMsgError("EINVAL", "k or filter out of range")
    if not 0 <= sampler < SAMPLERS:
        raise HostMsgError("EINVAL", "unknown sampler")
    if sampler == SAMPLER_RANDOM and filt != FILTER_BOX:
        raise HostMsgError("EINVAL", "the random sampler needs the box filter")
    if len(weights) != (n - SAMPLING_HEADER_BYTES) // 2:
        raise HostMsgError("EINVAL", "wrong number of weights")
    if any(not -32768 <= w <= 32767 for w in weights):
        raise HostMsgError("EINVAL", "a weight outside s16")
    if weights != weights[::-1]:
        raise HostMsgError("EINVAL", "the table is not its own mirror")
    if sum(weights) != FILTER_ONE:
        raise HostMsgError("EINVAL", "the weights do not sum to FILTER_ONE")


def encode_sampling(k: int, sampler: int, filt: int, weights: list[int]) -> bytes:
    _check_sampling(k, sampler, filt, weights)
    return bytes([H_SAMPLING, k, sampler, filt]) + b"".join(
        (w & 0xFFFF).to_bytes(2, "big") for w in weights)


def decode_sampling(msg: bytes) -> tuple[int, int, int, list[int]]:
    if not msg:
        raise HostMsgError("ESHORT", "empty")
    if msg[0] != H_SAMPLING:
        raise HostMsgError("EINVAL", "not SAMPLING")
    if len(msg) < SAMPLING_HEADER_BYTES:
        raise HostMsgError("ESHORT", "header cut short")
    k, sampler, filt = msg[1], msg[2], msg[3]
    n = sampling_bytes(k, filt)
    if not n:
        raise HostMsgError("EINVAL", "k or filter out of range")
    if len(msg) != n:
        raise HostMsgError("ESHORT" if len(msg) < n else "EINVAL", "wrong length")
    weights = [int.from_bytes(msg[i:i + 2], "big", signed=True) for i in range(4, n, 2)]
    _check_sampling(k, sampler, filt, weights)
    return k, sampler, filt, weights


SUMS_MARGIN = 2  # SUMS coordinates are the image's plus this
SUMS_COORD_MAX = PIXEL_MAX + 2 * SUMS_MARGIN


def _check_sums(y: int, x0: int, sums: list[int]) -> int:
    count = len(sums) // 3
    if len(sums) % 3 or not 1 <= count <= SUMS_PER_MSG:
        raise HostMsgError("EINVAL", "count outside 1..16")
    if y >= SUMS_COORD_MAX or x0 + count > SUMS_COORD_MAX:
        raise HostMsgError("EINVAL", "beyond 4100")
    return count


def encode_sums(y: int, x0: int, sums: list[int]) -> bytes:
    """sums: 3 per pixel, each u32 (two's complement int32 allowed)."""
    count = _check_sums(y, x0, sums)
    return (bytes([H_SUMS]) + y.to_bytes(2, "big") + x0.to_bytes(2, "big") +
            count.to_bytes(2, "big") + b"".join((s & M32).to_bytes(4, "big") for s in sums))


def decode_sums(msg: bytes) -> tuple[int, int, list[int]]:
    if not msg:
        raise HostMsgError("ESHORT", "empty")
    if msg[0] != H_SUMS:
        raise HostMsgError("EINVAL", "not SUMS")
    if len(msg) < SUMS_HEADER_BYTES:
        raise HostMsgError("ESHORT", "header cut short")
    y, x0, count = (int.from_bytes(msg[i:i + 2], "big") for i in (1, 3, 5))
    if not 1 <= count <= SUMS_PER_MSG or y >= SUMS_COORD_MAX or x0 + count > SUMS_COORD_MAX:
        raise HostMsgError("EINVAL", "count or place out of range")
    n = SUMS_HEADER_BYTES + 12 * count
    if len(msg) != n:
        raise HostMsgError("ESHORT" if len(msg) < n else "EINVAL", "wrong length")
    return y, x0, [int.from_bytes(msg[i:i + 4], "big") for i in range(7, n, 4)]

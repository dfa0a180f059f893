"""The parser fuzzer: generated inputs for every text and image reader; only documented, typed errors may come out.

Shared by the test suite (``tests/test_fuzz_short.py``, a short run) and
``bench/fuzz_parsers.py`` (the full run).

Targets (each input is written to a file and read by the public reader):

* ``movingai_map``  -- :func:`rmbcore.maps.movingai.read_map` on mutated ``.map`` files
* ``movingai_scen`` -- :func:`rmbcore.maps.movingai.read_scen`, with and without the map checks
* ``ros_yaml``      -- :func:`rmbcore.load_map` on ROS map_server YAML (structured values of
  every YAML type, aliases, raw YAML-ish text), next to valid and corrupt images
* ``pgm_text``      -- :func:`rmbcore.load_map` on ASCII/binary PGM headers (``P2``/``P5``)
* ``cell_pair``     -- the ``R,C`` / ``X,Y`` parsers of ``rmbcore plan``
* ``png_data``      -- :func:`rmbcore.load_map` on PNG files built chunk by chunk (every colour
  type, bit depth 8, plain or Adam7-interlaced) whose zlib stream holds all, fewer or more
  rows than the header says; a PNG short of rows that loads is a failure too

An outcome is fine when the reader returns, or raises
:class:`~rmbcore.errors.MapFormatError` / :class:`~rmbcore.errors.InvalidOptionError`
(both ``ValueError``). Anything else -- another exception, or an input taking more than
``--budget`` seconds (a SIGALRM interrupts it) -- is a failure; hypothesis then shrinks it
and the script prints the smallest input and exits 1.

    python bench/fuzz_parsers.py --examples 100000          # the full run (bench/README.md)
    python bench/fuzz_parsers.py --examples 3000 --seed 1   # a quick one
"""

from __future__ import annotations

import argparse
import collections
import math
import random
import signal
import struct
import sys
import tempfile
import time
import traceback
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from rmbcore import maps
from rmbcore.cli.plan import parse_cell, parse_point
from rmbcore.errors import InvalidOptionError, MapFormatError
from rmbcore.maps import movingai

ALLOWED = (MapFormatError, InvalidOptionError)

# How the total is shared out between the targets.
WEIGHTS = {"movingai_map": 0.25, "movingai_scen": 0.25, "ros_yaml": 0.25, "pgm_text": 0.1, "cell_pair": 0.15,
           "png_data": 0.1}


class InputTimeout(Exception):
    """An input ran past the per-input budget."""


class Fuzzer:
    """Runs the targets in one scratch directory and keeps the tallies."""

    def __init__(self, workdir: Path, budget_s: float) -> None:
        self.dir = workdir
        self.budget_s = budget_s
        self.counts: collections.Counter[str] = collections.Counter()
        self.outcomes: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
        self.slowest: dict[str, float] = collections.defaultdict(float)
        from PIL import Image

        Image.fromarray(np.array([[0, 254, 205], [254, 254, 0]], np.uint8), mode="L").save(workdir / "ok.pgm")
        Image.fromarray(np.zeros((2, 2, 2), np.uint8), mode="LA").save(workdir / "alpha.png")
        (workdir / "junk.pgm").write_bytes(b"P5\n3 2\n255\n\x00")  # truncated
        (workdir / "text.png").write_bytes(b"not an image at all")

    def run_one(self, target: str, call: Callable[[], Any]) -> None:
        self.counts[target] += 1
        use_alarm = hasattr(signal, "setitimer")
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, self.budget_s)
        start = time.perf_counter()
        try:
            call()
            outcome = "ok"
        except ALLOWED as exc:
            outcome = type(exc).__name__
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
            elapsed = time.perf_counter() - start
            self.slowest[target] = max(self.slowest[target], elapsed)
        self.outcomes[target][outcome] += 1

    def write(self, name: str, data: bytes | str) -> Path:
        path = self.dir / name
        path.write_bytes(data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data)
        return path


def _alarm(signum: int, frame: Any) -> None:
    raise InputTimeout("input exceeded the per-input time budget")


# ------------------------------------------------------------------ generators
#
# Hypothesis draws a seed and a few raw bytes per input; the grammars below (plain
# random.Random) turn them into a file and splice the bytes in. A composite hypothesis
# strategy drawing every field costs ~40 ms an input here, this ~2-4 ms, which is what
# makes 100,000 inputs a matter of minutes. Hypothesis still runs, reports and shrinks
# (towards small seeds and fewer noise bytes), and a failing input is printed.

_BAD_INTS = ["", "x", "1.5", "0x10", "1e3", "\u0663", "+4", "-0", "99999999999999999999999", "1_000", " 7"]
_EOLS = ["\n", "\r\n", "\r", ""]
_SEPS = [" ", "\t", "  ", " \t"]


def _int_text(rng: random.Random, good: int) -> str:
    r = rng.random()
    if r < 0.88:
        return str(good)
    if r < 0.95:
        return str(rng.choice([-1, 0, 1, 2**31, 2**63, -(2**70), rng.randint(-5, 50)]))
    return rng.choice(_BAD_INTS)


def _pick(rng: random.Random, good: Any, bad: list[Any], p_bad: float = 0.08) -> Any:
    return rng.choice(bad) if rng.random() < p_bad else good


def _splice(rng: random.Random, data: bytes, noise: bytes) -> bytes:
    """Insert, overwrite or delete at random places, using the drawn noise bytes (for a third of the inputs)."""
    if rng.random() < 0.67:
        return data
    for k in range(0, len(noise), 4):
        chunk = noise[k : k + 4]
        at = rng.randint(0, len(data))
        op = chunk[0] % 3
        if op == 0:
            data = data[:at] + chunk[1:] + data[at:]
        elif op == 1:
            data = data[:at] + chunk[1:] + data[at + len(chunk) - 1 :]
        else:
            data = data[:at] + data[at + 1 + chunk[1 % len(chunk)] % 8 :]
    return data


def gen_movingai_map(rng: random.Random, noise: bytes) -> bytes:
    height, width = rng.randint(0, 7), rng.randint(0, 9)
    header = [
        _pick(rng, "type octile", ["type", "type octile extra", "typ octile", "type 8"]),
        f"height{rng.choice(_SEPS)}{_int_text(rng, height)}",
        f"width{rng.choice(_SEPS)}{_int_text(rng, width)}",
    ]
    rng.shuffle(header)
    if rng.random() < 0.05:
        header = header[: rng.randint(0, 3)]
    if rng.random() < 0.9:
        header.append(_pick(rng, "map", ["map ", "MAP", "map x"]))
    alphabet = ".........@@@GSOTW" + ("" if rng.random() < 0.9 else " \té\x00\x7f")
    rows = []
    for _ in range(max(0, height + (0 if rng.random() < 0.85 else rng.choice([-1, 1, 2])))):
        n = width + (0 if rng.random() < 0.95 else rng.choice([-1, 1]))
        rows.append("".join(rng.choice(alphabet) for _ in range(max(n, 0))))
    if rng.random() < 0.1:
        rows += [""] * rng.randint(1, 3)
    eol = rng.choice(_EOLS[:2]) if rng.random() < 0.9 else rng.choice(_EOLS)
    data = (eol.join(header + rows) + rng.choice(_EOLS)).encode("utf-8")
    return _splice(rng, data, noise)


def gen_movingai_scen(rng: random.Random, noise: bytes) -> bytes:
    lines = []
    if rng.random() < 0.7:
        lines.append(_pick(rng, "version 1", ["version 1.0", "version 2", "version", "version 1 1"], 0.15))
    for _ in range(rng.randint(0, 6)):
        fields = [
            _int_text(rng, rng.randint(0, 9)),
            rng.choice(["a.map", "a.map", "b.map", "dir/a.map", "dir\\a.map", ""]),
            _int_text(rng, 5), _int_text(rng, 4),
            *(_int_text(rng, rng.randint(-1, 6)) for _ in range(4)),
            _pick(rng, f"{rng.uniform(0, 20):.8f}", ["1.5", "-0", "-1", "nan", "inf", "1e400", "x", "0x1p3"]),
        ]
        if rng.random() < 0.05:
            fields = fields[: rng.randint(0, 10)]
        lines.append(rng.choice(_SEPS).join(fields))
    data = rng.choice(["\n", "\n", "\r\n"]).join(lines).encode("utf-8")
    return _splice(rng, data, noise)


def _yaml_value(rng: random.Random, depth: int = 0) -> Any:
    r = rng.random()
    if r < 0.15 and depth < 3:
        return [_yaml_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    if r < 0.22 and depth < 3:
        return {rng.choice(["a", "x", "1", ""]): _yaml_value(rng, depth + 1) for _ in range(rng.randint(0, 2))}
    return rng.choice([
        None, True, False, 0, 1, -1, 2, 2**64, 0.0, 0.05, -0.05, 1.5, math.nan, math.inf, -math.inf, 1e-300,
        "", "x", "0.1", "ok.pgm", "junk.pgm", "alpha.png", "text.png", "missing.pgm", "../ok.pgm", "/", ".",
        "ok.pgm\x00", "trinary", "scale", "raw", "RAW", "\u00e9", " ",
    ])


_ROS_GOOD = {
    "image": lambda rng: rng.choice(["ok.pgm", "ok.pgm", "alpha.png", "junk.pgm", "text.png", "missing.pgm"]),
    "resolution": lambda rng: rng.choice([0.05, 1, rng.uniform(1e-3, 10)]),
    "origin": lambda rng: [rng.uniform(-100, 100) for _ in range(3)],
    "negate": lambda rng: rng.choice([0, 1, True, False]),
    "occupied_thresh": lambda rng: rng.choice([0.65, rng.random()]),
    "free_thresh": lambda rng: rng.choice([0.196, rng.random()]),
    "mode": lambda rng: rng.choice(["trinary", "scale", "raw", "Trinary"]),
}
_YAML_PIECES = ["image: ", "resolution: ", "origin: ", "mode: ", "&a ", "*a ", "[", "]", "{", "}", ", ", "\n",
                "  ", "- ", "!!python/object:os.system ", "!!binary ", "? ", "|", ">", "'", '"', "0.1", "ok.pgm",
                "[0, 0, 0]", "%YAML 1.1\n", "---\n", "...\n", "\t", "#", "<<: *a\n", "!!float ", "0o17", "1e3",
                "!!int ", "!!bool ", "!!timestamp ", "!!str ", "!!null ", "!!map ", "!!seq ", "0x", "2001-13-45"]


def gen_ros_yaml(rng: random.Random, noise: bytes) -> bytes:
    kind = rng.random()
    if kind < 0.1:  # YAML-ish noise: anchors, aliases, flow collections, tags
        data = "".join(rng.choice(_YAML_PIECES) for _ in range(rng.randint(0, 30))).encode("utf-8")
        return _splice(rng, data, noise)
    if kind < 0.15:  # the billion-laughs shape: a small file, a huge nested value
        depth = rng.randint(1, 12)
        lines = ["a0: &a0 [0, 0, 0]"]
        lines += [f"a{i}: &a{i} [*a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}]" for i in range(1, depth)]
        key = rng.choice(["origin", "image", "resolution", "mode", "negate", "free_thresh"])
        base = {"image": "ok.pgm", "resolution": 0.1, "origin": "[0, 0, 0]"}
        base[key] = f"*a{depth - 1}"
        return ("\n".join(lines + [f"{k}: {v}" for k, v in base.items()]) + "\n").encode("utf-8")
    doc: dict[Any, Any] = {}
    for key, good in _ROS_GOOD.items():
        r = rng.random()
        if r < 0.03:
            continue  # missing
        doc[key] = _yaml_value(rng) if r < 0.1 else good(rng)
    for _ in range(rng.choice([0, 0, 1, 2])):
        doc[rng.choice(["extra", "image ", "Image", "", "1"])] = _yaml_value(rng)
    data = yaml.safe_dump(doc, allow_unicode=rng.random() < 0.5).encode("utf-8")
    return _splice(rng, data, noise)


def gen_pgm(rng: random.Random, noise: bytes) -> bytes:
    magic = rng.choice(["P2", "P2", "P5", "P5", "P1", "P3", "P6", "P7", "P9", "P"])
    w, h = rng.randint(0, 6), rng.randint(0, 6)
    w_text = _int_text(rng, w)
    h_text = _int_text(rng, h) if rng.random() < 0.95 else str(rng.choice([10**5, 10**6, 2**31]))
    maxval = rng.choice(["255", "255", "65535", "1", "0", "70000", "x", "-1"])
    comment = rng.choice(["", "", "# made by hand\n", "#\n"])
    header = f"{magic}\n{comment}{w_text} {h_text}\n{maxval}\n".encode()
    if magic == "P2":
        count = w * h + rng.choice([0, 0, -1, 1])
        body = " ".join(str(rng.choice([0, 128, 255, rng.randint(-5, 70000)])) for _ in range(max(count, 0))).encode()
    else:
        body = bytes(rng.randrange(256) for _ in range(max(0, w * h * rng.choice([1, 1, 2]) + rng.choice([0, -1, 1]))))
    return _splice(rng, header + body, noise)


_PAIR_PIECES = ["1", "-2", "+3", "0", "12", "1.5", "-.5", "1e3", "1e999", "nan", "inf", ",", ",", " ", "\t", ";",
                "x", "0x1", "\u0663", "\n", "--", "e", "."]


def gen_pair(rng: random.Random, noise: bytes) -> str:
    if rng.random() < 0.5:
        text = f"{rng.choice(_PAIR_PIECES[:9])}{rng.choice([',', ' , ', ',', ';'])}{rng.choice(_PAIR_PIECES[:9])}"
    else:
        text = "".join(rng.choice(_PAIR_PIECES) for _ in range(rng.randint(0, 6)))
    return _splice(rng, text.encode("utf-8"), noise).decode("utf-8", "replace")


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2))


def png_plan(rng: random.Random, noise: bytes) -> tuple[bytes, bool | None]:
    """A PNG and whether its data stream is short of rows (``None`` once noise was spliced in)."""
    colour = rng.choice([0, 2, 3, 4, 6])
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour]
    width, height = rng.randint(1, 12), rng.randint(1, 12)
    interlace = int(rng.random() < 0.3)
    passes = _ADAM7 if interlace else ((0, 0, 1, 1),)
    rows = []
    for x0, y0, dx, dy in passes:
        pw, ph = -(-(width - x0) // dx), -(-(height - y0) // dy)
        if pw > 0 and ph > 0:
            rows += [bytes([rng.randrange(5)]) + bytes(rng.randrange(256) for _ in range(pw * channels))
                     for _ in range(ph)]
    raw = b"".join(rows)
    needed = len(raw)
    cut = rng.random()
    if cut < 0.3:
        raw = raw[: rng.randrange(len(raw))]  # short: a whole or a partial row missing
    elif cut < 0.4:
        raw += bytes(rng.randrange(256) for _ in range(rng.randint(1, 20)))  # extra bytes after the image
    stream = zlib.compress(raw, rng.choice([0, 1, 6, 9]))
    idat = []
    while stream:  # one or several IDAT chunks
        size = rng.randint(1, max(1, len(stream)))
        idat.append(_png_chunk(b"IDAT", stream[:size]))
        stream = stream[size:]
    palette = _png_chunk(b"PLTE", bytes(rng.randrange(256) for _ in range(3 * 256))) if colour == 3 else b""
    header = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, interlace)
    data = b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header) + palette + b"".join(idat) + _png_chunk(b"IEND", b"")
    mutated = _splice(rng, data, noise)
    return mutated, (len(raw) < needed if mutated == data else None)


def gen_png(rng: random.Random, noise: bytes) -> bytes:
    return png_plan(rng, noise)[0]


class TruncatedImageLoaded(AssertionError):
    """A PNG short of rows loaded without an error."""


GENERATORS: dict[str, Callable[[random.Random, bytes], Any]] = {
    "movingai_map": gen_movingai_map,
    "movingai_scen": gen_movingai_scen,
    "ros_yaml": gen_ros_yaml,
    "pgm_text": gen_pgm,
    "cell_pair": gen_pair,
    "png_data": gen_png,
}
_seeds = st.integers(0, 2**32 - 1)
_noise = st.binary(max_size=12)


# ------------------------------------------------------------------ driver


def build_targets(f: Fuzzer) -> dict[str, Callable[[int, bytes], None]]:
    """One hypothesis test body per target: (seed, noise) -> generated input -> reader."""

    def movingai_map(seed: int, noise: bytes) -> None:
        path = f.write("fuzz.map", gen_movingai_map(random.Random(seed), noise))
        f.run_one("movingai_map", lambda: movingai.read_map(path))

    def movingai_scen(seed: int, noise: bytes) -> None:
        rng = random.Random(seed)
        path = f.write("fuzz.map.scen", gen_movingai_scen(rng, noise))
        map_name, shape = rng.choice([(None, None), ("a.map", None), ("a.map", (4, 5)), (None, (1, 1))])
        f.run_one("movingai_scen", lambda: movingai.read_scen(path, map_name=map_name, shape=shape))

    def ros_yaml(seed: int, noise: bytes) -> None:
        path = f.write("fuzz.yaml", gen_ros_yaml(random.Random(seed), noise))
        f.run_one("ros_yaml", lambda: maps.load_map(path))

    def pgm(seed: int, noise: bytes) -> None:
        path = f.write("fuzz.pgm", gen_pgm(random.Random(seed), noise))
        f.run_one("pgm_text", lambda: maps.load_map(path))

    def cell_pair(seed: int, noise: bytes) -> None:
        text = gen_pair(random.Random(seed), noise)
        f.run_one("cell_pair", lambda: (_try(parse_cell, text), parse_point(text, "--goal-world")))

    def png_data(seed: int, noise: bytes) -> None:
        data, short = png_plan(random.Random(seed), noise)
        path = f.write("fuzz.png", data)

        def load() -> None:
            maps.load_map(path)
            if short:
                raise TruncatedImageLoaded(f"a PNG whose data lacks rows loaded: {data!r}")

        f.run_one("png_data", load)

    return {"movingai_map": movingai_map, "movingai_scen": movingai_scen, "ros_yaml": ros_yaml,
            "pgm_text": pgm, "cell_pair": cell_pair, "png_data": png_data}


def _try(function: Callable[[str], Any], text: str) -> None:
    # Both pair parsers must be exercised on every text: the first one's allowed error is swallowed here.
    try:
        function(text)
    except InvalidOptionError:
        pass


def run(examples: int = 100_000, seed: int = 0, budget_s: float = 5.0, deadline_ms: float | None = None,
        verbose: bool = False) -> dict[str, Any]:
    """Run about ``examples`` generated inputs shared over the targets; return the tallies.

    Raises whatever a target raised that is not an allowed error (after hypothesis shrank it).
    """
    previous = signal.signal(signal.SIGALRM, _alarm) if hasattr(signal, "SIGALRM") else None
    started = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory(prefix="rmbcore-fuzz-") as tmp:
            fuzzer = Fuzzer(Path(tmp), budget_s)
            for name, body in build_targets(fuzzer).items():
                n = max(1, int(math.ceil(examples * WEIGHTS[name])))
                test = settings(
                    max_examples=n, deadline=deadline_ms, database=None, derandomize=False,
                    suppress_health_check=list(HealthCheck), phases=[Phase.generate, Phase.shrink],
                    verbosity=__import__("hypothesis").Verbosity.normal,
                )(given(_seeds, _noise)(body))
                test = hypothesis_seed(seed)(test)
                t0 = time.perf_counter()
                test()
                if verbose:
                    print(f"  {name:<14} {fuzzer.counts[name]:>7} inputs  {time.perf_counter() - t0:7.1f} s  "
                          f"slowest {fuzzer.slowest[name] * 1e3:7.1f} ms  {dict(fuzzer.outcomes[name])}")
    finally:
        if previous is not None:
            signal.signal(signal.SIGALRM, previous)
    return {
        "inputs": sum(fuzzer.counts.values()),
        "per_target": dict(fuzzer.counts),
        "outcomes": {k: dict(v) for k, v in fuzzer.outcomes.items()},
        "slowest_s": dict(fuzzer.slowest),
        "wall_s": time.perf_counter() - started,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=100_000, help="generated inputs in total (default 100000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=float, default=5.0, help="seconds one input may take (default 5)")
    args = parser.parse_args(argv)
    print(f"fuzzing the text parsers: {args.examples} inputs, seed {args.seed}, budget {args.budget:g} s/input")
    try:
        summary = run(args.examples, args.seed, args.budget, verbose=True)
    except Exception as exc:  # noqa: BLE001 - the point is to report any escape
        traceback.print_exc()  # with hypothesis's note naming the (shrunk) seed and noise
        print(f"FAILED: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(f"total {summary['inputs']} inputs in {summary['wall_s']:.1f} s; "
          f"slowest input {max(summary['slowest_s'].values()) * 1e3:.1f} ms; no undocumented error, no hang")
    return 0


if __name__ == "__main__":
    sys.exit(main())

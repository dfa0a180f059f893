"""Peak memory and time of loading a large image map.

Writes one ``SIDE x SIDE`` PNG (blocky random obstacles; grey ``L`` or colour
``RGB``), then loads it in a fresh Python process per method and reports the
process's peak RSS (``ru_maxrss``) above what the imports alone took, in MB
and in bytes per pixel, and the load time:

* ``float64 baseline``: the conversion rmbcore used before (Pillow
  ``convert("RGB")``, a float64 copy, the channel mean), thresholded at 128;
  the baseline every ratio is taken against.
* ``load_map``: :func:`rmbcore.load_map` (integer grey levels, no float copy;
  it also checks that the PNG's data stream holds every row).
* ``datasets.load_image``: the paper's dataset loader, same rule.

Each method runs in its own process, so one's peak does not hide another's.

    python bench/image_memory.py --side 12000 --modes L,RGB
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

_MEASURE = r"""
import json, re, resource, sys, time
import numpy as np
import rmbcore, rmbcore.maps, rmbcore.paper.datasets
from PIL import Image
def high_water_kb():
    try:
        with open("/proc/self/status") as f:
            return int(re.search(r"VmHWM:\s+(\d+)", f.read()).group(1))
    except (OSError, AttributeError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
try:  # Linux: reset the high-water mark to the current RSS, so the imports' transient peak does not count
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
except OSError:
    pass
with open("/proc/self/statm") as f:
    before = int(f.read().split()[1]) * resource.getpagesize() // 1024
method, path = sys.argv[1], sys.argv[2]
began = time.perf_counter()
if method == "float64 baseline":
    with Image.open(path) as image:
        grey = np.asarray(image.convert("RGB"), dtype=np.float64).mean(axis=2)
    occupancy = grey < 128
elif method == "load_map":
    occupancy = rmbcore.load_map(path).occupancy
else:
    occupancy = rmbcore.paper.datasets.load_image(path)
elapsed = time.perf_counter() - began
peak = high_water_kb()
print(json.dumps({"before_kb": before, "peak_kb": peak, "time_s": elapsed,
                  "blocked": int(occupancy.sum()), "shape": list(occupancy.shape)}))
"""

METHODS = ("float64 baseline", "load_map", "datasets.load_image")


def write_image(path: Path, side: int, mode: str, seed: int = 0) -> int:
    """A blocky random map (16-pixel blocks, 30 % blocked); returns the blocked pixel count."""
    from PIL import Image

    rng = np.random.default_rng(seed)
    blocks = rng.random((side // 16 + 1, side // 16 + 1)) < 0.3
    blocked = np.repeat(np.repeat(blocks, 16, axis=0), 16, axis=1)[:side, :side]
    grey = np.where(blocked, 0, 255).astype(np.uint8)
    if mode == "RGB":
        pixels = np.zeros((side, side, 3), np.uint8)
        pixels[..., 0] = grey  # red and blue free pixels: grey mean 170
        pixels[..., 2] = grey
        image = Image.fromarray(pixels, mode="RGB")
    else:
        image = Image.fromarray(grey, mode="L")
    image.save(path, compress_level=1)
    return int(blocked.sum())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--side", type=int, default=12000, help="image side in pixels (default 12000)")
    parser.add_argument("--modes", default="L", help="comma-separated image modes: L, RGB (default L)")
    parser.add_argument("--methods", default=",".join(METHODS), help="comma-separated subset of the methods")
    args = parser.parse_args()
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    pixels = args.side * args.side
    print("| image | method | peak RSS above imports | bytes per pixel | vs float64 baseline | load time |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for mode in [m.strip() for m in args.modes.split(",") if m.strip()]:
            path = Path(tmp) / f"map_{mode}.png"
            began = time.perf_counter()
            blocked = write_image(path, args.side, mode)
            print(f"<!-- wrote {path.name}: {path.stat().st_size / 2**20:.1f} MiB "
                  f"in {time.perf_counter() - began:.1f} s -->", file=sys.stderr)
            baseline = None
            for method in methods:
                run = subprocess.run([sys.executable, "-c", _MEASURE, method, str(path)],
                                     capture_output=True, text=True)
                if run.returncode != 0:
                    print(f"| {args.side}² {mode} | {method} | failed: {run.stderr.strip().splitlines()[-1]} "
                          "| | | |")
                    continue
                got = json.loads(run.stdout)
                if got["blocked"] != blocked or got["shape"] != [args.side] * 2:
                    print(f"| {args.side}² {mode} | {method} | wrong map: {got['blocked']:,} pixels blocked, "
                          f"expected {blocked:,} | | | |")
                    continue
                delta = (got["peak_kb"] - got["before_kb"]) * 1024
                if method == "float64 baseline":
                    baseline = delta
                ratio = f"{delta / baseline:.3f}" if baseline else "-"
                print(f"| {args.side}² {mode} | {method} | {delta / 2**20:,.0f} MiB | {delta / pixels:.1f} "
                      f"| {ratio} | {got['time_s']:.2f} s |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

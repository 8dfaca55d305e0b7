"""Run every bundled example and print a SHA-256 digest of each output file.

For restructurings that must not change results: run it before and after, and compare the
two listings (``diff``).  Fields that vary from run to run whatever the code (wall and
compute times, the date a report was written, the input file's absolute path) are removed
before hashing; everything else -- every number of every CSV, JSON, netCDF and HTML file --
is compared byte for byte.  Figures (PNG, SVG) are left out: their bytes depend on the
installed fonts and versions and SVG carries random ids, not our numbers.  What each command
printed is kept as ``<name>/stdout.txt`` (times and the output root taken out) and digested too.

Usage::

    python scripts/example_digests.py OUT_DIR [--quick] > digests.txt

``--quick`` skips the two slow items (the reference study and the bundled fleet).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

#: JSON keys whose values are times or dates of the run, not results.
VOLATILE_KEYS = {"compute_seconds", "wall_seconds", "us_per_step", "seconds", "generated", "timing", "elapsed_s",
                 "written", "case_file", "study_file", "cpu_seconds"}

JOBS = [
    ("reference-viaduct", ["sweep", "{case}", "--out", "{out}"]),
    ("reference-viaduct-track", ["sweep", "{case}", "--out", "{out}"]),
    ("reference-viaduct-interaction", ["sweep", "{case}", "--out", "{out}", "--speeds-kmh", "250:270:10"]),
    ("reference-viaduct-check", ["check", "{case}", "--out", "{out}"]),
    ("stiff-15m-check", ["check", "{case}", "--out", "{out}"]),
    ("hslm-15m-study", ["study", "{case}", "--out", "{out}", "--workers", "1"]),
    ("ave-vehicle-models-study", ["study", "{case}", "--out", "{out}", "--workers", "1"]),
    ("reference-study", ["study", "{case}", "--out", "{out}", "--workers", "1"]),
    ("inventory", ["fleet", "{case}", "--out", "{out}", "--workers", "2"]),
]
SLOW = {"reference-study", "inventory", "ave-vehicle-models-study"}


def _scrub(obj):
    if isinstance(obj, dict):
        return {k: ("<volatile>" if k in VOLATILE_KEYS else _scrub(v)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_scrub(v) for v in obj]
    return obj


def digest(path: Path, root: Path) -> str:
    data = path.read_bytes()
    if path.suffix == ".json":
        data = json.dumps(_scrub(json.loads(data)), sort_keys=True).replace(str(root), "<root>").encode()
    elif path.suffix == ".nc":
        import xarray as xr

        with xr.open_dataset(path) as ds:
            ds = ds.load()
        h = hashlib.sha256()
        for name in sorted(ds.variables):
            h.update(name.encode())
            h.update(ds[name].values.tobytes() if ds[name].dtype != object else repr(ds[name].values.tolist()).encode())
        h.update(json.dumps(_scrub({k: str(v) for k, v in ds.attrs.items()}), sort_keys=True).encode())
        return h.hexdigest()
    elif path.suffix in (".html", ".toml", ".csv", ".txt"):
        text = data.decode("utf-8").replace(str(root), "<root>")
        text = re.sub(r"\d{4}-\d\d-\d\d \d\d:\d\d(:\d\d)? UTC", "<date>", text)
        if path.suffix == ".html":
            text = re.sub(r"\d+(\.\d+)? s\b", "<secs>", text)
            # a study report's seconds per case
            text = re.sub(r'<td>done</td><td class="num" data-value="[^"]*">[^<]*</td>', "<td>done</td><secs>", text)
            text = re.sub(r"data:image/[a-z+]+;base64,[A-Za-z0-9+/=]+", "<figure>", text)
        data = text.encode()
    return hashlib.sha256(data).hexdigest()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    root = Path(args.out)
    root.mkdir(parents=True, exist_ok=True)
    for name, cmd in JOBS:
        if args.quick and name in SLOW:
            continue
        subprocess.run(["railbridge", "example", name, "--out", str(root / "cases"), "--force"], check=True,
                       stdout=subprocess.DEVNULL)
        case = root / "cases" / (name + (".csv" if name == "inventory" else ".toml"))
        out = root / name
        shutil.rmtree(out, ignore_errors=True)  # never a resumed run
        argv = ["railbridge", *[c.format(case=case, out=out) for c in cmd]]
        r = subprocess.run(argv, capture_output=True, text=True)
        print(f"# {name}: exit {r.returncode}")
        if cmd[0] == "study" and r.returncode == 0:
            subprocess.run(["railbridge", "report", str(out)], check=True, stdout=subprocess.DEVNULL)
        # what the terminal showed, times taken out
        out.mkdir(parents=True, exist_ok=True)
        (out / "stdout.txt").write_text(re.sub(r"\d+(\.\d+)? ?s\b", "<secs>", r.stdout), encoding="utf-8")
        for f in sorted(out.rglob("*")):
            if f.is_file() and f.suffix not in (".png", ".svg"):
                print(f"{f.relative_to(root)} {digest(f, root)}")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())

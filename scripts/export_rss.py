"""Peak memory of a batch export: a two-pass EXR of a 1×1-sample bake at 2048², 4096² and 8192²,
written through the batch command (`batch.execute`, as `blender --command matcap_creator bake`
runs it), each size in a fresh process so one size's memory never shows in another's.

    .venv/bin/python scripts/export_rss.py [--sizes 2048 4096] [--whole]

prints a table; `measure()` returns its rows for a report script. For each size: the process's
resident memory just before the export (`baseline_mb`: Python, bpy and the add-on loaded), its
peak during the export (`peak_mb`, Linux's VmHWM, reset to the baseline first) and the
difference (`growth_mb`). `--whole` measures `bake()` then `BakeResult.save()` instead, which
holds the whole float passes: the path the batch command took before it streamed.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

SCRIPTS = pathlib.Path(__file__).resolve().parent
SIZES = (2048, 4096, 8192)
MiB = 1024 * 1024


def _status_kib(field: str) -> int:
    """A memory figure of this process from /proc/self/status (`VmRSS`, `VmHWM`), in KiB."""
    for line in pathlib.Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"/proc/self/status has no {field}")


def _reset_peak() -> None:
    """Make VmHWM the current RSS (Linux 4.0+), so the peak is the export's alone, not the
    imports' before it."""
    pathlib.Path("/proc/self/clear_refs").write_text("5")


def _export_in_this_process(size: int, whole: bool) -> dict:
    """Export one matcap and return the memory figures (run in the child process)."""
    import bpy  # noqa: F401  (first: it puts Blender's own modules on the path)
    import matcap_native

    sys.path.insert(0, str(SCRIPTS))
    import blender_dev

    addon = blender_dev.enable_from_source()
    with tempfile.TemporaryDirectory(prefix="mcc-rss-") as folder:
        recipe = os.path.join(folder, "matcap.json")
        with open(recipe, "w", encoding="utf-8") as out:
            json.dump({"size": size, "samples": 1}, out)
        target = os.path.join(folder, "out")
        baseline = _status_kib("VmRSS")
        _reset_peak()
        start = time.perf_counter()
        if whole:
            os.mkdir(target)
            matcap_native.bake(json.loads(matcap_native.read_recipe(recipe))).save(
                os.path.join(target, "matcap.exr"), "exr2")
            status = 0
        else:
            status = addon.cli.batch.execute(["bake", recipe, "--out", target, "--format", "exr2"])
        seconds = time.perf_counter() - start
        peak = _status_kib("VmHWM")
        file_mb = os.path.getsize(os.path.join(target, "matcap.exr")) / MiB
    if status != 0:
        raise RuntimeError(f"the {size}² export failed (exit code {status})")
    return {
        "size": size,
        "path": "bake+save" if whole else "batch",
        "baseline_mb": baseline / 1024,
        "peak_mb": peak / 1024,
        "growth_mb": (peak - baseline) / 1024,
        "seconds": seconds,
        "file_mb": file_mb,
    }


def measure(sizes=SIZES, whole: bool = False) -> list[dict]:
    """One row per size, each measured in a fresh process of this Python."""
    rows = []
    for size in sizes:
        env = dict(os.environ, BLENDER_USER_RESOURCES=tempfile.mkdtemp(prefix="mcc-rss-user-"))
        argv = [sys.executable, __file__, "--child", str(size)] + (["--whole"] if whole else [])
        done = subprocess.run(argv, capture_output=True, text=True, env=env)
        if done.returncode != 0:
            raise RuntimeError(f"the {size}² measurement failed:\n{done.stderr}")
        rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'size':>6}  {'path':<9}  {'baseline MB':>11}  {'peak MB':>8}  {'growth MB':>9}  {'seconds':>7}  {'file MB':>7}"]
    for r in rows:
        lines.append(f"{r['size']:>5}²  {r['path']:<9}  {r['baseline_mb']:>11.0f}  {r['peak_mb']:>8.0f}  "
                     f"{r['growth_mb']:>9.0f}  {r['seconds']:>7.2f}  {r['file_mb']:>7.1f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--whole", action="store_true", help="bake() then save(): the whole passes in memory")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(_export_in_this_process(args.child, args.whole)))
        return
    print(table(measure(args.sizes, args.whole)))


if __name__ == "__main__":
    main()

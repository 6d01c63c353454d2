"""The GPU path against the CPU's, in one run on this machine: whole bakes at
256² to 4096², 1×1 and 4×4 (adaptive up to 1024²), and the mesh preview of a 250k-triangle
sphere at 1024², uploads and read-back included (native/core/examples/gpu_speed.rs). On a
machine without a GPU the adapter is a software one (lavapipe): the table then says how the
path behaves, not how fast a GPU is; scripts/gpu_check.sh runs the same on a real one.

    .venv/bin/python scripts/gpu_speed.py

`measure()` returns the tables as markdown, for scripts/report.py."""

import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]


def measure() -> str:
    command = ["cargo", "run", "--release", "--quiet", "-p", "matcap_core", "--features", "gpu,reference",
               "--example", "gpu_speed"]
    tables = subprocess.run(command, cwd=ROOT, check=True, text=True, stdout=subprocess.PIPE).stdout.strip()
    return ("Median wall time of whole jobs (`native/core/examples/gpu_speed.rs`), the GPU's uploads and "
            "read-back included, on the bench's three lights with the 1024×512 checker.\n\n" + tables)


if __name__ == "__main__":
    print(measure())

"""How cost grows, and what the largest jobs take (docs/reliability.md, "Scale"): each case runs
in a fresh Python process, which reports its wall time and its peak RSS.
CPU only (this box has no GPU), one run a case: read the times as ±10 %.

    .venv/bin/python scripts/scale.py            # prints the Markdown tables
"""

import json
import subprocess
import sys
import tempfile

CASE = r"""
import json, resource, sys, time, numpy as np, matcap_native as m
kind, arg = json.load(sys.stdin)
def sphere(rings):
    lat = np.linspace(0, np.pi, rings + 1)
    lon = np.linspace(0, 2 * np.pi, 2 * rings, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    p = np.stack([np.sin(la) * np.cos(lo), np.sin(la) * np.sin(lo), np.cos(la)], -1).reshape(-1, 3).astype(np.float32)
    i = np.arange(rings)[:, None] * 2 * rings + np.arange(2 * rings)[None, :]
    j = np.arange(rings)[:, None] * 2 * rings + (np.arange(2 * rings)[None, :] + 1) % (2 * rings)
    tris = np.concatenate([np.stack([i, i + 2 * rings, j], -1), np.stack([j, i + 2 * rings, j + 2 * rings], -1)], 0)
    return m.Mesh(p, p, tris.reshape(-1, 3).astype(np.uint32))
if kind == "preview":
    mesh = sphere(arg["rings"])
    view, projection = m.frame(mesh, (arg["side"], arg["side"]))
    matcap = m.bake({"size": 512})
    run = lambda: m.render_preview(mesh, matcap, view, projection, size=(arg["side"], arg["side"]),
                                   samples=arg.get("samples", 1), backend="cpu")
elif kind == "bake":
    run = lambda: m.bake(arg, backend="cpu")
elif kind == "export":
    path = arg.pop("path")
    run = lambda: m.bake_to_file(arg, path, "exr2", overwrite=True, backend="cpu")
elif kind == "paint":
    count, shape = arg.pop("count"), arg.pop("shape")
    run = lambda: m.paint({**arg, "shapes": [shape] * count})
start = time.perf_counter()
run()
print(json.dumps([time.perf_counter() - start, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024]))
"""


def measure(kind: str, arg: dict) -> tuple[float, float]:
    """(seconds, peak RSS in MB) of one case in a fresh process."""
    out = subprocess.run([sys.executable, "-c", CASE], input=json.dumps([kind, arg]), capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{kind} {arg}: {out.stderr}")
    return tuple(json.loads(out.stdout.strip().splitlines()[-1]))


def table(title: str, header: str, rows) -> None:
    print(f"\n{title}\n\n| {header} | seconds | peak RSS (MB) |\n|---|---|---|")
    for label, kind, arg in rows:
        seconds, rss = measure(kind, arg)
        print(f"| {label} | {seconds:.3f} | {rss:.0f} |", flush=True)


def main() -> None:
    light = {"type": "directional", "direction": [-0.5, 0.6, 0.6]}
    table("Bake size (adaptive sampling, the default; whole bake in memory)", "size", [
        (f"{s}²", "bake", {"size": s}) for s in (8192, 4096, 2048, 1024, 512)])
    with tempfile.TemporaryDirectory() as folder:
        table("Export straight to a two-pass EXR (a band of rows at a time)", "size", [
            (f"{s}²", "export", {"size": s, "path": f"{folder}/m.exr"}) for s in (8192, 4096)])
        table("The worst case (8192² at 16×16: over a minute each)", "case", [
            ("export", "export", {"size": 8192, "samples": 16, "path": f"{folder}/m.exr"}),
            ("bake held whole", "bake", {"size": 8192, "samples": 16})])
    table("Samples (1024², fixed k×k)", "k", [
        (f"{k}×{k}", "bake", {"size": 1024, "samples": k}) for k in (16, 8, 4, 2, 1)])
    table("Lights (1024², adaptive)", "lights", [
        (f"{n}", "bake", {"size": 1024, "lights": [light] * n}) for n in (16, 4, 1)])
    circle = {"type": "circle", "center": [512, 256], "radius": 60, "color": [1, 0.5, 0.2], "softness": 0.5}
    table("Shapes (soft circles of radius 60 on the default 1024×512 canvas)", "shapes", [
        (f"{n:,}", "paint", {"count": n, "shape": circle}) for n in (100_000, 10_000, 1_000, 100)])
    table("Largest canvas (8192², 100 circles of radius 3000: 3.6·10⁹ pixels covered)", "canvas", [
        ("8192²", "paint", {"width": 8192, "height": 8192, "count": 100,
                            "shape": {**circle, "center": [4096, 4096], "radius": 3000}})])
    table("Triangles (a UV sphere, 1024² preview, 1 sample)", "triangles", [
        (f"{4 * r * r:,}", "preview", {"rings": r, "side": 1024}) for r in (1024, 512, 128, 32)])
    table("Preview size (a 131,072-triangle sphere)", "size", [
        ("16384², 1 sample", "preview", {"rings": 181, "side": 16384}),
        ("4096², 8×8 samples", "preview", {"rings": 181, "side": 4096, "samples": 8}),
        ("4096², 1 sample", "preview", {"rings": 181, "side": 4096}),
        ("1024², 1 sample", "preview", {"rings": 181, "side": 1024})])


if __name__ == "__main__":
    main()

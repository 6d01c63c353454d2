"""`make report`: speed against error, measured in one run on this machine, written
to docs/speed.md with its plot docs/images/speed_vs_error.png and the README's speed line.

It measures, in this order (the phases never overlap, so none slows another):
- the bake at 1×1 … 8×8 and adaptive, and the seed's per-vertex Gouraud sphere (the seed: the
  WebGL tool this project grew from), each against
  the f64 32×32 reference (native/core/examples/speed_report);
- the live preview's bake, the painter and the environment (their criterion benches), and the preview's bake
  through the Python API;
- what a Blender user does instead: a lit sphere rendered with Cycles and Workbench;
- any section another part of the project measures, through a hook (`HOOKS`).

    .venv/bin/python scripts/report.py            # measure everything (10–20 minutes on 2 cores)
    .venv/bin/python scripts/report.py --redraw   # rewrite the docs from the last run's figures

Run under the venv's Python (bpy, matcap_native and matplotlib); `make report` sets it up.
"""

import argparse
import contextlib
import datetime
import importlib.util
import json
import os
import pathlib
import platform
import re
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
sys.path.insert(0, str(ROOT / "tests"))

import bench_table  # noqa: E402 (found through the sys.path entry above: scripts/ is not a package)

SIZES = [256, 512, 1024]
WORK = ROOT / "target" / "report"
FIGURES = WORK / "figures.json"
SPEED_MD = ROOT / "docs" / "speed.md"
PLOT = ROOT / "docs" / "images" / "speed_vs_error.png"
README = ROOT / "README.md"
# What the README's speed line is written between; the rest of the README is left alone.
README_MARKERS = ("<!-- speed -->", "<!-- /speed -->")
# The code whose speed is measured: a report from a working tree that changed it says so.
MEASURED_PATHS = ["native", "shaders", "addon", "scripts", "Cargo.toml", "Cargo.lock", "Makefile"]
# The headline: the default bake (adaptive) of the three-light recipe at this size, against a
# Cycles render with this many samples.
HEADLINE_SIZE, HEADLINE_CYCLES_SAMPLES = 512, 16
CYCLES_SAMPLES = [4, 16, 64]
BLENDER_MATCAP_SCALE = 0.496  # docs/conventions.md#matcap-pixel-and-normal: the sphere's diameter is 0.992 of the image
# A Blender timing is the median of this many renders, fewer where they take long.
BLENDER_RUNS, BLENDER_SECONDS = 3, 20.0
# Sections measured by other parts of the project: scripts/<module>.py with a `measure()`
# returning markdown, a list of rows (dicts, one column per key) or a dict (figure → value).
HOOKS = [("api_speed", "The cases through the Python API"), ("live_rate", "The live viewport"),
         ("export_rss", "Streamed exports: memory"), ("preview_speed", "Previews on meshes"),
         ("gpu_speed", "The GPU path against the CPU's")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--redraw", action="store_true", help="rewrite the docs from the last run's figures")
    args = parser.parse_args()
    if args.redraw:
        figures = json.loads(FIGURES.read_text())
    else:
        started = time.monotonic()
        figures = measure()
        figures["machine"]["report_seconds"] = time.monotonic() - started
        WORK.mkdir(parents=True, exist_ok=True)
        FIGURES.write_text(json.dumps(figures, indent=1))
    SPEED_MD.write_text(speed_md(figures))
    draw(figures, PLOT)
    write_readme_line(figures)
    print(f"wrote {SPEED_MD.relative_to(ROOT)}, {PLOT.relative_to(ROOT)} and the README's speed line")


def measure() -> dict:
    figures = {"machine": machine()}
    figures["native"] = native()
    figures["criterion"] = criterion()
    figures["python_preview"] = python_preview()
    figures["blender"] = blender()
    figures["hooks"] = {module: hook(module) for module, _ in HOOKS}
    figures["machine"]["load_end"] = os.getloadavg()[0]
    return figures


def log(message: str) -> None:
    print(f"[report] {message}", flush=True)


def run(command: list[str], **kwargs) -> str:
    return subprocess.run(command, cwd=ROOT, check=True, text=True, stdout=subprocess.PIPE, **kwargs).stdout.strip()


def cpuinfo_field(cpuinfo: str, name: str) -> str | None:
    """The first value of /proc/cpuinfo's field `name` (a regular expression), if it has one."""
    found = re.search(rf"^(?:{name})\s*:\s*(.+)$", cpuinfo, re.M)
    return found.group(1) if found else None


def vector_code(cpuinfo: str) -> str:
    """The widest of the bake's vector targets (its `multiversion` lists, e.g.
    native/core/src/bake/vectorised.rs) that this processor runs: two machines sold under one model
    name may run different code, at different speeds."""
    flags = set((cpuinfo_field(cpuinfo, "flags|Features") or "").split())
    if {"avx512f", "avx512vl", "avx2", "fma"} <= flags:
        return "AVX-512"
    if {"avx2", "fma"} <= flags:
        return "AVX2+FMA"
    if "asimd" in flags or platform.machine() in ("arm64", "aarch64"):
        return "NEON"
    return "scalar"


def machine() -> dict:
    cpuinfo = pathlib.Path("/proc/cpuinfo").read_text() if pathlib.Path("/proc/cpuinfo").exists() else ""
    field = lambda name: cpuinfo_field(cpuinfo, name)  # noqa: E731
    family = f"family {field('cpu family')}, model {field('model')}" if field("cpu family") else None
    changed = run(["git", "status", "--porcelain", "--", *MEASURED_PATHS])
    return {
        "cpu": field("model name") or platform.processor() or platform.machine(),
        # Which processor and which of the bake's code paths, as the model name may not say.
        "cpu_detail": "; ".join(filter(None, [family, f"the bake's {vector_code(cpuinfo)} code"])),
        "cores": os.cpu_count(),
        "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": run(["git", "rev-parse", "--short", "HEAD"]) + (" with uncommitted changes" if changed else ""),
        "rustc": run(["rustc", "--version"]),
        "load_start": os.getloadavg()[0],
    }


def native() -> dict:
    out = WORK / "native.json"
    WORK.mkdir(parents=True, exist_ok=True)
    log("the bake and the Gouraud sphere against the f64 reference (a few minutes)")
    subprocess.run(
        ["cargo", "run", "--release", "--quiet", "-p", "matcap_core", "--features", "reference",
         "--example", "speed_report", "--", "--json", str(out), "--sizes", ",".join(map(str, SIZES))],
        cwd=ROOT, check=True,
    )
    return json.loads(out.read_text())


def criterion() -> list[tuple[str, float, float, float]]:
    """The live preview's bake, the painter and the environment, as their criterion benches
    time them."""
    log("criterion: the live preview's bake, the painter and the environment")
    since = time.time()
    subprocess.run(
        ["cargo", "bench", "--quiet", "-p", "matcap_core", "--features", "reference", "--bench", "bake",
         "--bench", "paint", "--bench", "environment", "--", "preview_256x2|^paint/|^environment"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL, env={**os.environ, "MATCAP_BENCH_TIMES_ONLY": "1"},
    )
    return bench_table.medians(ROOT / "target" / "criterion", since=since)


def median_ms(call, min_runs: int = 5, min_seconds: float = 0.5) -> float:
    """The median wall time of `call` after a warm-up, over at least `min_runs` runs and
    `min_seconds`: the rule of the native example's timings."""
    call()
    times = []
    start = time.perf_counter()
    while len(times) < min_runs or time.perf_counter() - start < min_seconds:
        t = time.perf_counter()
        call()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


def python_preview() -> dict:
    """The add-on's preview bake (256², fixed 2×2) through matcap_native with a 1024×512
    texture: passed as an array each call, and decoded once into a Texture (what the preview
    keeps while the Image is unchanged)."""
    import matcap_native
    import numpy as np

    log("the preview's bake through the Python API")
    pixels = np.random.default_rng(0).random((512, 1024, 3), dtype=np.float32)
    recipe = {"size": 256, "samples": 2}
    decoded = matcap_native.Texture(pixels)
    return {
        "array_ms": median_ms(lambda: matcap_native.bake(recipe, texture=pixels)),
        "texture_ms": median_ms(lambda: matcap_native.bake(recipe, texture=decoded)),
    }


@contextlib.contextmanager
def quiet_stdout():
    """Blender's renders print progress lines from C: silence file descriptor 1 meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def blender() -> dict:
    """Median seconds of `bpy.ops.render.render` for a lit sphere at each size, with Cycles
    (CPU) at each sample count and with Workbench."""
    import bpy
    import gpu

    log("Blender: Cycles and Workbench renders of a lit sphere (a few minutes)")
    scene = lit_sphere_scene()
    engines = [("CYCLES", samples) for samples in CYCLES_SAMPLES] + [("BLENDER_WORKBENCH", None)]
    # The first render of each engine sets it up (kernels, shaders): excluded.
    for engine, samples in [("CYCLES", 1), ("BLENDER_WORKBENCH", None)]:
        configure(scene, engine, samples, 64)
        with quiet_stdout():
            bpy.ops.render.render(write_still=False)
    renders = []
    for size in SIZES:
        for engine, samples in engines:
            configure(scene, engine, samples, size)
            seconds = []
            while len(seconds) < BLENDER_RUNS and sum(seconds) < BLENDER_SECONDS:
                start = time.perf_counter()
                with quiet_stdout():
                    bpy.ops.render.render(write_still=False)
                seconds.append(time.perf_counter() - start)
            label = f"Cycles {samples}" if samples else "Workbench"
            renders.append({"size": size, "renderer": label, "seconds": statistics.median(seconds), "runs": len(seconds)})
            log(f"{size}² {label}: {statistics.median(seconds):.2f} s ({len(seconds)} runs)")
    return {
        "version": bpy.app.version_string,
        "workbench_aa": scene.display.render_aa,
        "threads": scene.render.threads,
        "gpu": f"{gpu.platform.renderer_get()} ({gpu.platform.backend_type_get()})",
        "renders": renders,
    }


def lit_sphere_scene():
    """A smooth UV sphere framed as a matcap frames it, lit roughly as the report's recipe
    (reference::recipes::three_lights): two suns, a point light, a dim world, a glossy grey."""
    import bpy
    import mathutils
    from workbench import add_sphere

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    add_sphere(scene)
    scene.camera.data.ortho_scale = 1.0 / BLENDER_MATCAP_SCALE
    # Phong's kd·I·(N·L) is a Lambertian surface under irradiance π·I.
    for name, direction, colour, intensity in [
        ("key", (-0.6, 0.6, 0.5), (1.0, 0.9, 0.8), 1.0),
        ("fill", (0.8, 0.1, 0.3), (0.3, 0.5, 1.0), 0.7),
    ]:
        light = bpy.data.lights.new(name, "SUN")
        light.color, light.energy = colour, 3.14159 * intensity
        sun = bpy.data.objects.new(name, light)
        sun.rotation_euler = mathutils.Vector(direction).to_track_quat("Z", "Y").to_euler()
        scene.collection.objects.link(sun)
    light = bpy.data.lights.new("warm", "POINT")
    light.color, light.energy = (1.0, 0.4, 0.2), 80.0
    point = bpy.data.objects.new("warm", light)
    point.location = (0.2, -1.5, 1.5)
    scene.collection.objects.link(point)
    scene.world = bpy.data.worlds.new("ambient")
    scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    material = bpy.data.materials.new("grey")
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (0.8, 0.78, 0.75, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.3  # about Phong's shininess 200
    scene.objects["sphere"].data.materials.append(material)
    return scene


def configure(scene, engine: str, samples: int | None, size: int) -> None:
    scene.render.engine = engine
    assert scene.render.engine == engine, f"Blender has no {engine} here"
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    if engine == "CYCLES":
        cycles = scene.cycles
        cycles.device = "CPU"
        cycles.samples = samples
        # Exactly `samples` per pixel and no denoiser: the time is the sampling's.
        cycles.use_adaptive_sampling = False
        cycles.use_denoising = False


def hook(module: str):
    """What scripts/<module>.py's `measure()` returns, or None where that file is not there."""
    path = ROOT / "scripts" / f"{module}.py"
    if not path.exists():
        return None
    log(f"{path.name}: measure()")
    spec = importlib.util.spec_from_file_location(module, path)
    loaded = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loaded)
    return loaded.measure()


# ---------------------------------------------------------------------------------------------
# docs/speed.md


def speed_md(figures: dict) -> str:
    sections = [header, how_measured, *[size_section(size) for size in sizes(figures)], blender_section,
                preview_section, painter_section, environment_section, *[hook_section(module, title) for module, title in HOOKS]]
    return "\n\n".join(text for section in sections if (text := section(figures))) + "\n"


def sizes(figures: dict) -> list[int]:
    return sorted({row["size"] for row in figures["native"]["bake"]})


def headline(figures: dict) -> dict:
    """Cycles-16's time over the default bake's, at 512², for the three-light recipe with and
    without the checker."""
    cycles = next(
        r["seconds"] * 1e3
        for r in figures["blender"]["renders"]
        if (r["size"], r["renderer"]) == (HEADLINE_SIZE, f"Cycles {HEADLINE_CYCLES_SAMPLES}")
    )
    bake = {
        row["textured"]: row["median_ms"]
        for row in figures["native"]["bake"]
        if (row["size"], row["samples"]) == (HEADLINE_SIZE, "adaptive")
    }
    return {"cycles_ms": cycles, "textured_ms": bake[True], "untextured_ms": bake[False],
            "textured": cycles / bake[True], "untextured": cycles / bake[False]}


def header(figures: dict) -> str:
    m, h = figures["machine"], headline(figures)
    b = figures["blender"]
    minutes = f", in {m['report_seconds'] / 60:.0f} minutes" if "report_seconds" in m else ""
    detail = f" ({m['cpu_detail']})" if "cpu_detail" in m else ""
    return f"""# Speed against error

<!-- Generated by `make report` (scripts/report.py): edit the script, not this file. -->

Generated by `make report` (scripts/report.py) on {m['date']}, commit {m['commit']}: every figure
below comes from this one run{minutes}, on {m['cpu']}{detail}, {m['cores']} cores ({m['usable_cores']} usable;
the bake ran on {figures['native']['threads']} rayon threads, Blender {b['version']} on {b['threads']}), {m['rustc']}.
Errors are deterministic; timings are not: the 1-minute load average was {m['load_start']:.1f} at the
start and {m['load_end']:.1f} at the end, and where it is above the core count other work shared the
cores and the times are longer than on an idle machine (on an idle one they move by ±10–20 %).

**The default bake (adaptive) of a {HEADLINE_SIZE}² three-light matcap takes {h['untextured_ms']:.1f} ms,
{h['textured_ms']:.1f} ms with the checker texture: {h['untextured']:.0f}× and {h['textured']:.0f}× faster than a
Cycles {HEADLINE_CYCLES_SAMPLES}-sample render of a lit sphere at the same size ({h['cycles_ms'] / 1e3:.2f} s).**

![time against error](images/speed_vs_error.png)

*Time (log) against RMSE and p99 in 8-bit sRGB steps against the f64 reference, per size. Blender's
renders are time lines: their images are not the same picture, so they have no error here.*"""


def how_measured(figures: dict) -> str:
    refs = "; ".join(
        f"{size}²: " + " and ".join(f"{r['seconds']:.0f} s" for r in figures["native"]["references"] if r["size"] == size)
        for size in sizes(figures)
    )
    b = figures["blender"]
    return f"""## How this is measured

- **Recipe**: the bench's three lights (two coloured suns and a point light, shininess 200,
  `reference::recipes::three_lights`), untextured and on the bench's 1024×512 checker
  (`recipes::checker_texture`, 16×8 squares, sRGB 0.1 / 0.9).
- **Error**: RMSE, p99 and max |Δ| of the combined image in 8-bit sRGB code values (1 = one step
  of 255) against the f64 32×32-sample reference, over the pixels whose centre is inside the
  disk (docs/conventions.md#accuracy; `reference::srgb8_error`). Each reference was computed once per size and
  case (untextured and textured, {refs}).
- **Our bake**: `bake_with_texture`, median wall time of at least 5 runs and 0.5 s after a
  warm-up, rows in parallel (native/core/examples/speed_report). "front": no other row of the
  same size and case is both faster and lower in RMSE.
- **The seed's method** (Gouraud): the seed is the WebGL matcap tool this project grew from,
  which lit a sphere mesh once per vertex and blended the colours across each triangle
  (Gouraud shading), where the bake evaluates every pixel. Measured here: a UV sphere
  (meridians × meridians/2 stacks), Phong
  (`shading::Lighting`) evaluated once per vertex with the texture looked up per vertex
  (docs/conventions.md#texture-on-the-sphere), projected exactly as the matcap maps normals to pixels (its outline is the
  disk's), back faces culled, colours interpolated barycentrically at pixel centres (top-left
  rule). Timed: the per-vertex shading, projection, triangle set-up and rasterisation, vertices
  and bands of 16 rows in parallel on the same rayon threads; not timed: building the mesh.
  It writes the combined image only (the bake writes diffuse, specular and combined). Pixels
  inside the disk but outside the mesh's polygon outline stay black, as in the seed's renders,
  and count in its error: "uncovered" is their share of the disk.
- **Blender**: a smooth UV sphere (192 × 96), an orthographic camera framing it as the matcap
  does, two suns and a point light matching the recipe roughly, a Principled BSDF;
  `bpy.ops.render.render(write_still=False)` at size × size, median of up to {BLENDER_RUNS} renders
  ({BLENDER_SECONDS:.0f} s at most per setting, at least one), after one untimed render per engine
  (the first sets the engine up). Cycles on the CPU with exactly 4, 16 or 64 samples per pixel
  (adaptive sampling and the denoiser off, so the time is the sampling's); Workbench with its
  defaults (studio lighting, {b['workbench_aa']} anti-aliasing samples) on {b['gpu']}. These
  render a different picture (path-traced or Blender's own studio light), so they are time
  anchors only. The sphere is untextured; the textured ratios set the textured bake against the
  same renders.
- **Other recipes**: `make bench` prints every mode's error on all five fixed recipes of
  docs/conventions.md#accuracy (plain, checker, shininess 800, three lights, HDR); the default mode's bound
  (RMSE ≤ 0.25, p99 ≤ 1 at 512²) is held by one test per case (`reference::tests::adaptive_*`)."""


def fmt(error: float) -> str:
    return f"{error:.3f}" if error >= 0.01 else f"{error:.1e}"


def ms(value: float) -> str:
    return f"{value:.2f}" if value < 10 else f"{value:.1f}" if value < 1000 else f"{value:,.0f}"


def ratio(x: float) -> str:
    return f"{x:.0f}×" if x >= 10 else f"{x:.1f}×"


def triangles(n: int) -> str:
    return f"{n / 1000:.0f}k ({n:,})"


def on_front(rows: list[dict]) -> set[int]:
    """Indices of the rows no other row beats in both time and RMSE."""
    return {
        i for i, r in enumerate(rows)
        if not any(o["median_ms"] < r["median_ms"] and o["rmse"] < r["rmse"] for o in rows)
    }


def size_section(size: int):
    def section(figures: dict) -> str:
        native = figures["native"]
        lines = [
            f"## {size}²",
            "",
            "| method | case | samples / triangles | median ms | runs | RMSE | p99 | max | front |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for case in dict.fromkeys(r["case"] for r in native["bake"]):
            bake = [r for r in native["bake"] if (r["size"], r["case"]) == (size, case)]
            gouraud = [r for r in native["gouraud"] if (r["size"], r["case"]) == (size, case)]
            front = on_front(bake + gouraud)
            for i, r in enumerate(bake):
                samples = "adaptive (default)" if r["samples"] == "adaptive" else f"{r['samples']}×{r['samples']}"
                lines.append(
                    f"| bake | {case} | {samples} | {ms(r['median_ms'])} | {r['runs']} | {fmt(r['rmse'])} "
                    f"| {fmt(r['p99'])} | {fmt(r['max'])} | {'●' if i in front else ''} |"
                )
            for i, r in enumerate(gouraud, len(bake)):
                lines.append(
                    f"| Gouraud, {r['uncovered']:.2%} uncovered | {case} | {triangles(r['triangles'])} "
                    f"| {ms(r['median_ms'])} | {r['runs']} | {fmt(r['rmse'])} | {fmt(r['p99'])} | {fmt(r['max'])} "
                    f"| {'●' if i in front else ''} |"
                )
        for r in figures["blender"]["renders"]:
            if r["size"] == size:
                lines.append(f"| Blender {r['renderer']} | lit sphere | – | {ms(r['seconds'] * 1e3)} | {r['runs']} | – | – | – | |")
        return "\n".join(lines)

    return section


def blender_section(figures: dict) -> str:
    h = headline(figures)
    renders = figures["blender"]["renders"]
    lines = [
        "## Against Blender's renders",
        "",
        "Each render's median time over the default bake's (adaptive, three lights, untextured / checker) at the same size:",
        "",
        "| renderer | " + " | ".join(f"{s}²" for s in sizes(figures)) + " |",
        "|---|" + "---|" * len(sizes(figures)),
    ]
    for renderer in dict.fromkeys(r["renderer"] for r in renders):
        cells = []
        for size in sizes(figures):
            render = next(r for r in renders if (r["size"], r["renderer"]) == (size, renderer))
            bake = {r["textured"]: r["median_ms"] for r in figures["native"]["bake"]
                    if (r["size"], r["samples"]) == (size, "adaptive")}
            t = render["seconds"] * 1e3
            cells.append(f"{ms(t)} ms: {ratio(t / bake[False])} / {ratio(t / bake[True])}")
        lines.append(f"| {renderer} | " + " | ".join(cells) + " |")
    lines += ["", f"The headline, Cycles {HEADLINE_CYCLES_SAMPLES} at {HEADLINE_SIZE}²: {h['untextured']:.0f}× untextured, "
              f"{h['textured']:.0f}× with the checker (the goal: ≥ 180×)."]
    return "\n".join(lines)


def preview_section(figures: dict) -> str:
    rows = [(name.split("preview_256x2_")[1].removesuffix("/2"), point)
            for name, point, _, _ in figures["criterion"] if "preview_256x2_" in name]
    p = figures["python_preview"]
    bake = {(r["size"], r["textured"], r["samples"]): r for r in figures["native"]["bake"]}
    untextured = bake[(256, False, "2")]["case"]
    slower = bake[(256, False, "adaptive")]["median_ms"] / bake[(256, False, "2")]["median_ms"]
    lines = ["## The live preview (256², fixed 2×2)", "",
             "Criterion medians (`MATCAP_BENCH_TIMES_ONLY=1 cargo bench --bench bake -- preview`), on the bench's recipes:", "",
             "| preview recipe | median ms |", "|---|---|"]
    lines += [f"| {name} | {ms(point)} |" for name, point in sorted(rows)]
    lines += ["", f"The preview keeps fixed 2×2: at 256² adaptive takes {slower:.1f}× as long for {untextured} "
              f"(above), and the preview is redrawn while a slider moves. Through the Python API with a "
              f"1024×512 texture the preview's bake takes {ms(p['array_ms'])} ms when the texture is passed "
              f"as an array each call and {ms(p['texture_ms'])} ms with a `matcap_native.Texture` decoded once "
              f"(which the add-on's preview keeps while the Image is unchanged)."]
    return "\n".join(lines)


def painter_section(figures: dict) -> str:
    rows = [(name.removeprefix("paint/"), point) for name, point, _, _ in figures["criterion"] if name.startswith("paint/")]
    lines = ["## The painter", "", "Criterion medians (`cargo bench --bench paint`): a canvas and how many mixed shapes.",
             "", "| canvas / shapes | median ms |", "|---|---|"]
    rows.sort(key=lambda r: [int(part) if part.isdigit() else part for part in r[0].split("/")])
    lines += [f"| {name.replace('/', ', ')} | {ms(point)} |" for name, point in rows]
    return "\n".join(lines)


def environment_section(figures: dict) -> str:
    rows = [(name.split("/", 1)[1], point, lo, hi) for name, point, lo, hi in figures["criterion"]
            if name.startswith("environment")]
    if not rows:
        return ""
    lines = ["## Environments", "",
             "Criterion medians (`cargo bench --bench environment`): a 512² bake of the default material lit only by a",
             "2048×1024 HDRI (a sky and a 2° sun), cold (the file decoded, its pyramid and both lobe maps made), after",
             "a shininess change (one lobe map made), and with the maps cached (kd changed). The error against the",
             "reference is in docs/conventions.md, Environment.", "",
             "| bake | median ms | 95% CI |", "|---|---|---|"]
    lines += [f"| {name} | {ms(point)} | {ms(lo)}–{ms(hi)} |" for name, point, lo, hi in rows]
    return "\n".join(lines)


def hook_section(module: str, title: str):
    def section(figures: dict) -> str:
        found = figures["hooks"].get(module)
        if found is None:
            return ""
        return f"## {title}\n\nMeasured by scripts/{module}.py.\n\n{figures_markdown(found)}"

    return section


def figures_markdown(found) -> str:
    """A hook's figures as markdown: text as it is, rows as a table, a dict as figure | value."""
    if isinstance(found, str):
        return found
    if isinstance(found, dict):
        found = [{"figure": k, "value": v} for k, v in found.items()]
    columns = list(dict.fromkeys(k for row in found for k in row))
    def cell(v):
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(row.get(c, "")) for c in columns) + " |" for row in found]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The plot and the README


def draw(figures: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    native, renders = figures["native"], figures["blender"]["renders"]
    cases = list(dict.fromkeys(r["case"] for r in native["bake"]))
    colours = dict(zip(cases, ["tab:blue", "tab:orange"]))
    metrics = [("rmse", "RMSE"), ("p99", "p99")]
    fig, axes = plt.subplots(len(metrics), len(sizes(figures)), figsize=(16, 9.5), squeeze=False)
    for column, size in enumerate(sizes(figures)):
        for row, (metric, label) in enumerate(metrics):
            ax = axes[row][column]
            for case in cases:
                bake = [r for r in native["bake"] if (r["size"], r["case"]) == (size, case)]
                fixed = [r for r in bake if r["samples"] != "adaptive"]
                ax.plot([r["median_ms"] for r in fixed], [r[metric] for r in fixed], "o-", color=colours[case],
                        label=f"bake, {case}: k×k")
                for r in fixed:
                    ax.annotate(f"{r['samples']}×{r['samples']}", (r["median_ms"], r[metric]), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=colours[case])
                adaptive = next(r for r in bake if r["samples"] == "adaptive")
                ax.plot(adaptive["median_ms"], adaptive[metric], "*", markersize=15, color=colours[case],
                        markeredgecolor="black", label=f"bake, {case}: adaptive (default)")
                gouraud = [r for r in native["gouraud"] if (r["size"], r["case"]) == (size, case)]
                ax.plot([r["median_ms"] for r in gouraud], [r[metric] for r in gouraud], "s--", color=colours[case],
                        alpha=0.6, label=f"seed's Gouraud sphere, {case}")
                for r in gouraud:
                    ax.annotate(f"{r['triangles'] / 1000:.0f}k", (r["median_ms"], r[metric]),
                                textcoords="offset points", xytext=(4, -10), fontsize=7, color=colours[case])
            for r in renders:
                if r["size"] != size:
                    continue
                t = r["seconds"] * 1e3
                ax.axvline(t, color="tab:green" if r["renderer"].startswith("Cycles") else "tab:purple", lw=1, ls=":")
                ax.text(t, 0.98, f" {r['renderer']}: {r['seconds']:.2f} s", rotation=90, va="top", ha="right",
                        fontsize=8, transform=ax.get_xaxis_transform())
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="major", alpha=0.3)
            ax.set_title(f"{size}²: {label}", fontsize=11)
            ax.set_xlabel("median wall time, ms (log)")
            ax.set_ylabel(f"{label} vs the f64 reference, 8-bit sRGB steps")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=9, frameon=False)
    m = figures["machine"]
    fig.suptitle(f"MatCap Creator: time against error, one run on {m['cpu']} ({m['cores']} cores), {m['date']}, "
                 f"{m['commit']}; Blender renders are time lines", fontsize=11)
    fig.tight_layout(rect=(0, 0.09, 1, 0.96))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_readme_line(figures: dict) -> None:
    h = headline(figures)
    start, end = README_MARKERS
    line = (
        f"{start}In the latest report the default bake of a {HEADLINE_SIZE}² three-light matcap takes "
        f"{h['untextured_ms']:.0f} ms ({h['textured_ms']:.0f} ms with a checker texture): **{h['untextured']:.0f}× "
        f"({h['textured']:.0f}×) faster than a Cycles {HEADLINE_CYCLES_SAMPLES}-sample render** of a lit sphere "
        f"at the same size ({h['cycles_ms'] / 1e3:.1f} s), measured in the same run "
        f"([plot](docs/images/speed_vs_error.png)).{end}"
    )
    text = README.read_text()
    pattern = re.escape(start) + ".*?" + re.escape(end)
    if not re.search(pattern, text, re.S):
        sys.exit(f"README.md has no {start} … {end} line for the headline")
    README.write_text(re.sub(pattern, lambda _: line, text, count=1, flags=re.S))


if __name__ == "__main__":
    main()

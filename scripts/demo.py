"""The main job, headless: bake the default recipe, write it as PNG and two-pass EXR, install
it as a studio light in a project-local Blender user folder, and render a smooth Suzanne
with it through Workbench. Run it with `make demo`."""

import os
import pathlib
import sys
import time

OUT = pathlib.Path(__file__).resolve().parents[1] / "out"
USER = OUT / "blender-user"
USER.mkdir(parents=True, exist_ok=True)
# Before bpy is imported: Blender's user data goes here, never to ~/.config/blender.
os.environ["BLENDER_USER_RESOURCES"] = str(USER)

import bpy  # noqa: E402
import matcap_native  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import blender_dev  # noqa: E402


class Steps:
    def __init__(self):
        self.start = time.perf_counter()

    def done(self, what: str, path: pathlib.Path | None = None) -> None:
        now = time.perf_counter()
        where = f"  → {path}" if path else ""
        print(f"[{(now - self.start) * 1000:8.1f} ms] {what}{where}", flush=True)
        self.start = now


def replace(path: pathlib.Path) -> pathlib.Path:
    """The demo rewrites its own outputs each run."""
    path.unlink(missing_ok=True)
    return path


def render_suzanne(scene, matcap: str, path: pathlib.Path) -> None:
    bpy.ops.mesh.primitive_monkey_add(size=2.0)
    suzanne = bpy.context.active_object
    suzanne.modifiers.new("subdivision", "SUBSURF").levels = 2
    suzanne.data.shade_smooth()
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -6.0, 0.25)
    camera.rotation_euler = (1.5708, 0.0, 0.0)
    camera.data.lens = 80
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x = scene.render.resolution_y = 512
    scene.world = bpy.data.worlds.new("backdrop")
    scene.world.color = (0.02, 0.02, 0.025)
    scene.display.render_aa = "8"
    scene.view_settings.view_transform = "Standard"
    shading = scene.display.shading
    shading.light = "MATCAP"
    shading.studio_light = matcap
    shading.color_type = "SINGLE"
    shading.single_color = (1.0, 1.0, 1.0)  # white: the matcap exactly as baked
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)


def main() -> int:
    steps = Steps()
    addon = blender_dev.enable_from_source()
    steps.done(f"enabled MatCap Creator (native {matcap_native.__version__})")
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene

    result = matcap_native.bake(matcap_native.default_recipe())
    steps.done(f"baked the default recipe, {result.size}×{result.size}")
    png = replace(OUT / "demo_matcap.png")
    result.save(png, "png")
    steps.done("wrote the 8-bit sRGB matcap", png)
    exr = replace(OUT / "demo_matcap.exr")
    result.save(exr, "exr2")
    steps.done("wrote the two-pass EXR", exr)

    # Owned by this script, as the batch command owns by recipe file: a re-run replaces the last.
    name = addon.blender.studio.install(result, "demo", addon.core.naming.owner_of_file(__file__), scene)
    steps.done(f"installed studio light {name}", pathlib.Path(addon.blender.studio.user_matcap_dir()) / name)

    preview = replace(OUT / "demo_preview.png")
    render_suzanne(scene, name, preview)
    steps.done("rendered Suzanne through Workbench", preview)
    return 0


if __name__ == "__main__":
    sys.exit(main())

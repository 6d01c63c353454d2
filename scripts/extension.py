"""The installable extension: one zip per platform, as Blender's own extension tool builds them
(`build --split-platforms`: each zip holds only its platform's wheel and a manifest whose
`platforms` is that one), each validated by the same tool. The wheels must be built first
(scripts/wheels.py; `make extension` does both).

    .venv/bin/python scripts/extension.py [PLATFORM ...]   # every platform the manifest lists when none

The zips go to dist/ (`matcap_creator-<version>-linux_x64.zip` and so on); their paths are
printed, one a line."""

import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

import wheels

ROOT = pathlib.Path(__file__).resolve().parents[1]
DIST = ROOT / "dist"


def build(platforms: list[str], out: pathlib.Path = DIST) -> list[pathlib.Path]:
    """The zips for `platforms` in `out`. For a subset of the manifest's platforms the add-on is
    staged with a manifest that lists only those and their wheels, so that no other platform's
    wheel needs building."""
    manifest = wheels.manifest()
    unknown = [p for p in platforms if p not in manifest["platforms"]]
    if unknown:
        sys.exit(f"not platforms of addon/blender_manifest.toml: {unknown} (it lists {manifest['platforms']})")
    tool = pathlib.Path(wheels.blender_ext().__file__)
    chosen = {p: wheels.manifest_wheel(p) for p in platforms}
    missing = [p for p, name in chosen.items() if not (wheels.WHEEL_DIR / name).is_file()]
    if missing:
        sys.exit(f"no wheel built for {missing}: run scripts/wheels.py {' '.join(missing)}")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as stage:
        source = pathlib.Path(stage) / "addon"
        shutil.copytree(wheels.ADDON, source, ignore=shutil.ignore_patterns("wheels", "__pycache__"))
        (source / "wheels").mkdir()
        for name in chosen.values():
            shutil.copy(wheels.WHEEL_DIR / name, source / "wheels" / name)
        text = (wheels.ADDON / "blender_manifest.toml").read_text()
        text = re.sub(r"(?m)^platforms = \[.*\]$", "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]", text)
        text = re.sub(r"(?ms)^wheels = \[.*?\]$", "wheels = [" + ", ".join(f'"./wheels/{n}"' for n in chosen.values()) + "]", text)
        (source / "blender_manifest.toml").write_text(text)
        run = subprocess.run([sys.executable, tool, "build", "--split-platforms", "--source-dir", source, "--output-dir", out],
                             capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit("Blender's extension tool could not build the zips:\n" + run.stdout + run.stderr)
    zips = [out / f"{manifest['id']}-{manifest['version']}-{p.replace('-', '_')}.zip" for p in platforms]
    for zip_path in zips:
        run = subprocess.run([sys.executable, tool, "validate", zip_path], capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"{zip_path.name} does not validate:\n" + run.stdout + run.stderr)
    return zips


def main(platforms: list[str]) -> None:
    for zip_path in build(platforms or wheels.manifest()["platforms"]):
        print(zip_path)


if __name__ == "__main__":
    main(sys.argv[1:])

"""The native module's wheel for each platform Blender runs on, all cross-built on this Linux
machine (docs/platforms.md): maturin links every target with the zig toolchain from PyPI
(`ziglang`, in requirements-dev.txt), Linux against glibc 2.28 as Blender's own Linux builds
are. Each wheel lands in addon/wheels under the name the extension manifest lists for its
platform (Blender's own mapping of wheel tags to platforms decides which entry that is),
replacing that platform's previous wheel.

    .venv/bin/python scripts/wheels.py [PLATFORM ...]    # every platform the manifest lists when none

Prints the built wheels' paths, one a line; maturin's log goes to stderr."""

import functools
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]
ADDON = ROOT / "addon"
WHEEL_DIR = ADDON / "wheels"

# Blender's platform name → the Rust target and what maturin needs besides it. No
# `target-cpu`: the bake picks its vector code at run time (docs/speed.md), so one build serves
# every CPU of the platform.
TARGETS = {
    "linux-x64": ("x86_64-unknown-linux-gnu", ["--compatibility", "manylinux_2_28"]),
    "linux-arm64": ("aarch64-unknown-linux-gnu", ["--compatibility", "manylinux_2_28"]),
    "windows-x64": ("x86_64-pc-windows-gnu", []),
    "macos-arm64": ("aarch64-apple-darwin", []),
    "macos-x64": ("x86_64-apple-darwin", []),
}


def manifest() -> dict:
    with open(ADDON / "blender_manifest.toml", "rb") as f:
        return tomllib.load(f)


@functools.cache
def blender_ext():
    """Blender's extension tool (bl_pkg's blender_ext.py, shipped in the bpy module), loaded as a
    module without starting Blender."""
    import importlib.util

    bpy = pathlib.Path(importlib.util.find_spec("bpy").origin).parent
    (path,) = bpy.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py")
    spec = importlib.util.spec_from_file_location("blender_ext", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def platform_of_wheel(name: str) -> list[str]:
    """The Blender platforms a wheel file serves, by its platform tag, as Blender reads it."""
    return blender_ext().blender_platforms_from_wheel_platform(pathlib.Path(name).stem.split("-")[-1])


def manifest_wheel(platform: str) -> str:
    """The manifest's wheel file name (under ./wheels/) for `platform`."""
    names = [w.removeprefix("./wheels/") for w in manifest()["wheels"] if platform in platform_of_wheel(w)]
    if len(names) != 1:
        sys.exit(f"addon/blender_manifest.toml lists {len(names)} wheels for {platform} (needs one): {names}")
    return names[0]


def build(platform: str) -> pathlib.Path:
    """Build `platform`'s wheel into addon/wheels under the manifest's name for it."""
    if platform not in TARGETS:
        sys.exit(f"unknown platform {platform!r}: one of {', '.join(TARGETS)}")
    target, options = TARGETS[platform]
    expected = manifest_wheel(platform)
    installed = subprocess.run(["rustup", "target", "list", "--installed"], capture_output=True, text=True, check=True)
    if target not in installed.stdout.split():
        subprocess.run(["rustup", "target", "add", target], check=True, stdout=sys.stderr)
    # maturin finds zig through the Python running it: this venv's, first on PATH.
    env = dict(os.environ, PATH=f"{pathlib.Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-m", "maturin", "build", "--release", "--quiet", "--zig", "--target", target,
                   *options, "-m", str(ROOT / "native" / "python" / "Cargo.toml"), "-o", out]
        subprocess.run(command, check=True, env=env, stdout=sys.stderr)
        (built,) = pathlib.Path(out).glob("*.whl")
        if built.name != expected:
            sys.exit(f"addon/blender_manifest.toml names wheels/{expected} for {platform}, but the build made {built.name}")
        WHEEL_DIR.mkdir(exist_ok=True)
        for old in WHEEL_DIR.glob("*.whl"):
            if platform in platform_of_wheel(old.name):
                old.unlink()
        return pathlib.Path(shutil.move(built, WHEEL_DIR / expected))


def cargo_env(platform: str) -> dict:
    """The environment for a plain `cargo build --target` of a Linux platform with the zig
    toolchain maturin links the wheels with: zig as the C compiler, archiver and linker, through
    small wrappers (under target/zig/) that drop cc-rs's `--target=` flag, which zig spells
    otherwise. For building the core's examples for another CPU (tests/test_cross_check.py)."""
    target, _ = TARGETS[platform]
    if not platform.startswith("linux"):
        sys.exit(f"cargo_env serves the Linux platforms only, not {platform}")
    zig_target = target.split("-")[0] + "-linux-gnu.2.28"
    folder = ROOT / "target" / "zig" / target
    folder.mkdir(parents=True, exist_ok=True)
    wrappers = {
        "cc": f'for a in "$@"; do shift; case "$a" in --target=*) ;; *) set -- "$@" "$a";; esac; done\n'
              f'exec "{sys.executable}" -m ziglang cc -target {zig_target} "$@"\n',
        "ar": f'exec "{sys.executable}" -m ziglang ar "$@"\n',
    }
    for name, body in wrappers.items():
        path = folder / name
        path.write_text("#!/bin/sh\n" + body)
        path.chmod(0o755)
    key = target.replace("-", "_")
    return dict(os.environ, **{f"CC_{key}": str(folder / "cc"), f"AR_{key}": str(folder / "ar"),
                               f"CARGO_TARGET_{key.upper()}_LINKER": str(folder / "cc")})


def main(platforms: list[str]) -> None:
    for platform in platforms or manifest()["platforms"]:
        print(build(platform))


if __name__ == "__main__":
    main(sys.argv[1:])

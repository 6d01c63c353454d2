"""The arm64 build run, not only inspected (docs/platforms.md): the core's `cross_check`
example (bakes adaptive and fixed, textured and not, a painting and a mesh preview) built for
linux-arm64 with the wheels' zig toolchain and run under qemu-user on Debian's arm64 glibc,
gives the very bits this machine's build does: the vector code (NEON there, AVX-512 or AVX2
here) fuses no multiply and add and approximates nothing differently."""

import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import wheels  # noqa: E402  (the platform table and the zig toolchain for cargo)

ARM64_GLIBC = pathlib.Path("/usr/aarch64-linux-gnu")  # Debian's libc6-arm64-cross


def outputs(target: list[str], env: dict, runner: list[str], folder: pathlib.Path) -> dict[str, np.ndarray]:
    """Build the example (for `target`, cargo's `--target` arguments, or this machine), run it
    through `runner` and read what it wrote."""
    build = ["cargo", "build", "--release", "--quiet", "-p", "matcap_core", "--example", "cross_check", *target]
    subprocess.run(build, cwd=ROOT, env=env, check=True, timeout=1200)
    binary = ROOT / "target" / (target[1] if target else "") / "release" / "examples" / "cross_check"
    subprocess.run([*runner, binary, folder], check=True, timeout=300)
    return {f.stem: np.fromfile(f, np.float32) for f in sorted(folder.glob("*.f32"))}


def test_the_arm64_build_computes_the_same_bits_as_this_machines(tmp_path):
    qemu = shutil.which("qemu-aarch64")
    assert qemu and (ARM64_GLIBC / "lib" / "ld-linux-aarch64.so.1").is_file(), \
        "qemu-user and Debian's arm64 glibc are missing: scripts/system-deps.sh installs them"
    # (This machine's build as the tests' own, so that the two builds share the host's build
    # scripts and proc macros instead of rebuilding them for each other.)
    here = outputs([], dict(os.environ), [], tmp_path / "x64")
    arm64_target = ["--target", wheels.TARGETS["linux-arm64"][0]]
    arm64 = outputs(arm64_target, wheels.cargo_env("linux-arm64"), [qemu, "-L", str(ARM64_GLIBC)], tmp_path / "arm64")
    assert sorted(here) == sorted(arm64) and len(here) == 10, (sorted(here), sorted(arm64))
    for name, values in here.items():
        assert values.size > 0 and np.isfinite(values).all(), name
        differ = np.count_nonzero(values.view(np.uint32) != arm64[name].view(np.uint32))
        assert differ == 0, f"{name}: {differ} of {values.size} values differ (largest by {np.abs(values - arm64[name]).max():.3g})"

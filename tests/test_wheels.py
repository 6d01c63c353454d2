"""Every platform's wheel, checked where no such machine is (docs/platforms.md): the manifest,
the wheel names and their tags agree, and each wheel's native library is built for its
platform and loads there, judged statically from the binary (lief): its format and CPU, the
module's init export, and imports only of the system and Python's stable ABI (no libpython),
with glibc and macOS no newer than the wheel's tag says. `make test` builds every wheel first,
so none is ever missing here."""

import functools
import pathlib
import re
import sys
import zipfile

import lief
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import wheels  # noqa: E402  (scripts/wheels.py: the platform table and Blender's tag mapping)

MANIFEST = wheels.manifest()
ENTRIES = [w.removeprefix("./wheels/") for w in MANIFEST["wheels"]]

# What each platform's library must be: lief's format, CPU and (Linux, macOS) tag floor.
EXPECTED = {
    "linux-x64": ("ELF", lief.ELF.ARCH.X86_64),
    "linux-arm64": ("ELF", lief.ELF.ARCH.AARCH64),
    "windows-x64": ("PE", lief.PE.Header.MACHINE_TYPES.AMD64),
    "macos-arm64": ("MACHO", lief.MachO.Header.CPU_TYPE.ARM64),
    "macos-x64": ("MACHO", lief.MachO.Header.CPU_TYPE.X86_64),
}

# The libraries a wheel may link besides Python: what every system of its platform has.
LINUX_SYSTEM = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1", "libgcc_s.so.1",
                "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}
# The GPU path (wgpu's DirectX 12 and Vulkan back ends) adds DXGI, the device set-up API and
# two of Windows' core DLLs, all on every Windows since 7; d3d12.dll and the Vulkan loader are
# opened at run time, so a machine without them bakes on the CPU.
WINDOWS_SYSTEM = {"kernel32.dll", "ntdll.dll", "bcryptprimitives.dll", "advapi32.dll", "ws2_32.dll", "userenv.dll",
                  "dxgi.dll", "setupapi.dll", "user32.dll", "oleaut32.dll"}
MACOS_SYSTEM = {"/usr/lib/libSystem.B.dylib", "/usr/lib/libiconv.2.dylib", "/usr/lib/libcharset.1.dylib"}


UNIX_PATH_FUNCTIONS = {"PyUnicode_DecodeFSDefaultAndSize", "PyUnicode_EncodeFSDefault"}


def platform_tag(name: str) -> str:
    return pathlib.Path(name).stem.split("-")[-1]


def test_the_manifest_lists_one_wheel_per_platform_and_the_platforms_wheels_py_builds():
    assert sorted(MANIFEST["platforms"]) == sorted(wheels.TARGETS) == sorted(EXPECTED)
    served = [p for name in ENTRIES for p in wheels.platform_of_wheel(name)]
    assert sorted(served) == sorted(MANIFEST["platforms"]), f"Blender reads {ENTRIES} as serving {served}"
    for name in ENTRIES:
        assert re.fullmatch(rf"matcap_native-{re.escape(MANIFEST['version'])}-cp311-abi3-[a-z0-9_]+\.whl", name), name


def serving(prefix: str) -> list[str]:
    """The manifest's wheels for the platforms whose names start with `prefix`."""
    return [name for name in ENTRIES if wheels.platform_of_wheel(name)[0].startswith(prefix)]


def each(names: list[str]):
    """Parametrize a test over wheels, each shown by its platform."""
    return pytest.mark.parametrize("built", names, ids=lambda name: wheels.platform_of_wheel(name)[0], indirect=True)


@functools.cache
def load(name: str):
    path = wheels.WHEEL_DIR / name
    assert path.is_file(), f"wheels/{name} is not built: make test builds every platform's (scripts/wheels.py)"
    wheel = zipfile.ZipFile(path)
    (library,) = [n for n in wheel.namelist() if re.fullmatch(r"matcap_native/matcap_native(\.abi3\.so|\.pyd)", n)]
    binary = lief.parse(list(wheel.read(library)))
    assert binary is not None, f"{name}: lief cannot read {library}"
    return wheels.platform_of_wheel(name)[0], name, wheel, binary


@pytest.fixture
def built(request):
    """(platform, wheel name, the wheel's zip, its native library parsed by lief)."""
    return load(request.param)


@each(ENTRIES)
def test_the_wheel_is_tagged_as_named(built):
    platform, name, wheel, _ = built
    metadata = wheel.read(f"matcap_native-{MANIFEST['version']}.dist-info/WHEEL").decode()
    assert f"Tag: cp311-abi3-{platform_tag(name)}" in metadata.splitlines(), metadata
    assert "Root-Is-Purelib: false" in metadata


@each(ENTRIES)
def test_the_library_is_built_for_its_platforms_cpu(built):
    platform, name, _, binary = built
    kind, cpu = EXPECTED[platform]
    assert binary.format.name == kind, f"{name}: a {binary.format.name} library"
    if kind == "ELF":
        assert (binary.header.machine_type, binary.header.identity_class) == (cpu, lief.ELF.Header.CLASS.ELF64)
    elif kind == "PE":
        assert binary.header.machine == cpu
        assert binary.optional_header.magic == lief.PE.PE_TYPE.PE32_PLUS
    else:
        assert binary.header.cpu_type == cpu


@each(ENTRIES)
def test_the_library_exports_the_modules_init(built):
    platform, name, _, binary = built
    kind = EXPECTED[platform][0]
    if kind == "PE":
        exported = {e.name for e in binary.get_export().entries}
    else:
        exported = {s.name for s in binary.exported_symbols}
    init = "_PyInit_matcap_native" if kind == "MACHO" else "PyInit_matcap_native"
    assert init in exported, f"{name} does not export {init}"


def undefined_python_symbols(binary, kind: str) -> set[str]:
    if kind == "ELF":
        symbols = [s.name for s in binary.dynamic_symbols if s.shndx == 0]
    else:
        symbols = [s.name.removeprefix("_") for s in binary.symbols if s.is_external]
    return {s for s in symbols if s.startswith(("Py", "_Py"))}


@each(ENTRIES)
def test_the_library_imports_only_the_system_and_pythons_stable_abi(built):
    platform, name, _, binary = built
    kind = EXPECTED[platform][0]
    if kind == "PE":
        dlls = {lib.name.lower() for lib in binary.imports}
        # python3.dll holds exactly the stable ABI; python311.dll and the like would tie the
        # wheel to one Python. The CRT is Windows' own Universal CRT (api-ms-win-crt-*), the
        # one Blender's Python uses, so no runtime DLL ships.
        assert "python3.dll" in dlls and not any(re.fullmatch(r"python3\d+\.dll", d) for d in dlls), dlls
        others = {d for d in dlls - {"python3.dll"} if not d.startswith("api-ms-win-")}
        assert others <= WINDOWS_SYSTEM, f"{name} imports {sorted(others - WINDOWS_SYSTEM)}"
        return
    if kind == "ELF":
        libraries = set(binary.libraries)
    else:
        # (Not the library's own name, which Mach-O lists among its libraries.)
        libraries = {lib.name for lib in binary.libraries if lib.command == lief.MachO.LoadCommand.TYPE.LOAD_DYLIB}
    allowed = LINUX_SYSTEM if kind == "ELF" else MACOS_SYSTEM
    assert not any("python" in lib.lower() for lib in libraries), f"{name} links {libraries}"
    assert libraries <= allowed, f"{name} links {sorted(libraries - allowed)}"
    # Python's symbols stay undefined, for the interpreter loading the module to provide, and
    # are all of the stable ABI: what python3.dll gives the Windows build of the same code,
    # and the two functions only Unix builds call, for OS paths (limited API since 3.2).
    undefined = undefined_python_symbols(binary, kind)
    assert {"PyModuleDef_Init", "PyErr_SetString"} <= undefined
    (windows,) = serving("windows")
    stable = {e.name for lib in load(windows)[3].imports if lib.name.lower() == "python3.dll" for e in lib.entries}
    assert undefined <= stable | UNIX_PATH_FUNCTIONS, f"{name} uses {sorted(undefined - stable - UNIX_PATH_FUNCTIONS)}"


@each(serving("linux"))
def test_linux_wheels_need_no_newer_glibc_than_their_tag(built):
    platform, name, _, binary = built
    tag = re.fullmatch(r"manylinux_(\d+)_(\d+)_\w+", platform_tag(name))
    assert tag, f"{name}: not a manylinux_X_Y tag"
    needed = {tuple(int(p) for p in aux.name.removeprefix("GLIBC_").split("."))
              for req in binary.symbols_version_requirement for aux in req.get_auxiliary_symbols()
              if aux.name.startswith("GLIBC_")}
    assert needed, f"{name} names no glibc version at all"
    assert max(needed) <= (int(tag[1]), int(tag[2])), f"{name} needs glibc {'.'.join(map(str, max(needed)))}"


@each(serving("macos"))
def test_macos_wheels_need_no_newer_macos_than_their_tag(built):
    platform, name, _, binary = built
    tag = re.fullmatch(r"macosx_(\d+)_(\d+)_\w+", platform_tag(name))
    assert tag, f"{name}: not a macosx_X_Y tag"
    minimum = binary.build_version.minos if binary.has_build_version else binary.version_min.version
    assert tuple(minimum[:2]) <= (int(tag[1]), int(tag[2])), f"{name} needs macOS {minimum}"

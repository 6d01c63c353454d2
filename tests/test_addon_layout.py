"""The add-on's layout (docs/architecture.md#the-add-on): `addon/core` runs without Blender, and
the modules' imports have no circle and reach for no other module's private names. Imports are
read from the source with `ast`, those inside functions included: a deferred import closes a
circle all the same, it only closes it later."""

import ast
import pathlib
import subprocess
import sys
import textwrap

import pytest

ADDON = pathlib.Path(__file__).resolve().parents[1] / "addon"
CORE = ADDON / "core"
# Blender's modules: what `core` may not import, at the top or inside a function.
BLENDER_MODULES = ("bpy", "mathutils", "bmesh", "bpy_extras", "gpu", "addon_utils")
# What `core` may import besides itself (relative imports) and the standard library.
CORE_MAY_IMPORT = {"numpy", "matcap_native"}


def is_blender_module(name: str) -> bool:
    top = name.split(".")[0]
    return top in BLENDER_MODULES or top.startswith("bl_")


def module_name(path: pathlib.Path, root: pathlib.Path) -> str:
    """The dotted name of the module file `path` in the package `root` ('' for its __init__)."""
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(root: pathlib.Path) -> dict[str, pathlib.Path]:
    return {module_name(path, root): path for path in sorted(root.rglob("*.py"))}


def package_of(name: str, path: pathlib.Path) -> list[str]:
    """The package a module's relative imports start from, as name parts."""
    parts = name.split(".") if name else []
    return parts if path.name == "__init__.py" else parts[:-1]


def imports(path: pathlib.Path):
    """Every import statement of the file, at any depth."""
    return [node for node in ast.walk(ast.parse(path.read_text(), str(path)))
            if isinstance(node, (ast.Import, ast.ImportFrom))]


def join(*parts: str) -> str:
    return ".".join(part for part in parts if part)


def edges(root: pathlib.Path) -> dict[str, set[str]]:
    """Which of the package's modules each one imports. `from . import x` is an edge to x where
    x is a module, `from .m import name` one to m; importing a module of another package runs
    that package's __init__ first, an edge to it as well (a module's own packages are already
    being imported)."""
    found = modules(root)
    graph = {name: set() for name in found}
    for name, path in found.items():
        for node in imports(path):
            if not isinstance(node, ast.ImportFrom) or node.level == 0:
                continue
            package = package_of(name, path)
            base = join(*package[:len(package) - (node.level - 1)], node.module or "")
            targets = [join(base, alias.name) for alias in node.names if join(base, alias.name) in found]
            if len(targets) < len(node.names):
                targets.append(base)
            for target in targets:
                parts = target.split(".") if target else []
                for depth in range(len(parts) + 1):
                    step = ".".join(parts[:depth])
                    ancestor = name == step or name.startswith(step + ".") if step else True
                    if step in found and (step == target or not ancestor):
                        graph[name].add(step)
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module, and modules that import
    themselves (Tarjan's algorithm)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1 or node in graph[node]:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def private_imports(root: pathlib.Path) -> list[str]:
    """`from .x import _name` and `x._name` (x one of the package's modules) anywhere in the
    package: a name private to one module, used by another."""
    found = []
    for name, path in modules(root).items():
        tree = ast.parse(path.read_text(), str(path))
        imported_modules = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level:
                for alias in node.names:
                    if alias.name.startswith("_") and not alias.name.startswith("__"):
                        found.append(f"{path.relative_to(root)}:{node.lineno}: from {'.' * node.level}"
                                     f"{node.module or ''} import {alias.name}")
                    imported_modules.add(alias.asname or alias.name)
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in imported_modules
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                found.append(f"{path.relative_to(root)}:{node.lineno}: {node.value.id}.{node.attr}")
    return found


def blender_imports(folder: pathlib.Path) -> list[str]:
    """Each import in `folder`'s files of a module other than the folder's own (relative), the
    standard library's, numpy and matcap_native: Blender's modules above all."""
    found = []
    for path in sorted(folder.rglob("*.py")):
        for node in imports(path):
            if isinstance(node, ast.ImportFrom) and node.level:
                continue
            names = [alias.name for alias in node.names] if isinstance(node, ast.Import) else [node.module]
            for name in names:
                top = name.split(".")[0]
                if is_blender_module(name) or (top not in sys.stdlib_module_names and top not in CORE_MAY_IMPORT):
                    found.append(f"{path.relative_to(folder.parent)}:{node.lineno}: {name}")
    return found


def test_the_addon_has_no_import_circle():
    assert circles(edges(ADDON)) == []


def test_no_module_uses_another_modules_private_names():
    assert private_imports(ADDON) == []


def test_core_imports_no_blender_module_anywhere():
    assert blender_imports(CORE) == []


# Installed before anything else is imported: Blender's modules are not there, as in a plain
# Python without the bpy module.
NO_BLENDER = textwrap.dedent("""
    import importlib.abc, sys

    class NoBlender(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            top = name.split(".")[0]
            if top in {blocked!r} or top.startswith("bl_"):
                raise ImportError(f"no Blender module in core: {{name}}")
            return None

    sys.meta_path.insert(0, NoBlender())
    sys.path.insert(0, {addon!r})
    import importlib
    importlib.import_module({module!r})
""")


@pytest.mark.parametrize("module", sorted(f"core.{p.stem}" for p in CORE.glob("*.py") if p.stem != "__init__"))
def test_each_core_module_imports_in_plain_python(module):
    code = NO_BLENDER.format(blocked=BLENDER_MODULES, addon=str(ADDON), module=module)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr


def test_the_plain_python_import_refuses_blender_modules():
    code = NO_BLENDER.format(blocked=BLENDER_MODULES, addon=str(ADDON), module="bpy")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode != 0 and "no Blender module in core: bpy" in run.stderr


def write(root: pathlib.Path, files: dict[str, str]) -> pathlib.Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root


def test_a_circle_closed_inside_a_function_is_found(tmp_path):
    # As properties → preview (a deferred import in an update callback) closed one:
    # preview → bake_service → properties → preview.
    package = write(tmp_path / "addon", {
        "__init__.py": "from . import properties, preview\n",
        "bake_service.py": "from . import properties\n",
        "preview.py": "from . import bake_service\n",
        "properties.py": "def redraw(self, context):\n    from . import preview\n\n    preview.refresh()\n",
        "naming.py": "",
    })
    assert circles(edges(package)) == [["bake_service", "preview", "properties"]]


def test_a_circle_across_packages_is_found(tmp_path):
    package = write(tmp_path / "addon", {
        "__init__.py": "",
        "core/__init__.py": "",
        "core/naming.py": "from ..blender.studio import install\n",
        "blender/__init__.py": "",
        "blender/studio.py": "from ..core import naming\n\ninstall = naming\n",
    })
    assert circles(edges(package)) == [["blender.studio", "core.naming"]]


def test_private_names_taken_from_another_module_are_found(tmp_path):
    package = write(tmp_path / "addon", {
        "__init__.py": "",
        "operators.py": "class _SceneOperator:\n    pass\n",
        "lists.py": "from . import operators\n\n\nclass List(operators._SceneOperator):\n    pass\n",
        "live.py": "from .operators import _SceneOperator\n",
    })
    assert private_imports(package) == ["lists.py:4: operators._SceneOperator",
                                        "live.py:1: from .operators import _SceneOperator"]


def test_a_blender_import_inside_a_function_is_found(tmp_path):
    core = write(tmp_path / "core", {
        "worlds.py": "import os\n\nimport numpy\n\n\ndef folder():\n    import bpy\n\n    return bpy\n",
        "mesh.py": "from mathutils import Matrix\nfrom . import worlds\n",
    })
    assert blender_imports(core) == ["core/mesh.py:1: mathutils", "core/worlds.py:7: bpy"]

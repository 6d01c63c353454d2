"""Preset files without Blender: the text of a preset file, its recipe read back without
running it, and which presets ship with the add-on (in `presets/`). Blender's side of presets
(the user's preset folder, the menu's names and thumbnails) is `blender/presets.py`."""

import ast
import os

import matcap_native

SUBDIR = "matcap_creator"
SHIPPED = os.path.join(os.path.dirname(os.path.dirname(__file__)), "presets")

_TEMPLATE = """# MatCap Creator preset. The recipe is JSON (docs/recipe.md).
import bpy
bpy.ops.matcap.apply_recipe(recipe=r'''
{recipe}
''')
"""


def preset_text(recipe_json: str) -> str:
    return _TEMPLATE.format(recipe=recipe_json.strip())


def read_preset(path: str) -> str:
    """The recipe JSON of a preset file, read without executing it."""
    with open(path, encoding="utf-8") as f:
        tree = ast.parse(f.read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "recipe" and isinstance(node.value, ast.Constant):
            return node.value.value
    raise matcap_native.RecipeError(f"{path}: not a MatCap Creator preset (no recipe)")


def presets_in(folder: str) -> list[str]:
    if not os.path.isdir(folder):
        return []
    return sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".py"))


def stem(path: str) -> str:
    # Case-folded, as the batch command compares output files (macOS and Windows ignore case).
    return os.path.splitext(os.path.basename(path))[0].casefold()


def shipped_stems() -> set[str]:
    return {stem(path) for path in presets_in(SHIPPED)}


def is_shipped(path: str) -> bool:
    return os.path.dirname(path) == SHIPPED

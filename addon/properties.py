"""The scene's matcap settings (saved with the .blend, undoable)."""

import bpy


class MATCAP_PG_settings(bpy.types.PropertyGroup):
    name: bpy.props.StringProperty(
        name="Name",
        description="Name of the matcap; each bake installs a new version of it",
        default="matcap",
    )
    recipe_json: bpy.props.StringProperty(
        name="Recipe",
        description="The recipe as JSON (docs/recipe.md); {} is the default look",
        default="{}",
    )
    installed_name: bpy.props.StringProperty(
        name="Installed",
        description="Studio light of the latest bake",
        default="",
    )


classes = (MATCAP_PG_settings,)


def attach() -> None:
    bpy.types.Scene.matcap_creator = bpy.props.PointerProperty(type=MATCAP_PG_settings)


def detach() -> None:
    del bpy.types.Scene.matcap_creator

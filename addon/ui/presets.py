"""The Presets menu: each preset with its thumbnail (`blender.presets.thumbnails`)."""

import bpy

from ..blender import presets, view_transform
from ..core.presets import SUBDIR


class MATCAP_MT_presets(bpy.types.Menu):
    bl_label = "Presets"
    preset_subdir = SUBDIR
    preset_operator = "matcap.apply_preset"

    def draw(self, context):
        # Drawn here, not by Menu.path_menu, which gives every entry the same icon.
        paths = presets.preset_files()
        # Blender refuses to make a table of its colour management while it draws (as
        # AttributeError): the sidebar preview makes the scene's from a timer its panel, which
        # holds this menu, asks for (preview.icon_id); until then the entries show no thumbnails.
        try:
            table = view_transform.table(context.scene)
        except (AttributeError, *view_transform.ERRORS):
            table = None
        shape = context.scene.matcap_creator.preview_shape
        shown = presets.thumbnails(paths, shape, table) if table is not None else dict.fromkeys(paths)
        grid = self.layout.grid_flow(columns=3, even_columns=True, even_rows=True)
        for path in paths:
            cell = grid.column(align=True)
            cell.template_icon(icon_value=shown[path].icon_id if shown[path] else 0, scale=presets.THUMBNAIL_SCALE)
            cell.operator(self.preset_operator, text=presets.preset_name(path), translate=False).filepath = path


classes = (MATCAP_MT_presets,)

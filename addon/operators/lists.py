"""Add, remove, duplicate, move and clear items of the recipe's lists (lights, painted shapes)."""

import bpy

from ..blender import bake_service, changes
from .base import SceneOperator

# Which list an operator acts on: (the owner's path from the scene settings, the owner's
# collection property, the owner's active-index property).
LISTS = {
    "LIGHTS": ((), "lights", "active_light"),
    "SHAPES": (("painting",), "shapes", "active_shape"),
}
_LIST_ITEMS = [("LIGHTS", "Lights", ""), ("SHAPES", "Shapes", "")]
# Clear All asks first when the list holds more items than this.
CONFIRM_CLEAR_OVER = 3


def _copy(source, target) -> None:
    for prop in source.bl_rna.properties:
        if prop.identifier != "rna_type" and not prop.is_readonly:
            setattr(target, prop.identifier, getattr(source, prop.identifier))


class MATCAP_OT_list_edit(SceneOperator, bpy.types.Operator):
    """Edit a list of the matcap recipe"""

    bl_idname = "matcap.list_edit"
    bl_label = "Edit List"
    bl_options = {"REGISTER", "UNDO"}

    list: bpy.props.EnumProperty(items=_LIST_ITEMS)
    action: bpy.props.EnumProperty(items=[
        ("ADD", "Add", "Add an item"),
        ("REMOVE", "Remove", "Remove the active item"),
        ("DUPLICATE", "Duplicate", "Duplicate the active item"),
        ("UP", "Move Up", "Move the active item up"),
        ("DOWN", "Move Down", "Move the active item down"),
        ("CLEAR", "Clear All", "Remove every item"),
    ])

    @classmethod
    def description(cls, context, properties):
        return f"{properties.action.title()} ({properties.list.lower()})"

    def _owner(self, context):
        """(the settings holding the list, the list, the name of its active-index property)."""
        owner_path, collection, index_name = LISTS[self.list]
        index_owner = bake_service.settings_of(context.scene)
        for name in owner_path:
            index_owner = getattr(index_owner, name)
        return index_owner, getattr(index_owner, collection), index_name

    def invoke(self, context, event):
        count = len(self._owner(context)[1])
        if self.action == "CLEAR" and count > CONFIRM_CLEAR_OVER:
            message = f"Remove all {count} {self.list.lower()}?"
            return context.window_manager.invoke_confirm(self, event, message=message)
        return self.execute(context)

    def execute(self, context):
        changes.notify()
        index_owner, items, index_name = self._owner(context)
        active = getattr(index_owner, index_name)
        if self.action == "CLEAR":
            if not items:
                self.report({"WARNING"}, "Nothing to clear")
                return {"CANCELLED"}
            items.clear()
            setattr(index_owner, index_name, 0)
            return {"FINISHED"}
        if self.action == "ADD":
            items.add()
            setattr(index_owner, index_name, len(items) - 1)
            return {"FINISHED"}
        if not 0 <= active < len(items):
            self.report({"WARNING"}, "Nothing selected")
            return {"CANCELLED"}
        if self.action == "REMOVE":
            items.remove(active)
            setattr(index_owner, index_name, min(active, len(items) - 1))
        elif self.action == "DUPLICATE":
            _copy(items[active], items.add())
            items.move(len(items) - 1, active + 1)
            setattr(index_owner, index_name, active + 1)
        else:
            target = active - 1 if self.action == "UP" else active + 1
            if not 0 <= target < len(items):
                return {"CANCELLED"}
            items.move(active, target)
            setattr(index_owner, index_name, target)
        return {"FINISHED"}


classes = (MATCAP_OT_list_edit,)

"""The add-on's logic without Blender: it imports neither bpy nor Blender's other modules
(mathutils, bmesh, bpy_extras, bl_*), only itself, the standard library, numpy and
matcap_native, so that it runs and is tested in plain Python (tests/test_addon_layout.py)."""

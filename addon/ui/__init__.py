"""Panels, menus and lists: what the add-on draws. Each module's `classes` are registered in
the order of `classes` here."""

from . import lists, panels, presets

classes = (*lists.classes, *presets.classes, *panels.classes)

"""The `matcap_creator` command of `blender --command` (`batch.execute`, registered by the
add-on's `register`)."""

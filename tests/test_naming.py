"""Versioned studio-light names (pure logic, no bpy needed)."""

import pathlib

import bpy
import pytest


@pytest.fixture
def naming(addon):
    return addon.naming


def test_slug_is_file_name_safe(naming):
    assert naming.slug("My Clay Matcap!") == "my_clay_matcap"
    assert naming.slug("../../etc/passwd") == "etc_passwd"
    assert naming.slug("   ") == "matcap"
    assert len(naming.slug("x" * 500)) <= 48


def test_versions_count_up_past_existing_names_and_the_floor(naming):
    names = ["mcc_clay_v001.exr", "mcc_clay_v007.exr", "mcc_clay2_v050.exr", "basic_1.exr", "mcc_clay_vx.exr"]
    assert naming.next_file_name("clay", names) == "mcc_clay_v008.exr"
    assert naming.next_file_name("clay", names, floor=12) == "mcc_clay_v013.exr"
    assert naming.next_file_name("new", names) == "mcc_new_v001.exr"
    assert naming.versions_of("clay", names) == ["mcc_clay_v001.exr", "mcc_clay_v007.exr"]
    assert naming.parse("mcc_clay_v1000.exr") == ("clay", 1000)
    assert naming.parse("clay_v001.exr") is None


def test_generated_names_sort_after_blenders_own(naming):
    bundled_dir = pathlib.Path(bpy.utils.system_resource("DATAFILES", path="studiolights/matcap"))
    bundled = sorted((p.name for p in bundled_dir.iterdir()), key=str.lower)
    assert bundled, "the bpy wheel ships its matcaps"
    for name in ("a", "0", "_", "AAA", "basic"):
        generated = naming.next_file_name(naming.slug(name), [])
        assert generated.lower() > bundled[0].lower(), generated

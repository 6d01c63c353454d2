"""Versioned studio-light names (pure logic, no bpy needed)."""

import pathlib

import bpy
import pytest


@pytest.fixture
def naming(addon):
    return addon.core.naming


def test_slug_is_file_name_safe(naming):
    assert naming.slug("My Clay Matcap!") == "my_clay_matcap"
    assert naming.slug("../../etc/passwd") == "etc_passwd"
    assert naming.slug("   ") == "matcap"
    assert len(naming.slug("x" * 500)) <= 48


def test_versions_count_up_per_owner_past_existing_names_and_the_floor(naming):
    names = ["mcc_clay_a1b2c3d4_v001.exr", "mcc_clay_a1b2c3d4_v007.exr", "mcc_clay_ffffffff_v050.exr",
             "mcc_renamed_a1b2c3d4_v009.exr", "basic_1.exr", "mcc_clay_a1b2c3d4_vx.exr", "mcc_clay_v003.exr"]
    assert naming.next_file_name("clay", "a1b2c3d4", names) == "mcc_clay_a1b2c3d4_v010.exr", "renames keep counting"
    assert naming.next_file_name("clay", "a1b2c3d4", names, floor=12) == "mcc_clay_a1b2c3d4_v013.exr"
    assert naming.next_file_name("new", "000000aa", names) == "mcc_new_000000aa_v001.exr"
    assert naming.versions_of("a1b2c3d4", names) == ["mcc_clay_a1b2c3d4_v001.exr", "mcc_clay_a1b2c3d4_v007.exr",
                                                  "mcc_renamed_a1b2c3d4_v009.exr"]
    assert naming.parse("mcc_my_clay_0a0b0c0d_v1000.exr") == ("my_clay", "0a0b0c0d", 1000)
    assert naming.parse("mcc_a_12345678_0a0b0c0d_v002.exr") == ("a_12345678", "0a0b0c0d", 2), "owner and version anchor the end"
    assert naming.parse("mcc_clay_a1b2c3_v001.exr") is None, "owners have 8 hex digits"
    for foreign in ("clay_v001.exr", "mcc_clay_v001.exr", "mcc_clay_ABCDEF01_v001.exr", "mcc_clay_a1b2c3d4_v001.png"):
        assert naming.parse(foreign) is None, foreign


def test_only_the_owners_unreferenced_versions_are_removable(naming):
    names = ["mcc_a_11111111_v001.exr", "mcc_a_11111111_v002.exr", "mcc_b_11111111_v003.exr", "mcc_a_22222222_v001.exr",
             "mcc_a_v001.exr"]
    assert naming.removable("11111111", names, keep={"mcc_b_11111111_v003.exr"}, protected=set()) == [
        "mcc_a_11111111_v001.exr", "mcc_a_11111111_v002.exr"]
    assert naming.removable("11111111", names, keep={"mcc_b_11111111_v003.exr"},
                            protected={"mcc_a_11111111_v001.exr"}) == ["mcc_a_11111111_v002.exr"]
    assert naming.removable("33333333", names, keep=(), protected=()) == []


def test_an_owner_id_belongs_to_the_file_it_was_issued_for(naming):
    here, session = "/p/a.blend", "s1"
    assert naming.owns("abc123", here, "s0", here, session)
    assert not naming.owns("abc123", here, "s0", "/p/copy.blend", session), "Save As or a copy: a new owner"
    assert naming.owns("abc123", "", session, "", session), "unsaved, this session"
    assert not naming.owns("abc123", "", "s0", "", session), "a saved startup file, in a later session"
    assert not naming.owns("", "", session, "", session)
    assert naming.owner_of_file("/x/clay.json") == naming.owner_of_file("/x/clay.json") != naming.owner_of_file("/y/clay.json")
    assert len({naming.new_owner() for _ in range(100)}) == 100


def test_generated_names_sort_after_blenders_own(naming):
    bundled_dir = pathlib.Path(bpy.utils.system_resource("DATAFILES", path="studiolights/matcap"))
    bundled = sorted((p.name for p in bundled_dir.iterdir()), key=str.lower)
    assert bundled, "the bpy wheel ships its matcaps"
    for name in ("a", "0", "_", "AAA", "basic"):
        generated = naming.next_file_name(naming.slug(name), "00000000", [])
        assert generated.lower() > bundled[0].lower(), generated

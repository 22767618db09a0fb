"""The Indonesian interface: labels, tooltips, reports and error messages come out in Indonesian (id_ID)."""
import pytest

bpy = pytest.importorskip("bpy")

from addon.ui import i18n, operators, panel, prefs, props  # noqa: E402
from conftest import make_test_face  # noqa: E402


@pytest.fixture
def indonesian(ui_registered):
    view = bpy.context.preferences.view
    try:           # a Blender built with international support switches its own interface language
        view.language = "id_ID"
        view.use_translate_interface = view.use_translate_tooltips = view.use_translate_reports = True
        real = True
    except TypeError:   # the bpy module from PyPI has no languages: Lafal's own switch
        real = False
        i18n.set_locale_override("id_ID")
    yield real
    i18n.set_locale_override(None)
    if real:
        view.language = "DEFAULT"


def _texts():
    """Every label and tooltip of Lafal's own classes (operators, panels, properties, enum items)."""
    out = set()
    for cls in operators.classes + panel.classes + props.classes + prefs.classes:
        if getattr(cls, "bl_label", None):
            out.add(cls.bl_label)
        if issubclass(cls, bpy.types.Operator) and cls.__doc__:
            out.add(cls.__doc__.strip())
        own = set(getattr(cls, "__annotations__", {}))      # the properties Lafal defines (not Blender's)
        rna = cls.bl_rna
        if issubclass(cls, bpy.types.Operator):               # an operator's properties live on its RNA type
            mod, name = cls.bl_idname.split(".")
            rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
        for p in rna.properties:
            if p.identifier not in own:
                continue
            out.update(t for t in (p.name, p.description) if t)
            for item in getattr(p, "enum_items", ()):
                out.update(t for t in (item.name, item.description) if t)
    return out


def test_every_label_and_tooltip_has_an_indonesian_translation(indonesian):
    table = {msgid for (_, msgid) in i18n.table("id_ID")}
    missing = sorted(t for t in _texts() if t not in table and not t.startswith(("Rig preset ", "FACS names")))
    assert not missing, missing


def test_panel_label_operator_report_and_error_in_indonesian(indonesian, capfd):
    assert i18n.iface("Lafal Lip Sync") == "Sinkronisasi Bibir Lafal"
    assert i18n.iface("Generate Lip Sync", "Operator") == "Buat Sinkronisasi Bibir"
    if indonesian:
        assert bpy.app.translations.pgettext_iface("Lafal Lip Sync") == "Sinkronisasi Bibir Lafal"
    # registered with Blender's translation system for builds that have languages
    assert i18n.blender_dict()["id_ID"][("*", "Lafal Lip Sync")] == "Sinkronisasi Bibir Lafal"
    make_test_face()
    bpy.context.scene.lafal.guide_voice = False
    assert bpy.ops.lafal.generate(text="apa kabar", line_id="1") == {"FINISHED"}
    out = capfd.readouterr()
    assert "Lafal: 1 baris," in out.out + out.err and "kunci pada TestFace" in out.out + out.err
    with pytest.raises(RuntimeError, match="Belum ada teks dialog"):
        bpy.ops.lafal.generate(text="")
    with pytest.raises(RuntimeError, match="Tidak ada objek bernama 'Siapa' di file ini"):
        bpy.ops.lafal.generate(text="apa", target="Siapa")


def test_an_error_sentence_with_values_is_matched_to_its_template(indonesian):
    msg = "The mesh 'Plain' has no shape keys to animate; add Lafal's face or a rig with mouth shape keys."
    assert i18n.tr(msg) == ("Mesh 'Plain' tidak memiliki shape key untuk dianimasikan; tambahkan wajah Lafal atau "
                            "rig dengan shape key mulut.")
    assert i18n.tr("Something Lafal has no translation for.") == "Something Lafal has no translation for."


def test_english_stays_english_without_the_language(ui_registered):
    assert i18n.locale() is None
    assert i18n.fmt("Lafal: cleared {n} line(s) from {name}.", n=2, name="Siti") == "Lafal: cleared 2 line(s) from Siti."


def test_a_linked_face_refusal_comes_out_in_indonesian(indonesian):
    msg = ("The face 'Siti' is linked from //cast.blend and cannot be animated in this file; make a library "
           "override (Object > Library Override > Make) and generate again.")
    assert i18n.tr(msg).startswith("Wajah 'Siti' ditautkan dari //cast.blend dan tidak dapat dianimasikan")


def test_a_removed_stale_lines_report_comes_out_in_indonesian(indonesian):
    got = i18n.tr("Lafal: removed 3 line(s) no longer in the script (sc.3, sc.4, sc.5).")
    assert got == "Lafal: 3 baris yang sudah tidak ada di naskah dihapus (sc.3, sc.4, sc.5)."
    assert i18n.tr("Lafal could not take the run back completely (disk full); the scene may be partly changed.") \
        .startswith("Lafal tidak dapat membatalkan")

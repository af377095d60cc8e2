"""The module's build identifier is the hash of the sources it was built from (tools/build_id.py)."""

import importlib.util
import shutil
from pathlib import Path

import depict_native as dn

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("build_id", ROOT / "tools" / "build_id.py")
build_id = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_id)


def test_the_module_carries_the_identifier_of_these_sources():
    assert dn.__build_id__ == build_id.compute(ROOT / "native")


def test_any_change_to_a_source_changes_the_identifier(tmp_path):
    native = tmp_path / "native"
    for part in ("include", "python"):
        (native / part).mkdir(parents=True)
    (native / "CMakeLists.txt").write_text("project(x)\n")
    header = native / "include" / "a.h"
    header.write_text("int f();\n")
    (native / "python" / "__pycache__").mkdir()
    before = build_id.compute(native)
    (native / "python" / "__pycache__" / "x.pyc").write_bytes(b"cache")  # not a source
    assert build_id.compute(native) == before
    header.write_text("int f(int);\n")
    assert build_id.compute(native) != before
    header.write_text("int f();\n")
    assert build_id.compute(native) == before
    shutil.move(header, native / "include" / "b.h")  # same bytes, another file
    assert build_id.compute(native) != before
    assert len(before) == 16 and int(before, 16) >= 0

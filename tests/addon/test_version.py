"""One version everywhere: pyproject.toml (the wheel), bl_info, the manifest, version.py."""

import ast
import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ADDON = ROOT / "addon" / "depict"


def bl_info():
    # Blender reads bl_info without running the module; so does this test.
    tree = ast.parse((ADDON / "__init__.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == "bl_info":
            return ast.literal_eval(node.value)
    raise AssertionError("no bl_info literal in __init__.py")


def test_versions_agree():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    version_py = re.search(r'^VERSION = "([^"]+)"', (ADDON / "version.py").read_text(), re.M).group(1)
    assert manifest["version"] == project
    assert version_py == project
    assert ".".join(map(str, bl_info()["version"])) == project


def test_manifest_wheel_is_this_version_for_cpython_311():
    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    assert manifest["schema_version"] == "1.0.0"
    assert manifest["id"] == "depict"
    assert manifest["blender_version_min"] == "4.2.0"
    assert manifest["platforms"] == ["linux-x64"]
    assert manifest["wheels"] == [f"./wheels/depict_native-{manifest['version']}-cp311-cp311-linux_x86_64.whl"]
    # Blender ships NumPy: the package must not bundle it.
    assert not any("numpy" in wheel.lower() for wheel in manifest["wheels"])


def test_legacy_addon_targets_blender_3_4():
    info = bl_info()
    assert info["blender"] == (3, 4, 0)
    assert info["name"] == "Depict"

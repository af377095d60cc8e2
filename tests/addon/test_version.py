"""One version everywhere: pyproject.toml (the wheel), bl_info, the manifest, version.py."""

import ast
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ADDON = ROOT / "addon" / "depict"
sys.path.insert(0, str(ROOT / "tools"))
import package_extension  # noqa: E402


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


def test_manifest_leaves_the_wheels_to_the_packager():
    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    assert manifest["schema_version"] == "1.0.0"
    assert manifest["id"] == "depict"
    assert manifest["blender_version_min"] == "4.2.0"
    assert manifest["platforms"] == ["linux-x64"]
    # tools/package_extension.py lists the wheels it built in the package's copy.
    assert "wheels" not in manifest


def test_the_packaged_manifest_lists_one_wheel_per_blender_python():
    text = (ADDON / "blender_manifest.toml").read_text()
    names = [f"depict_native-0.1.0-{tag}-{tag}-manylinux_2_34_x86_64.whl" for tag in ("cp311", "cp313")]
    packaged = tomllib.loads(package_extension.with_wheels(text, names))
    assert packaged["wheels"] == [f"./wheels/{name}" for name in names]
    assert {k: v for k, v in packaged.items() if k != "wheels"} == tomllib.loads(text)
    # Listed again, the old list is replaced, not repeated.
    again = tomllib.loads(package_extension.with_wheels(package_extension.with_wheels(text, names), names[:1]))
    assert again["wheels"] == [f"./wheels/{names[0]}"]
    # Blender ships NumPy: the package must not bundle it.
    assert not any("numpy" in wheel.lower() for wheel in packaged["wheels"])
    assert package_extension.BLENDER_PYTHONS.keys() == {"cp311", "cp313"}


def test_legacy_addon_targets_blender_3_4():
    info = bl_info()
    assert info["blender"] == (3, 4, 0)
    assert info["name"] == "Depict"

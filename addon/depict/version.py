# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's version, and the native core version it was built against.

Kept in step with bl_info, blender_manifest.toml and pyproject.toml (the
native wheel's version); tests/addon/test_version.py checks that they agree.
"""

VERSION = "0.1.0"

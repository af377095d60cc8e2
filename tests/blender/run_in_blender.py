"""Run the pytest suite in tests/blender inside Blender; exit with pytest's code.

Blender binary (legacy add-on from BLENDER_USER_SCRIPTS):
    blender --background --factory-startup --python-exit-code 1 \
        --python tests/blender/run_in_blender.py -- [pytest arguments]
bpy module (the venv's Python; DEPICT_EXTENSION_ZIP=<zip> installs the
add-on as an extension instead):
    .venv/bin/python tests/blender/run_in_blender.py [pytest arguments]

Under the bpy module, Blender's user folders are pointed at a fresh
temporary folder before bpy is imported, so the run neither reads nor
changes the real user configuration and starts from factory settings.
"""

import os
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def pytest_arguments():
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1:]
    return [] if "bpy" in sys.modules else sys.argv[1:]


def main():
    arguments = pytest_arguments()
    user = None
    if "bpy" not in sys.modules:
        # The bpy module reads these when it is imported, in conftest.py.
        user = tempfile.mkdtemp(prefix="depict-bpy-user-")
        os.environ["BLENDER_USER_RESOURCES"] = user
        os.environ.setdefault("BLENDER_USER_SCRIPTS", os.path.join(user, "scripts"))
    import pytest

    code = pytest.main(["-p", "no:cacheprovider", "--rootdir", str(HERE), str(HERE), *arguments])
    sys.stdout.flush()
    if user is not None:
        shutil.rmtree(user, ignore_errors=True)
    sys.exit(int(code))


main()

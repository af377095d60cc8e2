# Python-side tests, all registered with CTest so that one `ctest` runs
# everything. Native GoogleTest cases are registered in native/CMakeLists.txt.
#
#   tests/native/   pytest on depict_native, in the build's Python
#   tests/blender/  pytest inside Blender 3.4 (binary) and inside bpy (PyPI)
#   tests/gui/      a real Blender window under Xvfb, driven by simulated events

set(DEPICT_PYTHONPATH "${PROJECT_BINARY_DIR}/python")

add_test(NAME python.bindings
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/native)
set_tests_properties(python.bindings PROPERTIES
  ENVIRONMENT "PYTHONPATH=${DEPICT_PYTHONPATH}" LABELS python)

# Pure add-on modules (no bpy), in the build's Python.
add_test(NAME addon.pure
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/addon)
set_tests_properties(addon.pure PROPERTIES
  ENVIRONMENT "PYTHONPATH=${DEPICT_PYTHONPATH}" LABELS "python;addon")

# Debian's Blender 3.4, headless: the staged legacy add-on (target
# depict_addon, addon/CMakeLists.txt) through BLENDER_USER_SCRIPTS.
find_program(BLENDER_EXECUTABLE blender REQUIRED)
add_test(NAME blender34.headless
  COMMAND ${BLENDER_EXECUTABLE} --background --factory-startup --python-exit-code 1
    --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_in_blender.py -- -q)
set_tests_properties(blender34.headless PROPERTIES
  ENVIRONMENT "BLENDER_USER_SCRIPTS=${DEPICT_BLENDER_USER_SCRIPTS}" LABELS blender TIMEOUT 300)

# The extension package: native wheel + add-on zip, built and validated
# with Blender's own extension tool. The wheel packs the module this build
# made (--native-from): building it through pip/scikit-build-core compiles
# the whole native core a second time, which took 2 to 14 minutes on this
# 2-core machine; that path is the target depict_extension.
add_test(NAME addon.package_extension
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/package_extension.py
    --build-dir ${PROJECT_BINARY_DIR} --output ${DEPICT_EXTENSION_ZIP}
    --native-from ${PROJECT_BINARY_DIR}/python/depict_native)
set_tests_properties(addon.package_extension PROPERTIES
  FIXTURES_SETUP depict_extension LABELS addon TIMEOUT 300)

# The bpy module (PyPI), headless: installs that zip as an extension into a
# temporary user folder, so the manifest and the bundled wheel are what runs.
add_test(NAME bpy.headless
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_in_blender.py -q)
set_tests_properties(bpy.headless PROPERTIES
  ENVIRONMENT "DEPICT_EXTENSION_ZIP=${DEPICT_EXTENSION_ZIP}"
  FIXTURES_REQUIRED depict_extension LABELS blender TIMEOUT 300)

# The two packages a user downloads (issue 7), each installed into a clean
# profile (tests/packages/run_clean_profile.sh: an empty
# BLENDER_USER_RESOURCES) the way Blender's preferences install them, then
# used: the legacy add-on zip in Debian's Blender 3.4, the extension zip in
# the bpy module (tests/packages/install_smoke.py).
set(DEPICT_LEGACY_ZIP "${PROJECT_BINARY_DIR}/dist/depict-${PROJECT_VERSION}-legacy.zip")
add_test(NAME addon.package_legacy
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/package_legacy_addon.py
    --staged ${DEPICT_ADDON_STAGE} --output ${DEPICT_LEGACY_ZIP})
set_tests_properties(addon.package_legacy PROPERTIES
  REQUIRED_FILES "${DEPICT_ADDON_STAGE}/__init__.py" FIXTURES_SETUP depict_legacy_zip LABELS addon)
add_test(NAME blender34.install_legacy_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packages/run_clean_profile.sh ${BLENDER_EXECUTABLE}
    --background --factory-startup --python-exit-code 1
    --python ${CMAKE_CURRENT_SOURCE_DIR}/packages/install_smoke.py -- --legacy-zip ${DEPICT_LEGACY_ZIP})
set_tests_properties(blender34.install_legacy_package PROPERTIES
  FIXTURES_REQUIRED depict_legacy_zip LABELS "blender;addon" TIMEOUT 300)
add_test(NAME bpy.install_extension_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packages/run_clean_profile.sh ${Python_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/packages/install_smoke.py --extension-zip ${DEPICT_EXTENSION_ZIP})
set_tests_properties(bpy.install_extension_package PROPERTIES
  FIXTURES_REQUIRED depict_extension LABELS "blender;addon" TIMEOUT 300)

# Debian's Blender 3.4 as a real window under Xvfb, driven by simulated
# events (tests/gui/run_gui_test.sh: fresh empty user resources per run,
# the staged add-on as user scripts). Screenshots land in build/gui/.
# PROCESSORS 2: software GL redraws are CPU-bound; on a 2-core machine this
# keeps the test from sharing them, so its duration stays predictable.
find_program(XVFB_RUN_EXECUTABLE xvfb-run REQUIRED)
# One test per script: tests/gui/test_<name>.py becomes gui.blender34.<name>.
file(GLOB depict_gui_scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/test_*.py)
set(depict_gui_tests)
foreach(script IN LISTS depict_gui_scripts)
  get_filename_component(name "${script}" NAME_WE)
  string(REGEX REPLACE "^test_" "" name "${name}")
  add_test(NAME gui.blender34.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui/run_gui_test.sh ${BLENDER_EXECUTABLE}
      ${DEPICT_BLENDER_USER_SCRIPTS} ${PROJECT_BINARY_DIR}/gui ${script})
  set_tests_properties(gui.blender34.${name} PROPERTIES
    REQUIRED_FILES "${DEPICT_ADDON_STAGE}/__init__.py" LABELS gui TIMEOUT 300 PROCESSORS 2)
  list(APPEND depict_gui_tests gui.blender34.${name})
endforeach()

# The main job's script (the thesis's whole workflow on the bundled samples),
# small and fast, on the staged add-on (the full tools/main_job.sh also
# installs into the real user folder); then its outputs are checked
# (tests/workflow/check_demo.py: glTF, renders, the .blend's tool state).
add_test(NAME blender34.main_job
  COMMAND ${BLENDER_EXECUTABLE} --background --factory-startup --python-exit-code 1
    --python ${PROJECT_SOURCE_DIR}/blender_scripts/main_job.py --
    --output ${PROJECT_BINARY_DIR}/main_job_test --samples 2 --resolution 200 --bake-resolution 128)
set_tests_properties(blender34.main_job PROPERTIES
  ENVIRONMENT "BLENDER_USER_SCRIPTS=${DEPICT_BLENDER_USER_SCRIPTS}" FIXTURES_SETUP depict_demo
  LABELS blender TIMEOUT 300)
add_test(NAME blender34.main_job_outputs
  COMMAND ${BLENDER_EXECUTABLE} --background --factory-startup --python-exit-code 1
    --python ${CMAKE_CURRENT_SOURCE_DIR}/workflow/check_demo.py -- ${PROJECT_BINARY_DIR}/main_job_test)
set_tests_properties(blender34.main_job_outputs PROPERTIES
  ENVIRONMENT "BLENDER_USER_SCRIPTS=${DEPICT_BLENDER_USER_SCRIPTS}" FIXTURES_REQUIRED depict_demo
  LABELS blender TIMEOUT 300)

# Debian's Blender embeds the system libpython but finds its prefix through
# the first python3.11 on PATH. A pyenv or venv python3.11 there (pyenv's
# cmake/ctest shims put one first) gives it a prefix without Debian's NumPy
# and pytest. Putting /usr/bin first makes it the system Python again.
set_property(TEST blender34.headless blender34.main_job blender34.main_job_outputs ${depict_gui_tests}
  APPEND PROPERTY ENVIRONMENT_MODIFICATION "PATH=path_list_prepend:/usr/bin")

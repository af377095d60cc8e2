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

# The Blender releases tested through PyPI's bpy module: the project venv's
# and each of .venv-bpy/<release> (tools/install_deps.sh). Each needs the
# native module built for its CPython (DEPICT_EXTRA_PYTHONS).
set(_describe_bpy "import importlib.metadata as m, importlib.util as u, sys\nprint(m.version('bpy'))\nprint('cp%d%d' % sys.version_info[:2])\nprint(u.find_spec('bpy').origin)")
file(GLOB _release_pythons "${PROJECT_SOURCE_DIR}/.venv-bpy/*/bin/python")
set(depict_bpy_releases)
set(depict_native_modules "${PROJECT_BINARY_DIR}/python/depict_native")
foreach(tag IN LISTS DEPICT_EXTRA_PYTHON_TAGS)
  list(APPEND depict_native_modules "${PROJECT_BINARY_DIR}/python-${tag}/depict_native")
endforeach()
depict_python_lines("${Python_EXECUTABLE}" "import sys; print('cp%d%d' % sys.version_info[:2])" _build_tag
  "${Python_EXECUTABLE} does not run")
list(PREPEND _release_pythons "${Python_EXECUTABLE}")
foreach(interpreter IN LISTS _release_pythons)
  depict_python_lines("${interpreter}" "${_describe_bpy}" _description
    "${interpreter} has no bpy module: run tools/install_deps.sh")
  list(GET _description 0 _version)
  list(GET _description 1 _tag)
  list(GET _description 2 _module)
  string(REGEX MATCH "^[0-9]+\\.[0-9]+" _release "${_version}")
  if(NOT _tag STREQUAL _build_tag AND NOT _tag IN_LIST DEPICT_EXTRA_PYTHON_TAGS)
    message(FATAL_ERROR "bpy ${_version} runs ${_tag}, but no native module is built for it: "
      "configure with -DDEPICT_EXTRA_PYTHONS=${interpreter}")
  endif()
  list(APPEND depict_bpy_releases ${_release})
  set(depict_bpy_python_${_release} "${interpreter}")
  set(depict_bpy_tag_${_release} "${_tag}")
  set(depict_bpy_module_${_release} "${_module}")
endforeach()
list(SORT depict_bpy_releases COMPARE NATURAL)
list(GET depict_bpy_releases -1 depict_newest_bpy)

# The extension package: one self-contained native wheel per CPython
# (tools/native_wheels.py: auditwheel grafts the libraries) + the add-on,
# built and validated with Blender's own extension tool. The wheels pack
# the modules this build made (--native-from): building them through
# pip/scikit-build-core compiles the whole native core once more per
# Python; that path is the target depict_extension.
add_test(NAME addon.package_extension
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/package_extension.py
    --build-dir ${PROJECT_BINARY_DIR} --output ${DEPICT_EXTENSION_ZIP}
    --native-from ${depict_native_modules})
set_tests_properties(addon.package_extension PROPERTIES
  FIXTURES_SETUP depict_extension LABELS addon TIMEOUT 600)

# The newest bpy module, headless, runs the whole suite: it installs that
# zip as an extension into a temporary user folder, so the manifest and the
# bundled wheel for its Python are what runs.
add_test(NAME bpy.headless
  COMMAND ${depict_bpy_python_${depict_newest_bpy}} ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_in_blender.py -q)
set_tests_properties(bpy.headless PROPERTIES
  ENVIRONMENT "DEPICT_EXTENSION_ZIP=${DEPICT_EXTENSION_ZIP}"
  FIXTURES_REQUIRED depict_extension LABELS blender TIMEOUT 600)

# The bindings' tests once more on the other CPythons' modules, each in the
# newest bpy venv of that Python (NumPy 2 there).
foreach(tag IN LISTS DEPICT_EXTRA_PYTHON_TAGS)
  foreach(release IN LISTS depict_bpy_releases)
    if(depict_bpy_tag_${release} STREQUAL tag)
      set(_bindings_python "${depict_bpy_python_${release}}")
    endif()
  endforeach()
  if(_bindings_python)
    add_test(NAME python.bindings.${tag}
      COMMAND ${_bindings_python} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/native)
    set_tests_properties(python.bindings.${tag} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python-${tag}" LABELS python)
  endif()
  unset(_bindings_python)
endforeach()

# The two packages a user downloads, each installed the way Blender's
# preferences install them into a clean profile (tests/packages/
# run_clean_profile.sh: an empty BLENDER_USER_RESOURCES) on a system where
# the libraries the build links cannot be loaded (tests/packages/
# without_build_libraries.py: /dev/null mounted over them in a private
# mount namespace), then used (tests/packages/install_smoke.py): the legacy
# add-on zip in Debian's Blender 3.4, the extension zip in every bpy.
set(depict_without_build_libraries ${Python_EXECUTABLE}
  ${CMAKE_CURRENT_SOURCE_DIR}/packages/without_build_libraries.py)
set(DEPICT_LEGACY_ZIP "${PROJECT_BINARY_DIR}/dist/depict-${PROJECT_VERSION}-legacy.zip")
add_test(NAME addon.package_legacy
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/package_legacy_addon.py
    --staged ${DEPICT_ADDON_STAGE} --output ${DEPICT_LEGACY_ZIP})
set_tests_properties(addon.package_legacy PROPERTIES
  REQUIRED_FILES "${DEPICT_ADDON_STAGE}/__init__.py" FIXTURES_SETUP depict_legacy_zip LABELS addon TIMEOUT 600)
add_test(NAME blender34.install_legacy_package
  COMMAND ${depict_without_build_libraries} --modules ${depict_native_modules} --host ${BLENDER_EXECUTABLE} --
    ${CMAKE_CURRENT_SOURCE_DIR}/packages/run_clean_profile.sh ${BLENDER_EXECUTABLE}
    --background --factory-startup --python-exit-code 1
    --python ${CMAKE_CURRENT_SOURCE_DIR}/packages/install_smoke.py -- --legacy-zip ${DEPICT_LEGACY_ZIP})
set_tests_properties(blender34.install_legacy_package PROPERTIES
  FIXTURES_REQUIRED depict_legacy_zip LABELS "blender;addon" TIMEOUT 300)
foreach(release IN LISTS depict_bpy_releases)
  add_test(NAME bpy${release}.install_extension_package
    COMMAND ${depict_without_build_libraries} --modules ${depict_native_modules}
      --host ${depict_bpy_python_${release}} --host ${depict_bpy_module_${release}} --
      ${CMAKE_CURRENT_SOURCE_DIR}/packages/run_clean_profile.sh ${depict_bpy_python_${release}}
      ${CMAKE_CURRENT_SOURCE_DIR}/packages/install_smoke.py --extension-zip ${DEPICT_EXTENSION_ZIP})
  set_tests_properties(bpy${release}.install_extension_package PROPERTIES
    FIXTURES_REQUIRED depict_extension LABELS "blender;addon" TIMEOUT 300)
endforeach()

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

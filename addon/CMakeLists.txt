# Stages the Blender add-on from addon/depict and the built native module:
#   build/addon/depict                      legacy add-on, native module in _vendor/
#   build/blender_user/scripts/addons/depict  symlink to it, for BLENDER_USER_SCRIPTS
# Part of the default build, redone whenever an add-on source or the module
# changes. The extension package (wheel + zip) is the separate, slower
# target depict_extension, also run by CTest (tests/CMakeLists.txt).

set(DEPICT_ADDON_STAGE "${PROJECT_BINARY_DIR}/addon/depict" CACHE INTERNAL "")
set(DEPICT_BLENDER_USER_SCRIPTS "${PROJECT_BINARY_DIR}/blender_user/scripts" CACHE INTERNAL "")

file(GLOB_RECURSE depict_addon_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/depict/*.py ${CMAKE_CURRENT_SOURCE_DIR}/depict/*.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/depict/icons/*.dat)
set(_stamp "${PROJECT_BINARY_DIR}/addon/depict.stamp")
add_custom_command(OUTPUT "${_stamp}"
  COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tools/stage_addon.py"
    --source "${CMAKE_CURRENT_SOURCE_DIR}/depict"
    --native "${PROJECT_BINARY_DIR}/python/depict_native"
    --output "${DEPICT_ADDON_STAGE}"
    --user-scripts "${DEPICT_BLENDER_USER_SCRIPTS}"
    --stamp "${_stamp}"
  DEPENDS ${depict_addon_sources} _core
    "${PROJECT_BINARY_DIR}/python/depict_native/__init__.py"
    "${PROJECT_SOURCE_DIR}/tools/stage_addon.py" "${PROJECT_SOURCE_DIR}/tools/build_id.py"
  COMMENT "Staging the Depict add-on in ${DEPICT_ADDON_STAGE}"
  VERBATIM)
add_custom_target(depict_addon ALL DEPENDS "${_stamp}")

set(DEPICT_EXTENSION_ZIP "${PROJECT_BINARY_DIR}/dist/depict-${PROJECT_VERSION}.zip" CACHE INTERNAL "")
add_custom_target(depict_extension
  COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tools/package_extension.py"
    --build-dir "${PROJECT_BINARY_DIR}" --output "${DEPICT_EXTENSION_ZIP}"
    --pythons "${Python_EXECUTABLE}" ${DEPICT_EXTRA_PYTHONS}
  COMMENT "Building the native wheels (one per CPython, with pip) and the Depict extension package"
  USES_TERMINAL
  VERBATIM)

# The legacy add-on zip for Blender 3.x (the staged add-on, its native module
# made self-contained): build/dist/depict-<version>-legacy-<python>-<platform>.zip.
add_custom_target(depict_legacy_package
  COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tools/package_legacy_addon.py"
    --staged "${DEPICT_ADDON_STAGE}"
  DEPENDS depict_addon
  COMMENT "Building the Depict legacy add-on zip"
  VERBATIM)

# The Blender addon.
#   addon    its bpy-free modules in plain Python (no Blender)
#   blender  headless Blender (3.4 binary, bpy wheels 4.2 / 4.5 / 5.0): install the zip as that
#            version installs add-ons, Analyze / Prefilter / Apply, render and compare
set(_addon_src ${PROJECT_SOURCE_DIR}/addon)
# IBL_ADDON_ZIP comes from addon/CMakeLists.txt, IBL_BLENDER_DATA_DIR from tests/core.

# The lobes' facts come from the native library (lobes.py), so the built one is named.
add_test(NAME addon_logic
         COMMAND ${CMAKE_COMMAND} -E env IBL_C_LIBRARY=$<TARGET_FILE:ibl_c>
                 ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_logic.py ${_addon_src})
set_tests_properties(addon_logic PROPERTIES LABELS "addon" TIMEOUT 60)

set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/test_blender_addon.py)

# The support matrix: one line a Blender version in scripts/blender-versions.txt. "debian" is the
# distribution's blender binary; "pypi" a bpy wheel in its own environment that
# scripts/install-deps.sh made under IBL_CACHE_DIR (tests/CMakeLists.txt). A missing or wrong environment fails its
# tests with the reason (test_blender_addon.py --expect-version); nothing is skipped.
set(_versions_file ${PROJECT_SOURCE_DIR}/scripts/blender-versions.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_versions_file})
file(STRINGS ${_versions_file} _version_lines REGEX "^[0-9]")
find_program(IBL_BLENDER blender)
find_program(IBL_XVFB_RUN xvfb-run)

# Blender's own limit inside the driver stays under CTest's by what else the driver may run (the
# version probe up to 60 s; for sun and nosun also the farm copy's render, up to 120 s), so a
# hang is reported by the driver with Blender's log, not cut off by CTest.
function(ibl_addon_test version case map samples timeout blender_args)
  set(_others 90)
  if(case STREQUAL "sun" OR case STREQUAL "nosun" OR case STREQUAL "artist")
    set(_others 210)
  endif()
  math(EXPR _inner "${timeout} - ${_others}")
  set(_name addon_blender_${version}_${case})
  if(NOT map STREQUAL "sunrise" OR case STREQUAL "sun")
    set(_name addon_blender_${version}_${case}_${map})
  endif()
  add_test(NAME ${_name}
           COMMAND ${IBL_TEST_PYTHON} ${_driver} --zip ${IBL_ADDON_ZIP} --case ${case}
                   --map ${IBL_BLENDER_DATA_DIR}/${map}.exr --samples ${samples}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/blender_${version}_${case}_${map}
                   --timeout ${_inner} ${blender_args})
  set_tests_properties(${_name} PROPERTIES LABELS "blender" TIMEOUT ${timeout})
endfunction()

foreach(_line IN LISTS _version_lines)
  string(REGEX REPLACE "[ \t]+" ";" _fields "${_line}")
  list(GET _fields 0 _version)
  list(GET _fields 1 _source)
  list(GET _fields 2 _depth)
  if(_source STREQUAL "debian")
    # Debian's binary reports its patch release (3.4.1): the line names major.minor
    set(_args --blender ${IBL_BLENDER} --expect-version ${_version})
  else()
    set(_args --bpy ${IBL_CACHE_DIR}/bpy-${_version}/bin/python --expect-version ${_version})
  endif()
  ibl_addon_test(${_version} compat sunrise 1 180 "${_args}")
  # As an artist meets it, on every version: undo, the catcher seen by camera and shadow rays
  # only, the live drivers, Check Accuracy, exposure / balance / Force a Sun / preview, the
  # panel's words and width, Restore and re-Apply, bad input, and the farm copy two folders
  # deeper rendering the same frame without the addon.
  ibl_addon_test(${_version} artist sunrise 64 420 "${_args}")
  if(_depth STREQUAL "full")
    # sunrise: a sun (0.7 deg, 72% of the light); studio: a softbox the analysis takes as the
    # dominant light (6.3 deg, 67%); courtyard: no dominant light.
    ibl_addon_test(${_version} sun sunrise 128 500 "${_args}")
    ibl_addon_test(${_version} sun studio 128 500 "${_args}")
    ibl_addon_test(${_version} nosun courtyard 128 500 "${_args}")
    ibl_addon_test(${_version} errors sunrise 1 180 "${_args}")
  else()
    ibl_addon_test(${_version} smoke sunrise 128 370 "${_args}")
  endif()
  # EEVEE on the CPU (Mesa llvmpipe through surfaceless EGL): shadows, five spheres against
  # Cycles, and on 4.2+ EEVEE Next's own world sun against the split.
  if(_depth MATCHES "full|eevee")
    ibl_addon_test(${_version} eevee sunrise 1 900 "${_args}")
  endif()
  # The "Prefiltered IBL (Principled)" group against Cycles' own Principled BSDF on eight
  # spheres (roughness 0.1-1, metallic 0 and 1), on every version: sunrise (a small sun, split
  # off and added in closed form) and studio (a softbox).
  ibl_addon_test(${_version} principled sunrise 256 600 "${_args}")
  ibl_addon_test(${_version} principled studio 256 600 "${_args}")
  # The threaded path (modal operator, worker thread, status-bar progress, Cancel) needs a real
  # window: the Blender binary under Xvfb (Debian package xvfb); a bpy module has no window.
  if(_source STREQUAL "debian")
    if(IBL_XVFB_RUN)
      ibl_addon_test(${_version} ui sunrise 1 370 "${_args}")
    else()
      message(STATUS "xvfb-run not found: the addon's UI thread test on ${_version} is not registered")
    endif()
  endif()
endforeach()

# The same bpy-free pipeline with the real native library, still without Blender.
add_test(NAME addon_pipeline_native
         COMMAND ${CMAKE_COMMAND} -E env IBL_C_LIBRARY=$<TARGET_FILE:ibl_c>
                 ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline_native.py ${_addon_src}
                 ${IBL_BLENDER_DATA_DIR}/sunrise.exr ${CMAKE_CURRENT_BINARY_DIR}/pipeline_native)
set_tests_properties(addon_pipeline_native PROPERTIES LABELS "addon" TIMEOUT 120)

# The Blender addon.
#   addon    its bpy-free modules in plain Python (no Blender)
#   blender  headless Blender 3.4: install the zip, Analyze / Prefilter / Apply, render and compare
set(_addon_src ${PROJECT_SOURCE_DIR}/addon)
# IBL_ADDON_ZIP comes from addon/CMakeLists.txt, IBL_BLENDER_DATA_DIR from tests/core.

# The lobes' facts come from the native library (lobes.py), so the built one is named.
add_test(NAME addon_logic
         COMMAND ${CMAKE_COMMAND} -E env IBL_C_LIBRARY=$<TARGET_FILE:ibl_c>
                 ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_logic.py ${_addon_src})
set_tests_properties(addon_logic PROPERTIES LABELS "addon" TIMEOUT 60)

set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/test_blender_addon.py)
# sunrise: a sun (0.7 deg, 72% of the light); studio: a softbox the analysis takes as the
# dominant light (6.3 deg, 67%); courtyard: no dominant light.
foreach(spec "sunrise;sun" "studio;sun" "courtyard;nosun")
  list(GET spec 0 _map)
  list(GET spec 1 _case)
  add_test(NAME addon_blender_${_map}
           COMMAND ${IBL_TEST_PYTHON} ${_driver} --zip ${IBL_ADDON_ZIP} --case ${_case}
                   --map ${IBL_BLENDER_DATA_DIR}/${_map}.exr --samples 128
                   --out ${CMAKE_CURRENT_BINARY_DIR}/blender_${_map})
  set_tests_properties(addon_blender_${_map} PROPERTIES LABELS "blender" TIMEOUT 300)
endforeach()
add_test(NAME addon_blender_errors
         COMMAND ${IBL_TEST_PYTHON} ${_driver} --zip ${IBL_ADDON_ZIP} --case errors
                 --map ${IBL_BLENDER_DATA_DIR}/sunrise.exr
                 --out ${CMAKE_CURRENT_BINARY_DIR}/blender_errors)
set_tests_properties(addon_blender_errors PROPERTIES LABELS "blender" TIMEOUT 120)

# The same bpy-free pipeline with the real native library, still without Blender.
add_test(NAME addon_pipeline_native
         COMMAND ${CMAKE_COMMAND} -E env IBL_C_LIBRARY=$<TARGET_FILE:ibl_c>
                 ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline_native.py ${_addon_src}
                 ${IBL_BLENDER_DATA_DIR}/sunrise.exr ${CMAKE_CURRENT_BINARY_DIR}/pipeline_native)
set_tests_properties(addon_pipeline_native PROPERTIES LABELS "addon" TIMEOUT 120)

# The threaded path (modal operator, worker thread, status-bar progress, Cancel) needs a real
# window: Blender under Xvfb. Registered only where xvfb-run exists (Debian package xvfb).
find_program(IBL_XVFB_RUN xvfb-run)
if(IBL_XVFB_RUN)
  add_test(NAME addon_blender_ui
           COMMAND ${IBL_TEST_PYTHON} ${_driver} --zip ${IBL_ADDON_ZIP} --case ui
                   --map ${IBL_BLENDER_DATA_DIR}/sunrise.exr
                   --out ${CMAKE_CURRENT_BINARY_DIR}/blender_ui)
  set_tests_properties(addon_blender_ui PROPERTIES LABELS "blender" TIMEOUT 300)
else()
  message(STATUS "xvfb-run not found: addon_blender_ui (the addon's UI thread test) is not registered")
endif()

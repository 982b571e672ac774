# Unit tests of the core (label "unit"), one folder per layer as in core/src; the tests that
# need the blender-data panoramas (*_data_test.cpp, label "blender-data") are a binary of their
# own. Tests see the internal headers (ibl_core_internal) and the helpers in this folder.
set(IBL_BLENDER_DATA_DIR /usr/share/blender/datafiles/studiolights/world CACHE PATH
    "Folder of the blender-data panoramas (Debian package blender-data)")
include(GoogleTest)

set(CORE_TEST_SOURCES
  sphere/convention_test.cpp sphere/envmap_test.cpp sphere/bspline_map_test.cpp sphere/equirect_test.cpp sphere/frame_test.cpp
  base/memory_budget_test.cpp sphere/rng_test.cpp sphere/sampling_test.cpp sphere/sequence_test.cpp sphere/env_sampler_test.cpp
  io/image_io_test.cpp io/png_file_test.cpp io/atomic_file_test.cpp io/map_storage_test.cpp
  sphere/ggx_test.cpp sphere/cap_moment_test.cpp prefilter/ggx_kernel_test.cpp prefilter/ggx_prefilter_test.cpp prefilter/dfg_test.cpp
  prefilter/zonal_test.cpp prefilter/spots_test.cpp prefilter/kernel_power_test.cpp prefilter/fft_test.cpp prefilter/readback_model_test.cpp prefilter/sh_test.cpp prefilter/exact_test.cpp prefilter/check_reference_test.cpp
  prefilter/prefilter_test.cpp prefilter/prefilter_set_test.cpp prefilter/prefilter_folder_test.cpp
  light/sun_test.cpp light/median_cut_test.cpp light/hybrid_test.cpp light/occlusion_test.cpp
  light/shadow_catcher_test.cpp light/sky_test.cpp
  render/shape_test.cpp render/mesh_test.cpp render/scene_file_test.cpp render/tracer_test.cpp
  render/stability_test.cpp render/principled_test.cpp render/sphere_occluders_test.cpp
  render/footprint_test.cpp)
set(CORE_DATA_TEST_SOURCES prefilter/prefilter_data_test.cpp render/stability_data_test.cpp render/principled_data_test.cpp
  light/light_data_test.cpp)

add_executable(core_tests ${CORE_TEST_SOURCES})
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core_tests PRIVATE ibl_core_internal GTest::gtest_main OpenImageIO::OpenImageIO OpenEXR::OpenEXR)
target_compile_definitions(core_tests PRIVATE
  IBL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  IBL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  IBL_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
gtest_discover_tests(core_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

add_executable(core_data_tests ${CORE_DATA_TEST_SOURCES})
target_include_directories(core_data_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core_data_tests PRIVATE ibl_core_internal GTest::gtest_main)
target_compile_definitions(core_data_tests PRIVATE
  IBL_BLENDER_DATA_DIR="${IBL_BLENDER_DATA_DIR}"
  IBL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  IBL_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
gtest_discover_tests(core_data_tests PROPERTIES LABELS "blender-data" DISCOVERY_TIMEOUT 60 TIMEOUT 900)

# The stated error against dense independent probes on synthetic suns (issue 18): minutes of
# brute-force sums, so a binary and label of their own, run by the Release pass only (the
# sanitizer pass runs "unit|cli").
add_executable(core_accuracy_tests prefilter/accuracy_synthetic_test.cpp)
target_include_directories(core_accuracy_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core_accuracy_tests PRIVATE ibl_core_internal GTest::gtest_main TBB::tbb)
gtest_discover_tests(core_accuracy_tests PROPERTIES LABELS "accuracy" DISCOVERY_TIMEOUT 60 TIMEOUT 900)

# Unit tests (label "unit"): every *_test.cpp except those that need the blender-data
# panoramas (*_data_test.cpp, label "blender-data", a binary of their own).
file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB CORE_DATA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_data_test.cpp)
list(REMOVE_ITEM CORE_TEST_SOURCES ${CORE_DATA_TEST_SOURCES})
set(IBL_BLENDER_DATA_DIR /usr/share/blender/datafiles/studiolights/world CACHE PATH
    "Folder of the blender-data panoramas (Debian package blender-data)")
include(GoogleTest)

add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE ibl_core GTest::gtest_main OpenImageIO::OpenImageIO)
target_compile_definitions(core_tests PRIVATE
  IBL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  IBL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  IBL_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
gtest_discover_tests(core_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

if(CORE_DATA_TEST_SOURCES)
  add_executable(core_data_tests ${CORE_DATA_TEST_SOURCES})
  target_link_libraries(core_data_tests PRIVATE ibl_core GTest::gtest_main)
  target_compile_definitions(core_data_tests PRIVATE
    IBL_BLENDER_DATA_DIR="${IBL_BLENDER_DATA_DIR}"
    IBL_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  gtest_discover_tests(core_data_tests PROPERTIES LABELS "blender-data" DISCOVERY_TIMEOUT 60 TIMEOUT 900)
endif()

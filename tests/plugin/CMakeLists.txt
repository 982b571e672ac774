# Tests of the C ABI (libibl_c.so) and its ctypes loader (addon/prefiltered_ibl/native.py).
set(PLUGIN_TEST_OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/output)

# The header as C99, strictly: a C program that includes it and calls every function.
add_executable(plugin_c_api_test c_api_test.c)
target_link_libraries(plugin_c_api_test PRIVATE ibl_c m)
set_target_properties(plugin_c_api_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(plugin_c_api_test PRIVATE -std=c99 -Wall -Wextra -Wpedantic -Werror)
# Each run starts from an empty scratch folder: the program refuses to overwrite, on purpose.
add_test(NAME plugin_c_api
         COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" \"$1\""
                 $<TARGET_FILE:plugin_c_api_test> ${PLUGIN_TEST_OUTPUT}/c_api)
set_tests_properties(plugin_c_api PROPERTIES LABELS "unit" TIMEOUT 120)

# Negative and positive tests of the ABI against the core's own numbers (linked in as well,
# statically: libibl_c.so keeps its copy local, so the two never mix).
# ibl_c_safety_test.cpp: the ABI against misuse (bad handles, short buffers, special files,
# INT_MAX counts, stderr); OpenImageIO reads raw file pixels to feed the from-pixels path.
add_executable(plugin_tests ibl_c_test.cpp ibl_c_safety_test.cpp)
target_link_libraries(plugin_tests PRIVATE ibl_c ibl_core GTest::gtest_main Threads::Threads
                      OpenImageIO::OpenImageIO)
target_compile_definitions(plugin_tests PRIVATE
  IBL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  IBL_TEST_OUTPUT_DIR="${PLUGIN_TEST_OUTPUT}/gtest")
gtest_discover_tests(plugin_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# Only ibl_* is exported (the version script), and the ABI's entry points all are.
add_test(NAME plugin_exports
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:ibl_c>
                 ${PROJECT_SOURCE_DIR}/plugin/include/ibl_c.h)
set_tests_properties(plugin_exports PROPERTIES LABELS "unit" TIMEOUT 60)

# The ctypes loader in plain /usr/bin/python3, on the built library (passed by IBL_C_LIBRARY).
# Under the sanitizers the interpreter is not instrumented: the runtime has to be preloaded,
# and CPython's own allocations at exit are not ours to report.
set(_native_env PYTHONDONTWRITEBYTECODE=1 IBL_C_LIBRARY=$<TARGET_FILE:ibl_c>)
if(IBL_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                  OUTPUT_VARIABLE _ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND _native_env "LD_PRELOAD=${_asan}:${_ubsan}" ASAN_OPTIONS=detect_leaks=0)
endif()
add_test(NAME plugin_native_py
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_native.py
                 --scratch ${PLUGIN_TEST_OUTPUT}/native --data ${PROJECT_SOURCE_DIR}/tests/data
                 --ibl $<TARGET_FILE:ibl>)
set_tests_properties(plugin_native_py PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT "${_native_env}")

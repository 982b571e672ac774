# End-to-end tests of the `ibl` tool, driven by Python scripts (IBL_TEST_PYTHON has numpy and
# OpenImageIO's bindings). A script exits 77 when what it needs is missing: ctest shows a skip.
set(IBL_BLENDER_WORLD_DIR /usr/share/blender/datafiles/studiolights/world
    CACHE PATH "Folder with the blender-data studio-light panoramas")

add_test(NAME cli_info_blender_data
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_info.py
                 --ibl $<TARGET_FILE:ibl> --maps ${IBL_BLENDER_WORLD_DIR})
set_tests_properties(cli_info_blender_data PROPERTIES
                     LABELS "cli;blender-data" SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_info_corpus
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_corpus.py
                 --ibl $<TARGET_FILE:ibl> --data ${PROJECT_SOURCE_DIR}/tests/data
                 --scratch ${CMAKE_CURRENT_BINARY_DIR}/corpus_scratch)
set_tests_properties(cli_info_corpus PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_analyze_blender_data
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_analyze.py
                 --ibl $<TARGET_FILE:ibl> --maps ${IBL_BLENDER_WORLD_DIR}
                 --scratch ${CMAKE_CURRENT_BINARY_DIR}/analyze_scratch)
set_tests_properties(cli_analyze_blender_data PROPERTIES
                     LABELS "cli;blender-data" SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_render
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_render.py
                 --ibl $<TARGET_FILE:ibl> --examples ${PROJECT_SOURCE_DIR}/examples
                 --scratch ${CMAKE_CURRENT_BINARY_DIR}/render_scratch)
set_tests_properties(cli_render PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_prefilter
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_prefilter.py
                 --ibl $<TARGET_FILE:ibl> --scratch ${CMAKE_CURRENT_BINARY_DIR}/prefilter_scratch)
set_tests_properties(cli_prefilter PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_hostile_corpus
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.py
                 --ibl $<TARGET_FILE:ibl> --data ${PROJECT_SOURCE_DIR}/tests/data/hostile
                 --scratch ${CMAKE_CURRENT_BINARY_DIR}/hostile_scratch)
set_tests_properties(cli_hostile_corpus PROPERTIES LABELS "cli" TIMEOUT 600
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

add_test(NAME cli_interrupt_and_full_disk
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_interrupt.py
                 --ibl $<TARGET_FILE:ibl> --map ${IBL_BLENDER_WORLD_DIR}/studio.exr
                 --scratch ${CMAKE_CURRENT_BINARY_DIR}/interrupt_scratch)
set_tests_properties(cli_interrupt_and_full_disk PROPERTIES
                     LABELS "cli;blender-data" SKIP_RETURN_CODE 77 TIMEOUT 900
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# Reference tests: real renderers (Blender Cycles, POV-Ray) against the library's conventions.
# They need `blender` and `povray` on PATH and fail (never skip) without them.
set(IBL_CONVENTION_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/conventions)

add_test(NAME convention_blender
         COMMAND ${IBL_TEST_PYTHON} ${IBL_CONVENTION_TESTS}/test_blender_convention.py
                 --ibl $<TARGET_FILE:ibl> --out ${CMAKE_CURRENT_BINARY_DIR}/conventions_blender)
set_tests_properties(convention_blender PROPERTIES LABELS "blender" TIMEOUT 120)

add_test(NAME convention_povray
         COMMAND ${IBL_TEST_PYTHON} ${IBL_CONVENTION_TESTS}/test_povray_convention.py
                 --ibl $<TARGET_FILE:ibl> --out ${CMAKE_CURRENT_BINARY_DIR}/conventions_povray)
set_tests_properties(convention_povray PROPERTIES LABELS "povray" TIMEOUT 120)

# POV-Ray renders the five-sphere scene as `ibl render` does (ibl export-pov; issue 7). Its
# renders are cached under the build folder by a hash of the scene, map and arguments.
add_test(NAME reference_povray
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_povray_reference.py
                 --ibl $<TARGET_FILE:ibl> --examples ${PROJECT_SOURCE_DIR}/examples
                 --sunrise /usr/share/blender/datafiles/studiolights/world/sunrise.exr
                 --out ${CMAKE_CURRENT_BINARY_DIR}/povray_reference)
set_tests_properties(reference_povray PROPERTIES LABELS "povray" TIMEOUT 600)

# Cycles renders the five-sphere example as `ibl render` does (numbers on masked regions).
# Cycles renders are cached under the build folder by a hash of the script, the map and the
# arguments: a rerun costs about 10 s (the tracer's renders).
add_test(NAME reference_cycles
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cycles/test_cycles_reference.py
                 --ibl $<TARGET_FILE:ibl> --examples ${PROJECT_SOURCE_DIR}/examples
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cycles_reference)
set_tests_properties(reference_cycles PROPERTIES LABELS "blender" TIMEOUT 600)

# `ibl render`'s Principled materials against Cycles' Principled BSDF (the 4.x model the tracer
# follows), sphere by sphere, on the LTS and the newest bpy wheel. Cycles' renders are cached
# under IBL_CACHE_DIR by a hash of the script, the map, the arguments and the version.
foreach(_principled_version 4.5.17 5.0.1)
  add_test(NAME reference_cycles_principled_${_principled_version}
           COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cycles/test_cycles_principled.py
                   --ibl $<TARGET_FILE:ibl> --examples ${PROJECT_SOURCE_DIR}/examples
                   --bpy ${IBL_CACHE_DIR}/bpy-${_principled_version}/bin/python
                   --expect-version ${_principled_version}
                   --cache-dir ${IBL_CACHE_DIR}/cycles-principled
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cycles_principled_${_principled_version})
  set_tests_properties(reference_cycles_principled_${_principled_version} PROPERTIES LABELS "blender" TIMEOUT 900)
endforeach()

# `ibl export-blender`'s script on every Blender of scripts/blender-versions.txt: it runs, and a
# diffuse scene renders as on 3.4 within Cycles' noise (measured per run from two 3.4 seeds).
add_test(NAME export_blender_versions
         COMMAND ${IBL_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_blender_export_versions.py
                 --ibl $<TARGET_FILE:ibl> --scene ${CMAKE_CURRENT_SOURCE_DIR}/export_versions_scene.json
                 --every-kind ${CMAKE_CURRENT_SOURCE_DIR}/export_every_kind.json
                 --versions ${PROJECT_SOURCE_DIR}/scripts/blender-versions.txt
                 --cache-dir ${IBL_CACHE_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/export_versions)
set_tests_properties(export_blender_versions PROPERTIES LABELS "blender" TIMEOUT 600)

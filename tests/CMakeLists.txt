# Test suites. CTest labels let a quick run skip what needs outside programs:
#   unit          GoogleTest unit tests of the core (fast, also run under the sanitizers)
#   cli           the `ibl` tool end to end
#   blender-data  needs the real panoramas of Debian's blender-data package
#   blender       renders with Blender Cycles (headless)
#   povray        renders with POV-Ray
#   addon         the Blender addon's bpy-free modules in plain Python
# Quick run: ctest -LE "blender|povray"
find_package(Python3 COMPONENTS Interpreter)
# The Debian interpreter has numpy and OpenImageIO's bindings; a python3 earlier on PATH may not.
set(IBL_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy and OpenImageIO for the tests")
foreach(suite core cli plugin addon reference)
  add_subdirectory(${suite})
endforeach()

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
# Where scripts/install-deps.sh keeps what is slow to make (the bpy wheels' environments), as
# it computes it: $IBL_CACHE_DIR, else $XDG_CACHE_HOME/prefiltered-ibl, else ~/.cache/prefiltered-ibl.
set(_default_cache "$ENV{HOME}/.cache/prefiltered-ibl")
if(DEFINED ENV{XDG_CACHE_HOME} AND NOT "$ENV{XDG_CACHE_HOME}" STREQUAL "")
  set(_default_cache "$ENV{XDG_CACHE_HOME}/prefiltered-ibl")
endif()
if(DEFINED ENV{IBL_CACHE_DIR} AND NOT "$ENV{IBL_CACHE_DIR}" STREQUAL "")
  set(_default_cache "$ENV{IBL_CACHE_DIR}")
endif()
set(IBL_CACHE_DIR "${_default_cache}" CACHE PATH "Where scripts/install-deps.sh keeps the bpy environments")
foreach(suite core cli plugin addon reference)
  add_subdirectory(${suite})
endforeach()

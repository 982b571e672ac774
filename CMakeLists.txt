cmake_minimum_required(VERSION 3.20)
project(ibl VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the prefilters are numeric loops that are 10-50x slower unoptimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(IBL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IBL_BUILD_TESTS "Build the test suite" ON)
option(IBL_BUILD_BENCHMARKS "Build the benchmarks" ON)
# libFuzzer harnesses (tests/fuzz, scripts/fuzz.sh): clang only, in a build folder of their own;
# such a build makes only the core, libibl_c.so and the harnesses.
option(IBL_FUZZ "Build the libFuzzer harnesses only (clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(IBL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(IBL_FUZZ)
  # Coverage instrumentation on the core and libibl_c.so, so that libFuzzer is guided by our
  # code's branches; libFuzzer's main is linked into each harness (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4 among its include folders
# although OpenCV's headers are not a dependency of its -dev package; drop folders that do not
# exist rather than pull in OpenCV.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing)
foreach(_dir IN LISTS _oiio_includes)
  if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
    list(APPEND _oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
find_package(Imath REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
if(IBL_FUZZ)
  # The core and the C ABI library are what is fuzzed: stop after the harnesses.
  add_subdirectory(plugin)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(cli)
# The C ABI shared library and the Blender addon zip.
add_subdirectory(plugin)
add_subdirectory(addon)
if(IBL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(IBL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# libFuzzer harnesses, built only with -DIBL_FUZZ=ON and clang (scripts/fuzz.sh makes such a
# build in build-fuzz/ and runs them). The top-level CMakeLists.txt already compiles the core
# with -fsanitize=fuzzer-no-link,address,undefined; here each harness adds libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IBL_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()

# The C ABI harness uses the real libibl_c.so of plugin/, version script and all. It is linked
# there with --no-undefined, but with clang the sanitizer runtime lives in the executable
# only (libFuzzer's static one), so the library's references to it stay undefined until it is
# loaded: the later -z undefs lifts that for this build alone. The same holds for the
# OpenImageIO module the core dlopens (core/src/io/oiio_module.h).
target_link_options(ibl_c PRIVATE "LINKER:-z,undefs")
target_link_options(ibl_oiio PRIVATE "LINKER:-z,undefs")

# One executable per harness: fuzz_<name> from <name>.cpp.
function(ibl_fuzzer name)
  add_executable(fuzz_${name} ${name}.cpp fuzz_support.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  # OpenImageIO, OpenEXR and oneTBB directly: the support code keeps them to one thread,
  # since the fuzzers share two cores with other work and libFuzzer runs one input at a time.
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} OpenImageIO::OpenImageIO OpenEXR::OpenEXR TBB::tbb)
endfunction()

ibl_fuzzer(load_image ibl_core)
ibl_fuzzer(scene_file ibl_core)
ibl_fuzzer(obj ibl_core_internal)
ibl_fuzzer(c_api ibl_c)

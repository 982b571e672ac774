# Turns a text file into a C++ source that returns its bytes, so that a template can live in
# the tree as a real file (core/src/export/blender_scene_template.py) and still be part of
# the library. Run in script mode by the build (core/CMakeLists.txt, ibl_embed_text):
#   cmake -DINPUT=file -DOUTPUT=file.cpp -DHEADER=export/x.h -DNAMESPACE=ibl -DFUNCTION=name -P embed_text.cmake
# The source defines `std::string_view NAMESPACE::FUNCTION()` (declared in HEADER): the file's
# bytes exactly, no terminator counted.
foreach(var INPUT OUTPUT HEADER NAMESPACE FUNCTION)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "embed_text.cmake: -D${var}=... is required")
  endif()
endforeach()

get_filename_component(input_name "${INPUT}" NAME)
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
# Sixteen bytes a line, each as 0xNN.
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1, " bytes "${hex}")
string(REPEAT "0x[0-9a-f][0-9a-f], " 16 line)  # CMake's regular expressions have no {n}
string(REGEX REPLACE "(${line})" "\\1\n    " bytes "${bytes}")
string(REGEX REPLACE " +\n" "\n" bytes "${bytes}")

file(WRITE "${OUTPUT}"
"// Generated from ${input_name} by core/cmake/embed_text.cmake. Do not edit: edit that file.
#include \"${HEADER}\"

namespace ${NAMESPACE} {

namespace {
// ${size} bytes and a terminating zero (so that an empty file is still a valid array).
const unsigned char kBytes[] = {
    ${bytes}0x00};
}  // namespace

std::string_view ${FUNCTION}() {
  return std::string_view(reinterpret_cast<const char*>(kBytes), sizeof kBytes - 1);
}

}  // namespace ${NAMESPACE}
")

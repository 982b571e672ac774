# libibl_c.so: the C ABI over the core (include/ibl_c.h), for the Blender addon's ctypes
# loader and any C program. The core is linked in statically; OpenEXR, oneTBB and the C++
# runtime stay shared (the system's, as Blender on Debian uses them), and OpenImageIO is the
# module libibl_oiio.so, loaded from beside this library when a non-EXR map is read.
add_library(ibl_c SHARED src/ibl_c.cpp)
target_include_directories(ibl_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ibl_c PRIVATE ibl_core)
target_compile_definitions(ibl_c PRIVATE IBL_C_BUILD)
set_target_properties(ibl_c PROPERTIES
  OUTPUT_NAME ibl_c
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ibl_c.map)
# The version script makes only ibl_* global (belt and braces with -fvisibility=hidden: it
# also hides what the static core and its templates would otherwise export); --no-undefined
# makes a missing dependency a link error here rather than a dlopen error in Blender.
target_link_options(ibl_c PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/ibl_c.map"
  "LINKER:--no-undefined")

# ibl_core: the library. No Blender, no printing, no exit: errors are thrown as ibl::Error
# and caught at the C ABI and in the CLI.
file(GLOB IBL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ibl_core STATIC ${IBL_CORE_SOURCES})
target_include_directories(ibl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ibl_core
  PUBLIC Imath::Imath
  PRIVATE OpenImageIO::OpenImageIO TBB::tbb nlohmann_json::nlohmann_json)
target_compile_definitions(ibl_core PUBLIC IBL_VERSION_STRING="${PROJECT_VERSION}")

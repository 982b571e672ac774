# The command-line tool `ibl`.
add_executable(ibl main.cpp map_source.cpp progress_bar.cpp info_command.cpp sky_command.cpp lookup_command.cpp prefilter_command.cpp)
target_link_libraries(ibl PRIVATE ibl_core CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_sources(ibl PRIVATE analyze_command.cpp render_command.cpp)
# The exporters (ibl export-pov, ibl export-blender), each in its own file.
foreach(exporter pov blender)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/export_${exporter}_command.cpp)
    target_sources(ibl PRIVATE export_${exporter}_command.cpp)
    string(TOUPPER ${exporter} _upper)
    target_compile_definitions(ibl PRIVATE IBL_HAS_EXPORT_${_upper}=1)
  endif()
endforeach()

# The command-line tool `ibl`.
add_executable(ibl
  main.cpp map_source.cpp progress_bar.cpp output_files.cpp
  info_command.cpp sky_command.cpp dfg_command.cpp lookup_command.cpp prefilter_command.cpp
  analyze_command.cpp render_command.cpp export_pov_command.cpp export_blender_command.cpp)
target_link_libraries(ibl PRIVATE ibl_core CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)

// The subcommands of `ibl`. Each adds itself to the app and runs when chosen.
#pragma once

#include <CLI/CLI.hpp>

namespace ibl_cli {

void add_info_command(CLI::App& app);
void add_sky_command(CLI::App& app);
void add_dfg_command(CLI::App& app);         // dfg_command.cpp
void add_lookup_command(CLI::App& app);
void add_prefilter_command(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_export_pov_command(CLI::App& app);      // export_pov_command.cpp
void add_export_blender_command(CLI::App& app);  // export_blender_command.cpp

}  // namespace ibl_cli

// `ibl`: prefiltered image-based lighting from the command line.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "ibl/error.h"
#include "progress_bar.h"

int main(int argc, char** argv) {
  CLI::App app{"ibl: prefiltered image-based lighting from HDR panoramas"};
  app.set_version_flag("--version", std::string("ibl ") + IBL_VERSION_STRING);
  app.require_subcommand(1);
  ibl_cli::add_info_command(app);
  ibl_cli::add_sky_command(app);
  ibl_cli::add_dfg_command(app);
  ibl_cli::add_lookup_command(app);
  ibl_cli::add_prefilter_command(app);
  ibl_cli::add_analyze_command(app);
  ibl_cli::add_render_command(app);
  ibl_cli::add_export_pov_command(app);
  ibl_cli::add_export_blender_command(app);
  ibl_cli::install_interrupt_handler();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ibl::Error& e) {
    std::fprintf(stderr, "ibl: error: %s\n", e.what());
    return e.code() == ibl::ErrorCode::kCancelled ? 130 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibl: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}

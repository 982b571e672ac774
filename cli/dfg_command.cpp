// `ibl dfg -o FILE`: write the split sum's second factor, the GGX directional-albedo table
// (dfg.h), as an EXR: R = scale A, G = bias B (so int f (n.l) = F0 A + B), B = the average
// albedo E_avg the multiple-scattering compensation needs; columns n.v, rows roughness, both
// at texel centres (i + 0.5) / size.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "ibl/dfg.h"
#include "ibl/image_io.h"
#include "output_files.h"

namespace ibl_cli {

namespace {

struct DfgArgs {
  std::string output;
  int size = 32;
  int points = 32;
  bool force = false;
};

void run_dfg(const DfgArgs& a) {
  ibl::check_envmap_name(a.output);
  const ibl::DfgTable table = ibl::make_dfg_table(a.size, a.points);
  ibl::SaveOptions save;
  save.overwrite = a.force;
  OutputSet outputs(a.force);
  outputs.add_map(a.output, ibl::dfg_image(table), save);
  outputs.commit();
  std::printf("wrote %s (%d x %d: R = scale, G = bias, B = average albedo; columns n.v, rows roughness); "
              "quadrature error at most %.2g (%d points against %d)\n",
              a.output.c_str(), table.size, table.size, table.quadrature_error, table.points / 2, table.points);
}

}  // namespace

void add_dfg_command(CLI::App& app) {
  auto args = std::make_shared<DfgArgs>();
  CLI::App* cmd = app.add_subcommand("dfg", "Write the GGX directional-albedo table (split sum's second factor, Karis 2013)");
  cmd->add_option("-o,--output", args->output, "Output .exr")->required();
  cmd->add_option("--size", args->size, "Entries along n.v and along roughness")->default_val(32)->check(CLI::Range(2, 1024));
  cmd->add_option("--points", args->points, "Gauss-Legendre points per dimension (the error is stated against twice as many)")
      ->default_val(32)
      ->check(CLI::Range(8, 512));
  cmd->add_flag("--force", args->force, "Replace an existing file");
  cmd->callback([args] { run_dfg(*args); });
}

}  // namespace ibl_cli

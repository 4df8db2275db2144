// `baleka fidelity`: prints docs/fidelity.md, or (--write-data) regenerates the committed files
// it reads.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "fidelity.hpp"

namespace cli {

int cmd_fidelity(int argc, char** argv, const std::string&) {
  const char* usage =
      "usage: baleka fidelity [--chart FILE.png]\n"
      "       baleka fidelity --write-data DIR [--only bands|variability|sil] [--firmware TREE]\n"
      "                       [--samples N] [--proposals M] [--seeds K] [--jobs N]\n"
      "\n"
      "Runs the thesis scenarios and prints docs/fidelity.md, reading three committed files for\n"
      "what takes long or needs the rig's firmware tree: calibrations/thesis_rig.bands.csv (the\n"
      "calibration's 90 % bands, baleka predict over the held-out experiments),\n"
      "calibrations/thesis_rig.variability.csv (the hop-to-hop study: the calibrated hops with\n"
      "each candidate source of variation, over many seeds) and calibrations/thesis_rig.sil.csv\n"
      "(the experiments on the rig's own firmware). --chart also draws the like-for-like rows\n"
      "with a size as FILE.png (docs/fidelity.png): each band and model column as its distance\n"
      "from the thesis's value, in the row's tolerance.\n"
      "--write-data DIR writes them into DIR (calibrations to regenerate them), or --only the one\n"
      "named: the bands from N posterior samples (default 64) resampled from M importance\n"
      "proposals (default 8192; see baleka predict --sampler importance), the study over K seeds\n"
      "(default 32), on every core or --jobs, and, given the rig's firmware TREE, the SIL runs.\n";
  Args a = parse_args(argc, argv,
                      {{"write-data", true},
                       {"chart", true},
                       {"firmware", true},
                       {"samples", true},
                       {"proposals", true},
                       {"seeds", true},
                       {"only", true},
                       {"jobs", true}});
  if (a.help) return std::fputs(usage, stdout), 0;
  long samples = 64, jobs = 0, proposals = 8192, seeds = 32;
  if (!a.error.empty() || !a.positional.empty())
    return usage_error(a.error.empty() ? "fidelity takes no arguments" : a.error, usage);
  if ((a.has("samples") && !a.integer("samples", 2, 100000, &samples)) ||
      (a.has("proposals") && !a.integer("proposals", 2, 1000000, &proposals)) ||
      (a.has("seeds") && !a.integer("seeds", 1, 100000, &seeds)) ||
      (a.has("jobs") && !a.integer("jobs", 1, 1024, &jobs)))
    return usage_error(a.error, usage);
  if (!a.has("write-data") && (a.has("firmware") || a.has("samples") || a.has("proposals") ||
                               a.has("seeds") || a.has("only") || a.has("jobs")))
    return usage_error(
        "--only, --firmware, --samples, --proposals, --seeds and --jobs go with --write-data",
        usage);
  if (a.has("write-data") && a.has("chart"))
    return usage_error("--chart goes without --write-data", usage);
  const std::string only = a.has("only") ? a.value("only") : "";
  if (!only.empty() && only != "bands" && only != "variability" && only != "sil")
    return usage_error("--only takes bands, variability or sil, not '" + only + "'", usage);
  if (only == "sil" && !a.has("firmware"))
    return usage_error("--only sil needs the rig's firmware tree (--firmware TREE)", usage);
  // Bad data files are exit 2, a chart or a data file that cannot be written exit 4.
  return guarded("fidelity", 2, [&] {
    if (a.has("write-data")) {
      FidelityDataOptions o;
      o.samples = static_cast<std::size_t>(samples);
      o.jobs = static_cast<int>(jobs);
      o.proposals = static_cast<std::size_t>(proposals);
      o.seeds = static_cast<std::size_t>(seeds);
      o.only = only;
      if (a.has("firmware")) o.firmware = a.value("firmware");
      o.progress = [&](const std::string& what, double f) {
        std::fprintf(stderr, "\rfidelity: %s %3.0f %%", what.c_str(), 100 * f);
        if (f >= 1) std::fputc('\n', stderr);
      };
      o.stop = baleka::StopToken(&g_stop);
      for (const std::string& f : write_fidelity_data(a.value("write-data"), o))
        std::printf("fidelity: wrote %s\n", f.c_str());
      if (g_stop) {
        std::fprintf(stderr, "\nfidelity: interrupted: the file under way is not written\n");
        return 128 + g_stop;
      }
      if (o.firmware.empty() && only.empty())
        std::printf("fidelity: no --firmware: the SIL file is left as it is\n");
      return 0;
    }
    std::fputs(fidelity_markdown(a.has("chart") ? a.value("chart") : "").c_str(), stdout);
    return 0;
  });
}

}  // namespace cli

// `baleka fidelity`: prints docs/fidelity.md, or (--write-data) regenerates the committed files
// it reads.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "fidelity.hpp"

namespace cli {

int cmd_fidelity(int argc, char** argv, const std::string&) {
  const char* usage =
      "usage: baleka fidelity\n"
      "       baleka fidelity --write-data DIR [--firmware TREE] [--samples N] [--proposals M]\n"
      "                       [--jobs N]\n"
      "\n"
      "Runs the thesis scenarios and prints docs/fidelity.md, reading two committed files for\n"
      "what takes long or needs the rig's firmware tree: calibrations/thesis_rig.bands.csv (the\n"
      "calibration's 90 % bands, baleka predict over the held-out experiments) and\n"
      "calibrations/thesis_rig.sil.csv (the experiments on the rig's own firmware).\n"
      "--write-data DIR writes them into DIR (calibrations to regenerate them): the bands from N\n"
      "posterior samples (default 64) resampled from M importance proposals (default 8192; see\n"
      "baleka predict --sampler importance), on every core or --jobs, and, given the rig's\n"
      "firmware TREE, the SIL runs.\n";
  Args a = parse_args(argc, argv,
                      {{"write-data", true},
                       {"firmware", true},
                       {"samples", true},
                       {"proposals", true},
                       {"jobs", true}});
  if (a.help) return std::fputs(usage, stdout), 0;
  long samples = 64, jobs = 0, proposals = 8192;
  if (!a.error.empty() || !a.positional.empty())
    return usage_error(a.error.empty() ? "fidelity takes no arguments" : a.error, usage);
  if ((a.has("samples") && !a.integer("samples", 2, 100000, &samples)) ||
      (a.has("proposals") && !a.integer("proposals", 2, 1000000, &proposals)) ||
      (a.has("jobs") && !a.integer("jobs", 1, 1024, &jobs)))
    return usage_error(a.error, usage);
  if (!a.has("write-data") &&
      (a.has("firmware") || a.has("samples") || a.has("proposals") || a.has("jobs")))
    return usage_error("--firmware, --samples, --proposals and --jobs go with --write-data", usage);
  try {
    if (a.has("write-data")) {
      FidelityDataOptions o;
      o.samples = static_cast<std::size_t>(samples);
      o.jobs = static_cast<int>(jobs);
      o.proposals = static_cast<std::size_t>(proposals);
      if (a.has("firmware")) o.firmware = a.value("firmware");
      o.progress = [&](const std::string& what, double f) {
        std::fprintf(stderr, "\rfidelity: %s %3.0f %%", what.c_str(), 100 * f);
        if (f >= 1) std::fputc('\n', stderr);
      };
      write_fidelity_data(a.value("write-data"), o);
      std::printf("fidelity: wrote %s/thesis_rig.bands.csv%s\n", a.value("write-data").c_str(),
                  o.firmware.empty() ? " (no --firmware: the SIL file is left as it is)"
                                     : " and thesis_rig.sil.csv");
      return 0;
    }
    std::fputs(fidelity_markdown().c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "baleka: fidelity: %s\n", e.what());
    return 2;
  }
}

}  // namespace cli

// subdiv tune: which kernel variants are fastest on this device and host, kept as wisdom.
#include <cstdio>

#include "commands/commands.hpp"
#include "subdiv/tune.hpp"

namespace subdiv::host {

int run_tune(const TuneCommand& command, std::FILE* out) {
  EngineSettings engine;
  engine.device = command.device;
  const TuneResult result = tune(refiner_options(engine));
  std::fprintf(out, "device: %s\nhost:   %s\n\n", result.device.c_str(), result.host.c_str());
  std::fprintf(out, "%-13s %16s %16s\n", "variant", "cubic level", "sierpinski level");
  for (const TuneResult::Variant& v : result.variants)
    std::fprintf(out, "%-13s %13.2f ms %13.2f ms%s\n", v.name.c_str(), v.mask_ms, v.ifs_ms,
                 v.name == result.chosen ? "   fastest" : "");
  const auto threshold = [&](const char* what, const TuneResult::Threshold& t) {
    std::fprintf(out, "%s: compiling %.1f ms, saving %.3f ns a point: from %llu points\n", what,
                 t.compile_ms, t.saved_ns_per_point, static_cast<unsigned long long>(t.from));
  };
  std::fprintf(out, "\n");
  threshold("unrolled mask kernel", result.unroll);
  threshold("fused mask levels", result.fuse);
  if (result.wisdom_file.empty())
    std::fprintf(out, "\nno cache folder (set XDG_CACHE_HOME or HOME): nothing kept\n");
  else
    std::fprintf(out, "\nkept: %s\n", result.wisdom_file.c_str());
  return 0;
}

}  // namespace subdiv::host

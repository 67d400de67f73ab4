#include "loop/memory_probe.hpp"

#include <advpr/error.hpp>

#include <string_view>

namespace advpr {

// No memory across trials (docs/detectors.md, "What a plugin can draw"): a
// trial's plugin outputs must not depend on which trials ran before it in the
// process (a static table shared by clones would flag "never seen before",
// and a clean query is bit-identical in every trial). The first output that
// differs names its plugin.
void checkNoMemory(const ParadigmInputs& in, int trial, const std::vector<std::vector<PluginTrace>>& fresh,
                   const std::vector<std::vector<PluginTrace>>& in_order) {
  for (std::size_t d = 0; d < fresh.size(); ++d)
    for (std::size_t m = 0; m < fresh[d].size(); ++m) {
      const PluginTrace &a = fresh[d][m], &b = in_order[d][m];
      if (a == b) continue;
      std::size_t k = 0;
      while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
      const PluginOutput& at = k < a.size() ? a[k] : b[k];
      const MethodFactory& method = in.methods[m];
      const MethodFactory::Origin& origin = std::string_view(at.kind) == "detector" ? method.detector_origin
                                            : std::string_view(at.kind) == "matcher" ? method.matcher_origin
                                                                                      : method.navigator_origin;
      auto shown = [&](const PluginTrace& t) {
        return k < t.size() ? fmt::format("{} / {}", t[k].value, t[k].second) : std::string("no call");
      };
      fail("{} '{}' ({}) of method '{}' on descriptor '{}' remembers earlier trials: run alone, trial {} gave {} at "
           "step {}, run after the other trials it gave {}. A plugin must keep no state across traverses (no static "
           "or shared tables; reset() starts a traverse and clone() copies only what fit() made), so it is refused",
           at.kind, origin.plugin, origin.library, method.name, (*in.descriptors)[d].label, trial, shown(a), at.step,
           shown(b));
    }
}

}  // namespace advpr

// SPDX-License-Identifier: GPL-3.0-or-later
// The include rules of docs/design.md (issue 25 item 4), kept by a test: experiments do not include
// io, calib, objectives or piv; io does not include piv; the core (contact, sim) includes no file,
// image or optimiser layer; nothing below the command line includes src/app.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Every `#include "<layer>/..."` of a file under `folder` whose layer is in `forbidden`.
std::vector<std::string> includes_of(const fs::path& root, const std::string& folder,
                                     const std::vector<std::string>& forbidden) {
  std::vector<std::string> hits;
  for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    std::ifstream in(e.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      for (const std::string& layer : forbidden)
        if (line.rfind("#include \"" + layer + "/", 0) == 0)
          hits.push_back(fs::relative(e.path(), root).string() + ":" + std::to_string(n) + ": " + line);
  }
  return hits;
}

}  // namespace

TEST(Layering, EveryLayerIncludesOnlyWhatDesignAllows) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const fs::path root(src);
  const struct {
    std::string folder;
    std::vector<std::string> forbidden;
  } rules[] = {
      {"experiments", {"io", "calib", "objectives", "piv", "engine", "app"}},
      {"src/io", {"piv", "engine", "app"}},
      {"src/contact", {"io", "calib", "piv", "engine", "app", "measure", "sim"}},
      {"src/sim", {"io", "calib", "piv", "engine", "app", "measure"}},
      {"src/calib", {"engine", "app", "io", "piv"}},
      {"objectives", {"engine", "app"}},
      {"src/engine", {"app"}},
      {"src/python", {"app"}},
  };
  for (const auto& r : rules)
    for (const std::string& hit : includes_of(root, r.folder, r.forbidden)) ADD_FAILURE() << hit;
}

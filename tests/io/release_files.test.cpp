// SPDX-License-Identifier: GPL-3.0-or-later
// The release files: LICENSE is the GPL (compatible with GSL's GPL-3), CITATION.cff and CHANGELOG.md
// exist, and CITATION.cff gives the version that CMakeLists.txt sets (the one place it is set).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(ReleaseFiles, LicenceCitationAndOneVersion) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const std::string root = src;
  EXPECT_NE(read(root + "/LICENSE").find("GNU GENERAL PUBLIC LICENSE\n                       Version 3"),
            std::string::npos);
  EXPECT_FALSE(read(root + "/CHANGELOG.md").empty());
  std::smatch m;
  const std::string cmake = read(root + "/CMakeLists.txt"), cff = read(root + "/CITATION.cff");
  ASSERT_TRUE(std::regex_search(cmake, m, std::regex(R"(project\(demcal VERSION ([0-9.]+))")));
  const std::string version = m[1];
  ASSERT_TRUE(std::regex_search(cff, m, std::regex(R"(\nversion: ([0-9.]+))")));
  EXPECT_EQ(m[1], version);
  EXPECT_NE(cff.find("license: GPL-3.0-or-later"), std::string::npos);
  // issue 30 item 10: the release has a changelog section with the version and date CITATION.cff gives
  ASSERT_TRUE(std::regex_search(cff, m, std::regex(R"(\ndate-released: ([0-9-]+))")));
  EXPECT_NE(read(root + "/CHANGELOG.md").find("## " + version + " (" + std::string(m[1]) + ")"), std::string::npos);
}

// Every script carries the SPDX licence line in its first three lines (issue 30 item 10: 28 lacked it).
TEST(ReleaseFiles, EveryScriptNamesItsLicence) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  namespace fs = std::filesystem;
  const fs::path root = src;
  int checked = 0;
  for (const char* top : {"scripts", "experiments", "bench", ".ci", "examples", "tests"}) {
    if (!fs::exists(root / top)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / top)) {
      if (!e.is_regular_file()) continue;
      const std::string ext = e.path().extension().string(), dir = e.path().parent_path().filename().string();
      const bool script = ext == ".sh" || ext == ".py" || ext == ".slurm" || dir == "scripts" ||
                          (dir == ".ci" && e.path().filename() == "run");
      if (!script) continue;
      std::ifstream in(e.path());
      std::string head, line;
      for (int k = 0; k < 3 && std::getline(in, line); ++k) head += line + "\n";
      EXPECT_NE(head.find("SPDX-License-Identifier: GPL-3.0-or-later"), std::string::npos) << e.path();
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
}

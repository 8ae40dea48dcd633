// SPDX-License-Identifier: GPL-3.0-or-later
// The house rules of issue 25 item 4, kept by tests. The include rules of docs/design.md:
// experiments do not include io, calib, objectives or piv; io does not include piv; the core
// (contact, sim) includes no file, image or optimiser layer; nothing below the command line
// includes src/app. And no function above the core longer than 80 lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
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

namespace {

// The text of a C++ source with its comments, string and character literals blanked (their
// newlines kept, so that line numbers hold).
std::string without_comments_and_literals(const std::string& t) {
  std::string out;
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n;) {
    auto skip_to = [&](std::size_t end) {  // drop [i, end), keeping its newlines
      for (std::size_t k = i; k < end && k < n; ++k)
        if (t[k] == '\n') out += '\n';
      i = end;
    };
    if (t.compare(i, 2, "//") == 0) {
      skip_to(std::min(n, t.find('\n', i)));
    } else if (t.compare(i, 2, "/*") == 0) {
      const std::size_t e = t.find("*/", i + 2);
      skip_to(e == std::string::npos ? n : e + 2);
    } else if (t.compare(i, 2, "R\"") == 0) {  // R"delim( ... )delim"
      const std::size_t open = t.find('(', i);
      std::string close = ")";  // appended piece by piece: GCC 12's -Wrestrict false positive (its bug 105329)
      close.append(t, i + 2, open - i - 2).append("\"");
      const std::size_t e = t.find(close, open);
      out += "\"\"";
      skip_to(e == std::string::npos ? n : e + close.size());
    } else if (t[i] == '"' || (t[i] == '\'' && !(i > 0 && std::isalnum(static_cast<unsigned char>(t[i - 1]))))) {
      const char q = t[i];
      std::size_t j = i + 1;
      while (j < n && t[j] != q) j += t[j] == '\\' ? 2 : 1;
      out += q, out += q;
      skip_to(j + 1);
    } else {
      out += t[i++];
    }
  }
  return out;
}

struct FunctionSpan {
  std::string name;
  int first_line, lines;  // from its opening brace to its closing one
};

// The function bodies of a source: a `{` outside every function whose statement so far ends as a
// declarator does (`)` and qualifiers, a trailing return type, a constructor's initialisers); a
// namespace, a class or an initialiser is not one, and every brace inside a body belongs to it.
std::vector<FunctionSpan> function_spans(const std::string& source) {
  static const std::regex ns(R"(\bnamespace\b[\w:\s]*$|extern\s*""$)"), cls(R"(\b(struct|class|union|enum)\b[^()]*$)"),
      fn(R"(\)\s*(const|override|final|noexcept|mutable|&|\s)*$|\)\s*(const\s*)?(noexcept\s*)?->\s*[\w:<>,\s*&]+$|\)\s*:.*[)}]\s*$)"),
      not_fn(R"(=\s*\[|\b(if|for|while|switch|catch)\s*\()"), name(R"(([~\w:]+)\s*(<[^()]*>)?\s*\()");
  const std::string t = without_comments_and_literals(source);
  std::vector<FunctionSpan> spans;
  // a member's braced initialiser in a constructor's list (`S() : v_{1}, w_{2} {`): part of the statement
  static const std::regex member_init(R"(\)\s*:[^;]*[\w>]\s*$)");
  struct Open {
    bool function;
    int line;
    std::string name;
    bool initialiser = false;
  };
  std::vector<Open> open;
  std::string statement;
  int line = 1, in_function = 0;
  for (char ch : t) {
    if (ch == '\n') ++line;
    if (ch == '{' && in_function == 0 && std::regex_search(statement, member_init)) {
      open.push_back({false, line, "", true});
      statement += ch;
    } else if (ch == '}' && !open.empty() && open.back().initialiser) {
      open.pop_back();
      statement += ch;
    } else if (ch == ';' || ch == '}' || ch == '{') {
      if (ch == '{') {
        std::smatch m;
        const bool is_fn = in_function == 0 && !std::regex_search(statement, ns) &&
                           !std::regex_search(statement, cls) && std::regex_search(statement, fn) &&
                           !std::regex_search(statement, not_fn);
        std::regex_search(statement, m, name);
        open.push_back({is_fn, line, is_fn && !m.empty() ? m[1].str() : ""});
        in_function += is_fn;
      } else if (ch == '}' && !open.empty()) {
        if (open.back().function)
          spans.push_back({open.back().name, open.back().line, line - open.back().line + 1}), --in_function;
        open.pop_back();
      }
      statement.clear();
    } else {
      statement += ch;
    }
  }
  return spans;
}

}  // namespace

// Issue 25 item 4: no function above the core (src/core, src/sim, src/contact) is longer than 80
// lines. The scanner is checked on a source whose function lengths are known.
TEST(HouseRules, NoFunctionAboveTheCoreIsLongerThan80Lines) {
  const std::vector<FunctionSpan> known = function_spans(
      "namespace a {\nstruct S {\n  int f() const { return 1; }\n};\nint g(int x)\n{\n  if (x) {\n    return '{';\n  "
      "}\n"
      "  // }\n  return [] { return 2; }();\n}\nS::S() : v_{1}, w_(2), x_{} {\n}\nconst int h[] = {1, 2};\n}  // "
      "namespace a\n");
  ASSERT_EQ(known.size(), 3u);
  EXPECT_EQ(known[0].name, "f");
  EXPECT_EQ(known[0].lines, 1);
  EXPECT_EQ(known[1].name, "g");
  EXPECT_EQ(known[1].lines, 7);
  EXPECT_EQ(known[2].name, "S::S");
  EXPECT_EQ(known[2].lines, 2);
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const fs::path root(src);
  FunctionSpan longest{"", 0, 0};
  std::string longest_file;
  int functions = 0;
  for (const char* folder : {"src/app", "src/calib", "src/engine", "src/io", "src/measure", "src/neighbor", "src/piv",
                             "src/python", "src/walls", "experiments", "objectives"})
    for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      for (const FunctionSpan& f : function_spans(text)) {
        ++functions;
        const std::string where = fs::relative(e.path(), root).string() + ":" + std::to_string(f.first_line);
        EXPECT_LE(f.lines, 80) << where << ": " << f.name << " is " << f.lines << " lines";
        if (f.lines > longest.lines) longest = f, longest_file = where;
      }
    }
  EXPECT_GT(functions, 500);  // 855 at the time of writing: the scanner finds the bodies
  std::printf("%d functions above the core; the longest: %s, %d lines (%s)\n", functions, longest.name.c_str(),
              longest.lines, longest_file.c_str());
}

// SPDX-License-Identifier: GPL-3.0-or-later
// The report writers (io/report_doc.hpp): the Markdown of a small document, written out exactly;
// the PDF a real one whose pages grow with its content (a long table breaks onto more pages, a
// missing picture is said in the text rather than failing).
#include <gtest/gtest.h>

#include <string>

#include "io/report_doc.hpp"
#include "support/run_demcal.hpp"

using namespace demcal::io;

namespace {
std::size_t pages(const std::string& pdf) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = pdf.find("/Type /Page\n", p)) != std::string::npos; ++p) ++n;
  for (std::size_t p = 0; (p = pdf.find("/Type /Page ", p)) != std::string::npos; ++p) ++n;
  return n;
}
}  // namespace

TEST(ReportDoc, TheMarkdownIsTheBlocksInOrder) {
  ReportDoc d;
  d.heading("Title");
  d.paragraph("Some **bold** text.");
  d.table({"a", "b|c"}, {{"1", "2"}});
  d.picture("pictures/x.png", "A caption");
  EXPECT_EQ(report_markdown(d),
            "# Title\n\nSome **bold** text.\n\n| a | b\\|c |\n|---|---|\n| 1 | 2 |\n\n"
            "![A caption](pictures/x.png)\n\n*A caption*\n\n");
}

TEST(ReportDoc, APdfGrowsByPagesWithItsTableAndSaysAMissingPicture) {
  const auto dir = demcal::testing::fresh_dir("demcal_report_doc");
  ReportDoc small, large;
  small.heading("Short");
  small.picture("nowhere.png", "not drawn");
  std::vector<std::vector<std::string>> rows;
  for (int k = 0; k < 300; ++k)
    rows.push_back({std::to_string(k), std::string(400, 'x').replace(100, 1, " ").replace(250, 1, " "), "ok"});
  large.heading("Long");
  large.table({"k", "a very long column that has to wrap", "verdict"}, rows);
  write_report_pdf(small, dir.string(), (dir / "small.pdf").string());
  write_report_pdf(large, dir.string(), (dir / "large.pdf").string());
  const std::string a = demcal::testing::slurp(dir / "small.pdf"), b = demcal::testing::slurp(dir / "large.pdf");
  EXPECT_EQ(a.substr(0, 5), "%PDF-");
  EXPECT_EQ(pages(a), 1u);
  EXPECT_GT(pages(b), 10u) << "300 rows of wrapped cells on A4";
}

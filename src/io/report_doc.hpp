// SPDX-License-Identifier: GPL-3.0-or-later
// A report as a list of blocks (headings, paragraphs, tables, pictures), written both as Markdown
// (REPORT.md, pictures linked) and as a PDF (A4 pages drawn with Cairo: text wrapped at 9.5 pt,
// tables at 7.5 pt with their widest columns wrapped to fit the text width, pictures scaled to
// it). One model, two writers, so the two never say different things.
#pragma once
#include <string>
#include <vector>

namespace demcal::io {

struct ReportBlock {
  enum class Kind { Heading, Paragraph, Table, Picture } kind = Kind::Paragraph;
  int level = 1;                               // Heading: 1, 2 or 3
  std::string text;                            // Heading, Paragraph; Picture: its caption
  std::vector<std::string> header;             // Table
  std::vector<std::vector<std::string>> rows;  // Table
  std::string path;                            // Picture: a PNG, relative to the report's folder
};

struct ReportDoc {
  std::vector<ReportBlock> blocks;
  void heading(const std::string& text, int level = 1);
  void paragraph(const std::string& text);
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void picture(const std::string& path, const std::string& caption);
};

// Markdown: `**x**` and backticks are kept as written (the PDF draws them as plain text).
std::string report_markdown(const ReportDoc& d);
// Writes the PDF at pdf_path; pictures are read from folder/path (a missing one is drawn as its
// caption with a note). OutputError if it cannot be written.
void write_report_pdf(const ReportDoc& d, const std::string& folder, const std::string& pdf_path);

}  // namespace demcal::io

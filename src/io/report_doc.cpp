// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/report_doc.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "core/replaced_file.hpp"

namespace demcal::io {

void ReportDoc::heading(const std::string& text, int level) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Heading, b.text = text, b.level = std::clamp(level, 1, 3);
  blocks.push_back(std::move(b));
}
void ReportDoc::paragraph(const std::string& text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Paragraph, b.text = text;
  blocks.push_back(std::move(b));
}
void ReportDoc::table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Table, b.header = std::move(header), b.rows = std::move(rows);
  blocks.push_back(std::move(b));
}
void ReportDoc::picture(const std::string& path, const std::string& caption) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Picture, b.path = path, b.text = caption;
  blocks.push_back(std::move(b));
}

namespace {

std::string cell(std::string s) {  // a pipe inside a cell would split it
  for (std::size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  return s;
}

}  // namespace

std::string report_markdown(const ReportDoc& d) {
  std::ostringstream md;
  for (const ReportBlock& b : d.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        md << std::string(b.level, '#') << ' ' << b.text << "\n\n";
        break;
      case ReportBlock::Kind::Paragraph:
        md << b.text << "\n\n";
        break;
      case ReportBlock::Kind::Picture:
        md << "![" << b.text << "](" << b.path << ")\n\n*" << b.text << "*\n\n";
        break;
      case ReportBlock::Kind::Table:
        md << '|';
        for (const auto& h : b.header) md << ' ' << cell(h) << " |";
        md << "\n|";
        for (std::size_t k = 0; k < b.header.size(); ++k) md << "---|";
        md << '\n';
        for (const auto& r : b.rows) {
          md << '|';
          for (const auto& c : r) md << ' ' << cell(c) << " |";
          md << '\n';
        }
        md << '\n';
        break;
    }
  }
  return md.str();
}

namespace {

constexpr double kPageW = 595.28, kPageH = 841.89, kMargin = 56.0, kTextW = kPageW - 2 * kMargin;

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

std::string plain(std::string s) {  // Markdown emphasis and code marks are not drawn
  s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
  for (std::size_t p; (p = s.find("**")) != std::string::npos;) s.erase(p, 2);
  return s;
}

class PdfWriter {
 public:
  PdfWriter(std::string* bytes, std::string folder)
      : surf_(cairo_pdf_surface_create_for_stream(append, bytes, kPageW, kPageH)),
        cr_(cairo_create(surf_)),
        folder_(std::move(folder)) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~PdfWriter() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surf_);
  }
  PdfWriter(const PdfWriter&) = delete;
  PdfWriter& operator=(const PdfWriter&) = delete;

  void block(const ReportBlock& b) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        space(b.level == 1 ? 40 : 30);
        y_ += b.level == 1 ? 8 : 4;
        text_lines(plain(b.text), b.level == 1 ? 15 : b.level == 2 ? 12 : 10.5, true);
        y_ += 4;
        break;
      case ReportBlock::Kind::Paragraph:
        text_lines(plain(b.text), 9.5, false);
        y_ += 6;
        break;
      case ReportBlock::Kind::Table:
        table(b);
        break;
      case ReportBlock::Kind::Picture:
        picture(b);
        break;
    }
  }

  cairo_status_t finish() {
    cairo_show_page(cr_);
    cairo_surface_finish(surf_);
    return cairo_surface_status(surf_);
  }

 private:
  void weight(bool bold) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  }
  double width_of(const std::string& s) {
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    return e.x_advance;
  }
  void space(double need) {  // a new page unless `need` points fit on this one
    if (y_ + need <= kPageH - kMargin) return;
    cairo_show_page(cr_);
    y_ = kMargin;
  }
  void text_lines(const std::string& text, double pt, bool bold) {
    weight(bold);
    cairo_set_font_size(cr_, pt);
    std::istringstream words(text);
    std::string word, line;
    auto flush = [&] {
      space(pt * 1.35);
      y_ += pt * 1.35;
      cairo_move_to(cr_, kMargin, y_);
      cairo_show_text(cr_, line.c_str());
      line.clear();
    };
    while (words >> word) {
      const std::string next = line.empty() ? word : line + ' ' + word;
      if (!line.empty() && width_of(next) > kTextW)
        flush(), line = word;
      else
        line = next;
    }
    if (!line.empty()) flush();
    weight(false);
  }
  // A cell's text in lines no wider than `width` (a word longer than it stands alone on its line).
  std::vector<std::string> wrap(const std::string& text, double width) {
    std::vector<std::string> lines;
    std::istringstream words(plain(text));
    std::string word, line;
    while (words >> word) {
      const std::string next = line.empty() ? word : line + ' ' + word;
      if (!line.empty() && width_of(next) > width)
        lines.push_back(line), line = word;
      else
        line = next;
    }
    if (!line.empty() || lines.empty()) lines.push_back(line);
    return lines;
  }
  // Columns at their natural width where the table fits the text width; otherwise the widest are
  // capped (the cap found by bisection so that the columns fill the width) and their cells wrap.
  void table(const ReportBlock& b) {
    const std::size_t n = b.header.size();
    const double pt = 7.5, gap = 6;
    cairo_set_font_size(cr_, pt);
    std::vector<double> natural(n, 0.0), w(n);
    for (std::size_t k = 0; k < n; ++k) {
      natural[k] = width_of(plain(b.header[k]));
      for (const auto& r : b.rows)
        if (k < r.size()) natural[k] = std::max(natural[k], width_of(plain(r[k])));
    }
    auto fill = [&](double cap) {
      double total = 0;
      for (std::size_t k = 0; k < n; ++k) total += (w[k] = std::min(natural[k], cap)) + gap;
      return total;
    };
    double lo = 20, hi = 1e4;
    if (fill(hi) > kTextW)
      for (int it = 0; it < 40; ++it) (fill(0.5 * (lo + hi)) > kTextW ? hi : lo) = 0.5 * (lo + hi);
    const double total = fill(fill(hi) > kTextW ? lo : hi);
    auto row = [&](const std::vector<std::string>& cells, bool bold) {
      weight(bold);
      cairo_set_font_size(cr_, pt);
      std::vector<std::vector<std::string>> lines(n);
      std::size_t height = 1;
      for (std::size_t k = 0; k < n; ++k) {
        lines[k] = wrap(k < cells.size() ? cells[k] : "", w[k]);
        height = std::max(height, lines[k].size());
      }
      space(pt * 1.35 * static_cast<double>(height) + 0.3 * pt);
      const double top = y_;
      double x = kMargin;
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t q = 0; q < lines[k].size(); ++q) {
          cairo_move_to(cr_, x, top + pt * 1.35 * static_cast<double>(q + 1));
          cairo_show_text(cr_, lines[k][q].c_str());
        }
        x += w[k] + gap;
      }
      y_ = top + pt * 1.35 * static_cast<double>(height) + 0.3 * pt;
      weight(false);
    };
    row(b.header, true);
    cairo_set_line_width(cr_, 0.4);
    cairo_move_to(cr_, kMargin, y_), cairo_line_to(cr_, kMargin + std::min(total, kTextW), y_);
    cairo_stroke(cr_);
    for (const auto& r : b.rows) row(r, false);
    y_ += 8;
  }
  void picture(const ReportBlock& b) {
    const std::string path = (std::filesystem::path(folder_) / b.path).string();
    cairo_surface_t* img = std::filesystem::exists(path) ? cairo_image_surface_create_from_png(path.c_str()) : nullptr;
    if (!img || cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
      if (img) cairo_surface_destroy(img);
      text_lines("[picture " + b.path + " not found] " + b.text, 9, false);
      return;
    }
    const double iw = cairo_image_surface_get_width(img), ih = cairo_image_surface_get_height(img);
    double s = kTextW / iw;
    const double max_h = 0.6 * (kPageH - 2 * kMargin);
    if (ih * s > max_h) s = max_h / ih;
    space(ih * s + 24);
    cairo_save(cr_);
    cairo_translate(cr_, kMargin + 0.5 * (kTextW - iw * s), y_ + 4);
    cairo_scale(cr_, s, s);
    cairo_set_source_surface(cr_, img, 0, 0);
    cairo_paint(cr_);
    cairo_restore(cr_);
    cairo_surface_destroy(img);
    y_ += ih * s + 6;
    text_lines(b.text, 8, false);
    y_ += 8;
  }

  cairo_surface_t* surf_;
  cairo_t* cr_;
  std::string folder_;
  double y_ = kMargin;
};

}  // namespace

void write_report_pdf(const ReportDoc& d, const std::string& folder, const std::string& pdf_path) {
  std::string bytes;
  cairo_status_t st;
  {
    PdfWriter w(&bytes, folder);
    for (const ReportBlock& b : d.blocks) w.block(b);
    st = w.finish();
  }
  if (st != CAIRO_STATUS_SUCCESS) throw OutputError("cannot draw " + pdf_path + ": " + cairo_status_to_string(st));
  replace_file(pdf_path, bytes, "report");
}

}  // namespace demcal::io

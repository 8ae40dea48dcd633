// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/piv_config.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/toml_reader.hpp"

namespace demcal::engine {

using io::parse_toml;
using io::read_config_file;
using io::Reader;

namespace fs = std::filesystem;

namespace {

std::vector<piv::Point2> points(Reader& r, const toml::table& t, const std::string& key) {
  std::vector<piv::Point2> out;
  r.has(key);
  const toml::array* a = t.get_as<toml::array>(key);
  if (!a) r.fail(key, "expected an array of [x, y] pairs");
  for (const auto& e : *a) {
    const toml::array* p = e.as_array();
    if (!p || p->size() != 2 || !(*p)[0].value<double>() || !(*p)[1].value<double>() ||
        !std::isfinite(*(*p)[0].value<double>()) || !std::isfinite(*(*p)[1].value<double>()))
      r.fail(key, "every element must be an [x, y] pair of finite numbers");
    out.push_back({*(*p)[0].value<double>(), *(*p)[1].value<double>()});
  }
  return out;
}

std::string resolve(const std::string& base, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (fs::path(base) / p).lexically_normal().string();
}

}  // namespace

const std::vector<PivKey>& piv_keys() {
  static const std::vector<PivKey> keys = {
      {{"subset", "px", 5, 1001, false, false, "side of the square subset"}, 31, true},
      {{"step", "px", 1, 1000, false, false, "distance between subset centres"}, 16, true},
      {{"search_radius", "px", 0, 2000, false, false, "integer search radius at the seed subset"}, 16, true},
      {{"cc_seed", "-", -1, 1, false, false, "lowest ZNCC the seed subset must reach"}, 0.9, false},
      {{"cc_min", "-", -1, 1, false, false,
        "reference update: when the lowest valid ZNCC of a frame falls below it, that frame becomes the reference"},
       0.75,
       false},
      {{"cc_valid", "-", -1, 1, false, false, "below this ZNCC a subset is flagged invalid"}, 0.6, false},
      {{"shape_order", "-", 0, 1, false, false, "subset shape function: 1 first order, 0 translation only"}, 1, true},
      {{"interpolation", "-", 3, 5, false, false, "B-spline degree of the image interpolation: 3 or 5"}, 5, true},
      {{"gauss_sigma", "px", 0, 20, false, false, "Gaussian low-pass of both images first (0: none)"}, 0.0, false},
      {{"max_iterations", "-", 1, 10000, false, false, "IC-GN iterations per subset at most"}, 40, true},
      {{"convergence", "px", 1e-12, 1, false, false, "IC-GN stops when the update is below this"}, 1e-4, false},
  };
  return keys;
}

namespace {

std::string lower(std::string t) {
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return t;
}

// Every number of [piv] through piv_keys(): its default, and its range checked here.
std::map<std::string, double> read_piv_numbers(Reader& r) {
  std::map<std::string, double> v;
  for (const PivKey& k : piv_keys()) {
    const FieldInfo& f = k.info;
    v[f.name] = k.integer ? static_cast<double>(r.integer(f.name, static_cast<long long>(k.default_value),
                                                          static_cast<long long>(f.lo), static_cast<long long>(f.hi)))
                          : r.number(f.name, k.default_value, f.lo, f.hi);
  }
  return v;
}

}  // namespace

namespace {

// [roi] masks = [[[x, y], ...], ...]: polygons of at least 3 corners each.
std::vector<std::vector<piv::Point2>> mask_polygons(Reader& r, const toml::table& t) {
  std::vector<std::vector<piv::Point2>> masks;
  const toml::array* a = t.get_as<toml::array>("masks");
  if (!a) r.fail("masks", "expected an array of polygons");
  for (const auto& e : *a) {
    const toml::array* poly = e.as_array();
    if (!poly) r.fail("masks", "every mask must be a polygon [[x, y], ...]");
    std::vector<piv::Point2> q;
    for (const auto& pt : *poly) {
      const toml::array* xy = pt.as_array();
      if (!xy || xy->size() != 2 || !(*xy)[0].value<double>() || !(*xy)[1].value<double>() ||
          !std::isfinite(*(*xy)[0].value<double>()) || !std::isfinite(*(*xy)[1].value<double>()))
        r.fail("masks", "every corner must be an [x, y] pair of finite numbers");
      q.push_back({*(*xy)[0].value<double>(), *(*xy)[1].value<double>()});
    }
    if (q.size() < 3) r.fail("masks", "a mask polygon needs at least 3 corners");
    masks.push_back(q);
  }
  return masks;
}

// [images]: the files (listed, or a directory's by extension, sorted) and the frame rate.
void read_images(Reader& top, const std::string& source, const std::string& base, PivConfig& c) {
  const toml::table* im = top.table("images");
  if (!im) top.fail("images", "missing (expected an [images] table with files or directory)");
  {
    Reader r(*im, source + " [images]");
    if (r.has("files")) {
      for (const auto& f : r.strings("files", 0)) c.files.push_back(resolve(base, f));
    } else if (r.has("directory")) {
      const std::string dir = resolve(base, r.string("directory"));
      const std::string ext = lower(r.string("extension", ".png"));
      if (!fs::is_directory(dir)) r.fail("directory", "'" + dir + "' is not a directory");
      std::map<std::string, int> others;  // what else the directory holds, to say so when nothing matched
      for (const auto& e : fs::directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        const std::string x = lower(e.path().extension().string());  // .PNG is a .png
        if (x == ext)
          c.files.push_back(e.path().string());
        else
          ++others[x.empty() ? "(no extension)" : x];
      }
      std::sort(c.files.begin(), c.files.end());
      if (c.files.size() < 2) {
        std::string held;
        for (const auto& [x, n] : others) held += (held.empty() ? "" : ", ") + std::to_string(n) + " " + x;
        r.fail("directory", "'" + dir + "' holds " + std::to_string(c.files.size()) + " image(s) with extension " +
                                ext + ", a sequence needs at least 2" +
                                (held.empty() ? std::string(" (the directory holds no other file)")
                                              : " (it holds " + held + "; set [images] extension)"));
      }
    } else {
      r.fail("files", "missing (give files = [...] or directory = \"...\")");
    }
    if (c.files.size() < 2)
      r.fail("files", "a sequence needs at least 2 images, found " + std::to_string(c.files.size()));
    for (const auto& f : c.files)
      if (!fs::exists(f)) r.fail("files", "image '" + f + "' does not exist");
    c.frame_rate = r.number("frame_rate", 1.0, 1e-9);
    r.finish();
  }
}

// [scale] (optional: pixels only without it): m_per_px, or two points and their distance; origin.
void read_scale(Reader& top, const std::string& source, PivConfig& c) {
  if (const toml::table* t = top.table("scale")) {
    Reader r(*t, source + " [scale]");
    c.has_scale = true;
    if (r.has("m_per_px")) {
      c.m_per_px = r.number("m_per_px", {}, 1e-12);
    } else if (r.has("points")) {
      c.scale_points = points(r, *t, "points");
      if (c.scale_points.size() != 2) r.fail("points", "give exactly two points");
      c.scale_distance = r.number("distance", {}, 1e-12);
    } else {
      r.fail("m_per_px", "missing (give m_per_px, or points + distance)");
    }
    if (r.has("origin")) {
      const auto o = r.numbers("origin", 2);
      c.has_origin = true;
      c.origin = {o[0], o[1]};
    }
    r.finish();
  }  // no [scale]: pixels only (the physical columns are NaN, the maps in px)
}

// [roi]: a rectangle, a polygon, masks.
void read_roi(Reader& top, const std::string& source, piv::PivSettings& p) {
  if (const toml::table* t = top.table("roi")) {
    Reader r(*t, source + " [roi]");
    if (r.has("rect")) {
      const auto v = r.numbers("rect", 4);
      if (!(v[2] > v[0] && v[3] > v[1])) r.fail("rect", "expected [x0, y0, x1, y1] with x1 > x0 and y1 > y0");
      p.roi.x0 = v[0], p.roi.y0 = v[1], p.roi.x1 = v[2], p.roi.y1 = v[3];
    }
    if (r.has("polygon")) {
      p.roi.polygon = points(r, *t, "polygon");
      if (p.roi.polygon.size() < 3) r.fail("polygon", "needs at least 3 corners");
    }
    if (r.has("masks")) p.roi.masks = mask_polygons(r, *t);
    r.finish();
  }
}

// [piv]: the seed and the correlation's numbers (engine::piv_keys).
void read_piv_table(Reader& top, const std::string& source, PivConfig& c) {
  piv::PivSettings& p = c.sequence.piv;
  if (const toml::table* t = top.table("piv")) {
    Reader r(*t, source + " [piv]");
    if (r.has("seed")) {
      const auto s = r.numbers("seed", 2);
      p.seed = piv::Point2{s[0], s[1]};
    }
    const std::map<std::string, double> v = read_piv_numbers(r);
    p.subset = static_cast<int>(v.at("subset")), p.step = static_cast<int>(v.at("step"));
    p.search_radius = static_cast<int>(v.at("search_radius"));
    p.cc_seed = v.at("cc_seed"), c.sequence.cc_min = v.at("cc_min"), p.cc_valid = v.at("cc_valid");
    p.shape_order = static_cast<int>(v.at("shape_order"));
    p.interpolation = static_cast<int>(v.at("interpolation"));
    if (p.interpolation == 4) r.fail("interpolation", "expected 3 (cubic) or 5 (quintic B-spline)");
    p.gauss_sigma = v.at("gauss_sigma");
    p.max_iterations = static_cast<int>(v.at("max_iterations"));
    p.convergence = v.at("convergence");
    r.finish();
  }
}

}  // namespace

PivConfig load_piv_text(const std::string& text, const std::string& source, const std::string& base) {
  toml::table root = parse_toml(text, source);
  PivConfig c;
  c.source = source, c.text = text;
  Reader top(root, source);
  read_images(top, source, base, c);
  read_scale(top, source, c);
  read_roi(top, source, c.sequence.piv);
  read_piv_table(top, source, c);
  if (const toml::table* t = top.table("output")) {
    Reader r(*t, source + " [output]");
    c.output_dir = resolve(fs::current_path().string(), r.string("directory", c.output_dir));
    c.png_every = static_cast<int>(r.integer("png_every", 0, 0, 1000000));
    r.finish();
  }
  top.finish();
  return c;
}

PivConfig load_piv_config(const std::string& path) {
  return load_piv_text(read_config_file(path), path, fs::path(path).parent_path().string());
}

}  // namespace demcal::engine

// SPDX-License-Identifier: GPL-3.0-or-later
// Import of external PIV fields: MATLAB v5 and v7.3 (written here with matio, as MATLAB's save
// -v6 / -v7.3 would), CSV and HDF5, all giving the same DisplacementGrid with image y (down) mapped
// to z (up) and pixels to metres; bad files are reported precisely.
#include <gtest/gtest.h>

#include <matio.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "io/piv_import.hpp"

using namespace demcal;
namespace fs = std::filesystem;

namespace {

// A 4 x 3 grid at x = 100, 116, 132, 148 px and y = 50, 66, 82 px (image y down), u = 0.1 x,
// v = 2 (downwards) except one NaN point. Stored as meshgrid matrices (rows = y), column-major.
struct Sample {
  std::vector<double> x, y, u, v;
  std::size_t rows = 3, cols = 4;
  Sample() {
    for (std::size_t c = 0; c < cols; ++c)
      for (std::size_t r = 0; r < rows; ++r) {  // column-major
        x.push_back(100 + 16.0 * c), y.push_back(50 + 16.0 * r);
        u.push_back(0.1 * x.back()), v.push_back(r == 1 && c == 2 ? NAN : 2.0);
      }
  }
};

void write_mat(const std::string& path, mat_ft version, const Sample& s) {
  fs::remove(path);
  mat_t* m = Mat_CreateVer(path.c_str(), nullptr, version);
  ASSERT_NE(m, nullptr);
  size_t dims[2] = {s.rows, s.cols};
  for (auto [name, data] : {std::pair{"x", &s.x}, {"y", &s.y}, {"u", &s.u}, {"v", &s.v}}) {
    matvar_t* var = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(data->data()), 0);
    ASSERT_EQ(Mat_VarWrite(m, var, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(var);
  }
  Mat_Close(m);
}

void check(const measure::DisplacementGrid& g) {
  ASSERT_EQ(g.nx, 4);
  ASSERT_EQ(g.nz, 3);
  EXPECT_NEAR(g.dx, 16 * 1e-4, 1e-12);          // 0.1 mm per px
  EXPECT_NEAR(g.x0, (100 - 20) * 1e-4, 1e-12);  // origin at pixel (20, 200)
  EXPECT_NEAR(g.z0, (200 - 82) * 1e-4, 1e-12);  // the lowest row is the largest image y
  // node (i = 2, j = 1): image x = 132, y = 66 -> the NaN point
  EXPECT_FALSE(g.valid[g.index(2, 1)]);
  int valid = 0;
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      if (!g.valid[k]) continue;
      ++valid;
      EXPECT_NEAR(g.u[k], 0.1 * (100 + 16 * i) * 1e-4, 1e-12);
      EXPECT_NEAR(g.w[k], -2.0 * 1e-4, 1e-12);  // 2 px down = settlement
    }
  EXPECT_EQ(valid, 11);
}

io::PivImportSpec spec(const std::string& path) {
  io::PivImportSpec s;
  s.path = path;
  s.units = "px";
  s.m_per_px = 1e-4;
  s.origin_x = 20, s.origin_y = 200;
  s.y_down = true;
  return s;
}

}  // namespace

TEST(PivImport, MatV5AndV73CsvAndHdf5GiveTheSameGrid) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_import";
  fs::create_directories(dir);
  const Sample s;
  write_mat((dir / "v5.mat").string(), MAT_FT_MAT5, s);
  check(io::import_piv_field(spec((dir / "v5.mat").string())));
  write_mat((dir / "v73.mat").string(), MAT_FT_MAT73, s);
  check(io::import_piv_field(spec((dir / "v73.mat").string())));
  {
    std::ofstream f(dir / "field.csv");
    f << "x,y,u,v\n";
    for (std::size_t k = 0; k < s.x.size(); ++k) f << s.x[k] << "," << s.y[k] << "," << s.u[k] << "," << s.v[k] << "\n";
  }
  check(io::import_piv_field(spec((dir / "field.csv").string())));
  {
    io::H5File h((dir / "field.h5").string(), io::H5File::Mode::Create);
    h.write("/x", s.x), h.write("/y", s.y), h.write("/u", s.u), h.write("/v", s.v);
  }
  check(io::import_piv_field(spec((dir / "field.h5").string())));
  fs::remove_all(dir);
}

TEST(PivImport, BadFilesAreReportedPrecisely) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_import_bad";
  fs::create_directories(dir);
  auto error_of = [](const io::PivImportSpec& s) -> std::string {
    try {
      io::import_piv_field(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(error_of(spec("/nonexistent.mat")).find("no such file"), std::string::npos);
  const Sample s;
  write_mat((dir / "v5.mat").string(), MAT_FT_MAT5, s);
  io::PivImportSpec named = spec((dir / "v5.mat").string());
  named.u = "U";
  EXPECT_NE(error_of(named).find("no variable 'U'"), std::string::npos) << error_of(named);
  {
    std::ofstream f(dir / "uneven.csv");
    f << "x,y,u,v\n0,0,1,1\n10,0,1,1\n25,0,1,1\n";
  }
  EXPECT_NE(error_of(spec((dir / "uneven.csv").string())).find("not equally spaced"), std::string::npos);
  {
    std::ofstream f(dir / "nocol.csv");
    f << "x,y,dx,dy\n0,0,1,1\n";
  }
  EXPECT_NE(error_of(spec((dir / "nocol.csv").string())).find("no column 'u'"), std::string::npos);
  io::PivImportSpec units = spec((dir / "v5.mat").string());
  units.units = "inch";
  EXPECT_NE(error_of(units).find("units 'inch'"), std::string::npos);
  // issue 30 items 20, 21: each of these was read silently (a unit in a cell as the number before
  // it, text as a missing subset, a decimal comma as extra columns), and a byte-order mark hid the
  // header's first column
  const auto csv_error = [&](const char* name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return error_of(spec((dir / name).string()));
  };
  EXPECT_NE(
      csv_error("unit.csv", "x,y,u,v\n0,0,-1.0mm,1\n16,0,1,1\n").find("line 2, column 'u': '-1.0mm' is not a number"),
      std::string::npos);
  EXPECT_NE(csv_error("text.csv", "x,y,u,v\n0,0,1,1\n16,0,one,1\n").find("line 3, column 'u': 'one' is not a number"),
            std::string::npos);
  EXPECT_NE(csv_error("comma.csv", "x,y,u,v\n0,0,1,5,1\n").find("line 2: 5 values, the header has 4 (a decimal comma?"),
            std::string::npos);
  EXPECT_NE(csv_error("long.csv", "x,y,u,v\n0,0,1,1,7,8\n").find("6 values, the header has 4"), std::string::npos);
  EXPECT_EQ(csv_error("bom.csv", "\xEF\xBB\xBFx,y,u,v\n0,0,1,1\n16,0,1,1\n"), "(no error)");
  EXPECT_EQ(csv_error("missing.csv", "x,y,u,v\n0,0,1,1\n16,0,,NaN\n32,0,1,1\n"), "(no error)")
      << "an empty cell or NaN is a missing subset";
  fs::remove_all(dir);
}

// Each subset's ZNCC, where asked for (to weight a comparison by the PIV's own noise), lands on the
// same node as its displacement, from CSV and HDF5; a missing column is named.
TEST(PivImport, TheZnccColumnLandsOnEachSubsetsNode) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_import_zncc";
  fs::create_directories(dir);
  const Sample s;
  std::vector<double> zncc;
  for (std::size_t k = 0; k < s.x.size(); ++k) zncc.push_back(0.5 + 0.001 * s.x[k] + 0.0001 * s.y[k]);
  {
    std::ofstream f(dir / "field.csv");
    f << "x,y,u,v,zncc\n";
    for (std::size_t k = 0; k < s.x.size(); ++k)
      f << s.x[k] << "," << s.y[k] << "," << s.u[k] << "," << s.v[k] << "," << zncc[k] << "\n";
  }
  {
    io::H5File h((dir / "field.h5").string(), io::H5File::Mode::Create);
    h.write("/x", s.x), h.write("/y", s.y), h.write("/u", s.u), h.write("/v", s.v), h.write("/zncc", zncc);
  }
  for (const char* file : {"field.csv", "field.h5"}) {
    io::PivImportSpec sp = spec((dir / file).string());
    EXPECT_TRUE(io::import_piv_field(sp).zncc.empty()) << "not read unless asked for";
    sp.zncc = "zncc";
    const auto g = io::import_piv_field(sp);
    check(g);
    ASSERT_EQ(g.zncc.size(), g.u.size());
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.nz; ++j) {  // image y down: row j of the grid is image row nz - 1 - j
        const double x_px = 100 + 16.0 * i, y_px = 50 + 16.0 * (g.nz - 1 - j);
        EXPECT_NEAR(g.zncc[g.index(i, j)], 0.5 + 0.001 * x_px + 0.0001 * y_px, 1e-12) << file << " " << i << " " << j;
      }
    sp.zncc = "correlation";
    try {
      io::import_piv_field(sp);
      ADD_FAILURE() << file << ": a missing zncc column was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("correlation"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

// SPDX-License-Identifier: GPL-3.0-or-later
// PIV inputs: 8- and 16-bit, grey and colour images load as grey levels; a polygon region of
// interest with masks keeps exactly the subset centres inside it and outside the masks; the
// pixel size from two marked points; the PIV config's errors name the key.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "engine/piv_config.hpp"
#include "core/memory.hpp"
#include "piv/correlate.hpp"
#include "piv/sequence.hpp"
#include "piv/scale.hpp"
#include "support/run_demcal.hpp"

using namespace demcal;
using namespace demcal::piv;
namespace fs = std::filesystem;

TEST(PivInputs, EightAndSixteenBitGreyAndColourImagesLoad) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_inputs";
  fs::create_directories(dir);
  cv::Mat g8(4, 5, CV_8U, cv::Scalar(7)), g16(4, 5, CV_16U, cv::Scalar(40000)),
      c8(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  g8.at<unsigned char>(1, 2) = 200;
  ASSERT_TRUE(cv::imwrite((dir / "g8.png").string(), g8));
  ASSERT_TRUE(cv::imwrite((dir / "g16.tif").string(), g16));
  ASSERT_TRUE(cv::imwrite((dir / "c8.bmp").string(), c8));
  ASSERT_TRUE(cv::imwrite((dir / "g8.jpg").string(), g8));
  const Image a = load_image((dir / "g8.png").string());
  EXPECT_EQ(a.width, 5);
  EXPECT_EQ(a.height, 4);
  EXPECT_EQ(a.at(2, 1), 200.0f);                                         // x = column 2, y = row 1
  EXPECT_EQ(load_image((dir / "g16.tif").string()).at(0, 0), 40000.0f);  // 16-bit kept, not truncated
  EXPECT_NEAR(load_image((dir / "c8.bmp").string()).at(0, 0), 0.299 * 30 + 0.587 * 20 + 0.114 * 10,
              0.6);  // BGR -> grey
  EXPECT_EQ(load_image((dir / "g8.jpg").string()).width, 5);
  EXPECT_THROW(load_image((dir / "missing.png").string()), InputError);
  fs::remove_all(dir);
}

TEST(PivInputs, PolygonRoiAndMasksSelectTheSubsetCentres) {
  PivSettings s;
  s.subset = 11;
  s.step = 10;
  s.roi.polygon = {{5, 5}, {195, 5}, {195, 195}, {5, 195}};      // a square ...
  s.roi.masks = {{{85, 85}, {125, 85}, {125, 125}, {85, 125}}};  // ... with a masked hole (the gate)
  const PivField f = make_grid(200, 200, s);
  for (const auto& p : f.subsets) {
    EXPECT_TRUE(p.x >= 5 && p.x <= 195 && p.y >= 5 && p.y <= 195);
    EXPECT_FALSE(p.x > 85 && p.x < 125 && p.y > 85 && p.y < 125) << p.x << ", " << p.y;
  }
  // nodes 10..190 step 10 inside the square: 19 x 19, minus the 4 x 4 nodes 90..120 in the hole
  EXPECT_EQ(f.subsets.size(), 19u * 19u - 16u);
  const ImageScale sc = scale_from_points({100, 50}, {100, 550}, 0.05);
  EXPECT_DOUBLE_EQ(sc.m_per_px, 1e-4);
  EXPECT_THROW(scale_from_points({1, 1}, {1, 1}, 0.05), InputError);
}

TEST(PivInputs, ConfigErrorsNameTheKey) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      engine::load_piv_text(text, "piv.toml", ".");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(error_of("[scale]\nm_per_px = 1e-4\n").find("[images]"), std::string::npos);
  EXPECT_NE(error_of("[images]\nfiles = [\"/nonexistent/a.png\", \"/nonexistent/b.png\"]\n").find("does not exist"),
            std::string::npos);
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_cfg";
  fs::create_directories(dir);
  cv::imwrite((dir / "a.png").string(), cv::Mat(64, 64, CV_8U, cv::Scalar(9)));
  cv::imwrite((dir / "b.png").string(), cv::Mat(64, 64, CV_8U, cv::Scalar(9)));
  const std::string imgs = "[images]\ndirectory = \"" + dir.string() + "\"\n";
  // no [scale]: pixels only (issue 30 item 9; it was refused, "key 'scale': missing")
  EXPECT_EQ(error_of(imgs), "(no error)");
  EXPECT_FALSE(engine::load_piv_text(imgs, "piv.toml", ".").has_scale);
  EXPECT_TRUE(engine::load_piv_text(imgs + "[scale]\nm_per_px = 1e-4\n", "piv.toml", ".").has_scale);
  EXPECT_NE(
      error_of(imgs + "[scale]\nm_per_px = 1e-4\n[piv]\nsubset = 3\n").find("key 'subset': value 3 is out of range"),
      std::string::npos);
  EXPECT_NE(error_of(imgs + "[scale]\nm_per_px = 1e-4\n[piv]\nsubsets = 31\n").find("unknown key 'subsets'"),
            std::string::npos);
  EXPECT_NE(error_of(imgs + "[scale]\nm_per_px = 1e-4\n[roi]\nrect = [10, 10, 5, 50]\n").find("x1 > x0"),
            std::string::npos);
  // issue 30 items 20 and 21: a NaN corner of a mask was ignored, and one of the ROI polygon or a
  // scale point ended in "cannot create std::vector larger than max_size()"
  EXPECT_NE(error_of(imgs + "[roi]\nmasks = [[[0, 0], [nan, 10], [10, 10]]]\n")
                .find("key 'masks': every corner must be an [x, y] pair of finite numbers"),
            std::string::npos);
  EXPECT_NE(error_of(imgs + "[roi]\npolygon = [[0, 0], [10, nan], [10, 10]]\n")
                .find("key 'polygon': every element must be an [x, y] pair of finite numbers"),
            std::string::npos);
  EXPECT_NE(error_of(imgs + "[scale]\npoints = [[0, inf], [0, 100]]\ndistance = 0.01\n")
                .find("key 'points': every element must be an [x, y] pair of finite numbers"),
            std::string::npos);
  const engine::PivConfig ok =
      engine::load_piv_text(imgs + "[scale]\npoints = [[0, 0], [0, 100]]\ndistance = 0.01\n", "piv.toml", ".");
  EXPECT_EQ(ok.files.size(), 2u);
  EXPECT_DOUBLE_EQ(ok.scale_distance, 0.01);
  // one rule for paths (issue 30 item 9): what is read, relative to the config file's folder; the
  // output directory, relative to the working directory
  const engine::PivConfig rel = engine::load_piv_text(
      "[images]\nfiles = [\"a.png\", \"b.png\"]\n[scale]\nm_per_px = 1e-4\n[output]\ndirectory = \"res\"\n",
      (dir / "piv.toml").string(), dir.string());
  EXPECT_EQ(fs::path(rel.files[0]).lexically_normal(), (dir / "a.png").lexically_normal());
  EXPECT_EQ(fs::path(rel.output_dir).lexically_normal(), (fs::current_path() / "res").lexically_normal());
  fs::remove_all(dir);
}

// A directory's images by extension (issue 30 item 21): upper-case .PNG files are PNG files (they
// were passed over: "a sequence needs at least 2 images, found 0"), and where none match, the
// message says what the directory holds.
TEST(PivInputs, ADirectorysImagesMatchTheirExtensionInAnyCaseAndAMissSaysWhatIsThere) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_ext";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* name : {"f1.PNG", "f2.PNG", "f3.Png"})
    cv::imwrite((dir / name).string(), cv::Mat(64, 64, CV_8U, cv::Scalar(9)));
  const std::string imgs = "[images]\ndirectory = \"" + dir.string() + "\"\n";
  EXPECT_EQ(engine::load_piv_text(imgs, "piv.toml", ".").files.size(), 3u);
  try {
    engine::load_piv_text(imgs + "extension = \".tif\"\n", "piv.toml", ".");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds 0 image(s) with extension .tif, a sequence needs at least 2 (it "
                                         "holds 3 .png; set [images] extension)"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// Issue 13, item 7: a 30000 x 30000 px sequence was killed by the system (SIGKILL, exit 137, no
// message) once its frames were splined: Linux over-commits, so no bad_alloc came. The sequence
// now says what it needs before it allocates. The frame here has its size but no pixels.
TEST(PivInputs, ASequenceTooLargeForTheMachineIsRefusedBeforeItAllocates) {
  SequenceSettings s;
  auto huge = [](int) {
    Image im;
    im.width = im.height = 200000;  // 4e10 px: 4 TiB at 108 bytes per pixel
    return im;
  };
  try {
    track_sequence(2, huge, s);
    FAIL() << "a 200000 x 200000 px sequence was started";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("200000 x 200000 px"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB"), std::string::npos) << m;
    EXPECT_NE(m.find("this machine has available"), std::string::npos) << m;
  }
  EXPECT_GT(available_memory_bytes(), std::size_t{1} << 26);  // some memory is seen at all
}

// Issue 30 item 8: the [piv] numbers are declared once (engine::piv_keys), read through that table
// and listed by `demcal inputs` (docs/inputs.md): its defaults are the correlation's own, and a
// value outside a key's range is refused naming the range.
TEST(PivInputs, ThePivKeysAreOneTableWithTheCorrelationsDefaults) {
  const piv::PivSettings p;
  const piv::SequenceSettings q;
  std::map<std::string, double> d;
  for (const auto& k : engine::piv_keys()) d[k.info.name] = k.default_value;
  EXPECT_EQ(d.at("subset"), p.subset);
  EXPECT_EQ(d.at("step"), p.step);
  EXPECT_EQ(d.at("search_radius"), p.search_radius);
  EXPECT_EQ(d.at("cc_seed"), p.cc_seed);
  EXPECT_EQ(d.at("cc_valid"), p.cc_valid);
  EXPECT_EQ(d.at("cc_min"), q.cc_min);
  EXPECT_EQ(d.at("shape_order"), p.shape_order);
  EXPECT_EQ(d.at("interpolation"), p.interpolation);
  EXPECT_EQ(d.at("gauss_sigma"), p.gauss_sigma);
  EXPECT_EQ(d.at("max_iterations"), p.max_iterations);
  EXPECT_EQ(d.at("convergence"), p.convergence);
  EXPECT_EQ(d.size(), 11u);
}

// Issue 30 item 9: `demcal piv` without [scale] works in pixels: it says so, the displacements in
// px are those of the images (a speckle pattern moved 2 px right, 1 px down), the metre columns
// are NaN.
TEST(PivInputs, WithoutAScaleTheWorkIsInPixels) {
  const fs::path dir = fs::temp_directory_path() / "demcal_piv_pixels";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::Mat a(96, 96, CV_8U);
  cv::theRNG().state = 12345;
  cv::randu(a, 0, 255);
  cv::GaussianBlur(a, a, cv::Size(0, 0), 1.5);
  cv::Mat b;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 2, 0, 1, 1);
  cv::warpAffine(a, b, shift, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::imwrite((dir / "a.png").string(), a);
  cv::imwrite((dir / "b.png").string(), b);
  std::ofstream(dir / "piv.toml") << "[images]\nfiles = [\"a.png\", \"b.png\"]\n[piv]\nsubset = 21\nstep = 16\n"
                                     "[roi]\nrect = [24, 24, 72, 72]\n";
  const auto r = demcal::testing::run_demcal("piv " + (dir / "piv.toml").string() + " -o " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("pixels only"), std::string::npos) << r.output;
  std::ifstream csv(dir / "out" / "frame_0001.csv");
  std::string line;
  std::getline(csv, line);  // comment
  std::getline(csv, line);  // header
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_GE(c.size(), 12u) << line;
    if (c[11] != "1") continue;  // valid subsets
    ++rows;
    EXPECT_EQ(c[2], "nan") << line;                   // x_m
    EXPECT_EQ(c[8], "nan") << line;                   // u_m
    EXPECT_NEAR(std::stod(c[4]), 2.0, 0.05) << line;  // u_px
    EXPECT_NEAR(std::stod(c[5]), 1.0, 0.05) << line;  // v_px
  }
  EXPECT_GT(rows, 3);
  fs::remove_all(dir);
}

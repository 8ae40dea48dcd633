// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, items 1-2: a write the disk refuses is an error that names the file and the system's
// reason, the last good file stays as it was, and the evaluation log appends in place (a journal)
// and survives a record cut short. The "full disk" is a file-size limit (RLIMIT_FSIZE, with
// SIGXFSZ ignored so that write(2) fails with EFBIG), set only around the writes under test; ctest
// runs each test in its own process.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/replaced_file.hpp"
#include "io/evaluation_log.hpp"
#include "io/hdf5_file.hpp"
#include "io/plot.hpp"

using namespace demcal;
namespace fs = std::filesystem;

namespace {

// A file-size limit of `bytes` while it lives.
struct FileSizeLimit {
  rlimit old{};
  explicit FileSizeLimit(rlim_t bytes) {
    std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &old);
    rlimit r = old;
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() { setrlimit(RLIMIT_FSIZE, &old); }
};

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Evaluation evaluation(int k) {
  Evaluation e;
  e.x = {0.1 * k};
  e.seeds = {1, 2};
  e.values = {20.0 + k, 21.0 + k};
  e.objective = k;
  e.index = k;
  e.message = k % 3 == 0 ? "seed 2: a message\nwith a new line" : "";
  e.notes = k % 4 == 0 ? "pile not written" : "";
  return e;
}

}  // namespace

TEST(WriteErrors, ReplacedFileThatTheDiskRefusesIsAnErrorAndTheGoodFileStays) {
  const fs::path d = fresh("demcal_write_errors");
  const std::string path = (d / "state.h5").string();
  {
    io::H5File f(path, io::H5File::Mode::Replace);
    f.write("/x", std::vector<double>{1, 2, 3});
    f.commit();
  }
  try {
    FileSizeLimit limit(4096);
    io::H5File f(path, io::H5File::Mode::Replace);
    f.write("/x", std::vector<double>(100000, 7.0));  // 800 kB: over the limit
    f.commit();
    FAIL() << "the write was accepted";
  } catch (const OutputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("state.h5"), std::string::npos) << m;
    EXPECT_NE(m.find("File too large"), std::string::npos) << m;  // the system's reason (EFBIG)
  }
  io::H5File f(path, io::H5File::Mode::Read);
  EXPECT_EQ(f.read_doubles("/x"), (std::vector<double>{1, 2, 3}));
  for (const auto& p : fs::directory_iterator(d)) EXPECT_EQ(p.path().filename(), "state.h5") << "left behind";
}

// A picture (PNG and its PDF) that the disk refuses: an error naming it, the last good picture
// byte for byte, no temporary left. Cairo wrote into the file itself before, so the PNG was cut
// to the limit in place.
TEST(WriteErrors, APictureTheDiskRefusesLeavesTheLastGoodPicture) {
  const fs::path d = fresh("demcal_picture_full");
  const std::string path = (d / "plot.png").string();
  io::LinePlot p;
  p.title = "a picture";
  p.xlabel = "x";
  p.ylabel = "y";
  p.series = {{"y = x", {0, 1, 2}, {0, 1, 2}, {}}};
  io::write_png(path, p);
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string png = bytes(path), pdf = bytes(d / "plot.pdf");
  ASSERT_GT(png.size(), 4096u);
  p.series[0].y = {2, 1, 0};
  try {
    FileSizeLimit limit(4096);
    io::write_png(path, p);
    FAIL() << "the picture was written past the limit";
  } catch (const OutputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("plot.png"), std::string::npos) << m;
    EXPECT_NE(m.find("File too large"), std::string::npos) << m;
  }
  EXPECT_EQ(bytes(path), png);
  EXPECT_EQ(bytes(d / "plot.pdf"), pdf);
  for (const auto& f : fs::directory_iterator(d))
    EXPECT_TRUE(f.path().filename() == "plot.png" || f.path().filename() == "plot.pdf") << f.path() << " left behind";
}

// Every text output (result.toml, CSV tables, reports) goes through ReplacedFile: a table longer
// than the disk takes is an error naming it, and the previous table stays whole.
TEST(WriteErrors, ATextOutputTheDiskRefusesKeepsTheLastGoodFile) {
  const fs::path d = fresh("demcal_text_full");
  const std::string path = (d / "result.toml").string();
  {
    ReplacedFile f(path);
    f << "rolling_friction = 0.2\n";
    f.commit();
  }
  try {
    FileSizeLimit limit(4096);
    ReplacedFile f(path);
    for (int k = 0; k < 1000; ++k) f << "row_" << k << " = 0.123456789\n";  // about 20 kB
    f.commit();
    FAIL() << "the table was written past the limit";
  } catch (const OutputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("result.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("File too large"), std::string::npos) << m;
    EXPECT_NE(m.find("is kept as it was"), std::string::npos) << m;
  }
  std::ifstream in(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "rolling_friction = 0.2\n");
  for (const auto& f : fs::directory_iterator(d)) EXPECT_EQ(f.path().filename(), "result.toml") << "left behind";
}

TEST(WriteErrors, EvaluationLogKeepsEveryAppendBeforeTheDiskFilled) {
  const fs::path d = fresh("demcal_log_full");
  const std::string path = (d / "fit.log.h5").string();
  int appended = 0;
  try {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", false);
    FileSizeLimit limit(3000);  // the journal's first records fit, then the disk is "full"
    for (int k = 0; k < 100; ++k) {
      log.append(evaluation(k));
      ++appended;
    }
    FAIL() << "100 appends fitted in 3000 bytes";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.log.h5.journal"), std::string::npos) << e.what();
  }
  ASSERT_GT(appended, 3);
  io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", true);  // merges the journal
  ASSERT_EQ(static_cast<int>(log.evaluations().size()), appended);
  for (int k = 0; k < appended; ++k) {
    const auto& e = log.evaluations()[k];
    EXPECT_EQ(e.x, evaluation(k).x);
    EXPECT_EQ(e.values, evaluation(k).values);
    EXPECT_EQ(e.message, evaluation(k).message);
    EXPECT_EQ(e.notes, evaluation(k).notes);
  }
}

TEST(EvaluationLog, TornLastRecordIsDroppedAndMergedRecordsAreNotRepeated) {
  const fs::path d = fresh("demcal_log_torn");
  const std::string path = (d / "fit.log.h5").string();
  std::string journal;
  {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", false);
    for (int k = 0; k < 5; ++k) log.append(evaluation(k));
    std::ifstream in(log.journal_path(), std::ios::binary);
    journal.assign(std::istreambuf_iterator<char>(in), {});
    // as if killed now: the destructor merges, so keep a copy of the journal to replay below
  }
  ASSERT_FALSE(fs::exists(path + ".journal"));  // merged on close
  {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", true);
    EXPECT_EQ(log.evaluations().size(), 5u);
  }
  // A kill between the merge's rename and the journal's removal leaves records the HDF5 file
  // holds already, then one more whole record, then a record cut short.
  io::Hdf5EvaluationLog other((d / "other.h5").string(), {"mu_r"}, "config", false);
  for (int k = 0; k < 7; ++k) other.append(evaluation(k));
  std::ifstream in(other.journal_path(), std::ios::binary);
  std::string seven((std::istreambuf_iterator<char>(in)), {});
  const std::size_t one = seven.size() - journal.size();  // bytes of records 5 and 6
  std::ofstream(path + ".journal", std::ios::binary) << seven.substr(0, seven.size() - one / 2 - 3);
  io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", true);
  ASSERT_EQ(log.evaluations().size(), 6u);  // 0-4 from the file, 5 from the journal, 6 torn
  EXPECT_EQ(log.evaluations()[5].values, evaluation(5).values);
}

TEST(EvaluationLog, AnEmptyLogDoesNotBlockAFreshStart) {
  // Issue 13, item 11: a config error found after the log was created left an empty log that
  // refused the corrected run.
  const fs::path d = fresh("demcal_log_empty");
  const std::string path = (d / "fit.log.h5").string();
  { io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", false); }
  EXPECT_NO_THROW(io::Hdf5EvaluationLog(path, {"mu_r"}, "another config", false));
  {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, "another config", true);  // the corrected run's log
    log.append(evaluation(1));
  }
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_r"}, "another config", false), InputError);  // one to lose
}

TEST(EvaluationLog, EveryNamedMeasurementSurvivesTheJournalAndTheMerge) {
  // Each seed's other measurements (e.g. all three angle-of-repose estimators) are kept beside the
  // value the objective used, in the journal record and in the merged HDF5 file.
  const fs::path d = fresh("demcal_log_measurements");
  const std::string path = (d / "fit.log.h5").string();
  Evaluation e = evaluation(2);
  e.measurements["aor_profile_deg"] = {21.5, NAN};
  e.measurements["aor_cone_deg"] = {30.25, 31.0};
  const Evaluation round = unpack_evaluation(pack_evaluation(e));
  EXPECT_EQ(round.measurements.size(), 2u);
  EXPECT_EQ(round.measurements.at("aor_cone_deg"), e.measurements.at("aor_cone_deg"));
  {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", false);
    log.append(e);
    log.append(evaluation(3));  // none
  }
  io::Hdf5EvaluationLog log(path, {"mu_r"}, "config", true);
  ASSERT_EQ(log.evaluations().size(), 2u);
  const auto& m = log.evaluations()[0].measurements;
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.at("aor_profile_deg")[0], 21.5);
  EXPECT_TRUE(std::isnan(m.at("aor_profile_deg")[1]));
  EXPECT_EQ(m.at("aor_cone_deg"), (std::vector<double>{30.25, 31.0}));
  EXPECT_TRUE(log.evaluations()[1].measurements.empty());
}

// A resume needs the same study: the same text, or the same TOML with other comments or layout
// (issue 26: editing a study's header comment had made its finished twins' logs unusable).
TEST(EvaluationLog, AResumeAcceptsTheSameStudyWithOtherCommentsAndRefusesOtherValues) {
  const fs::path d = fs::temp_directory_path() / "demcal_log_same_config";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string path = (d / "fit.log.h5").string();
  const std::string text = "# a study\n[calibration]\ntarget_aor = 29.0 # deg\n";
  {
    io::Hdf5EvaluationLog log(path, {"mu_r"}, text, false);
    Evaluation e;
    e.x = {0.2}, e.seeds = {1}, e.values = {28.0};
    log.append(e);
  }
  EXPECT_NO_THROW(io::Hdf5EvaluationLog(path, {"mu_r"},
                                        "# the same study, other words\n\n[calibration]\n"
                                        "target_aor   = 29.0\n",
                                        true));
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_r"}, "[calibration]\ntarget_aor = 30.0\n", true), InputError);
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_r"}, "not toml [", true), InputError);
  fs::remove_all(d);
}

#include "io/evaluation_log.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "core/stats.hpp"
#include "io/hdf5_file.hpp"
#include "version.hpp"

namespace demcal::io {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + '\n';
  return s;
}

std::string group_of(std::size_t k) {
  char b[48];
  std::snprintf(b, sizeof b, "/evaluations/%06zu", k);
  return b;
}

}  // namespace

Hdf5EvaluationLog::Hdf5EvaluationLog(std::string path, std::vector<std::string> names, std::string config, bool resume)
    : path_(std::move(path)), names_(std::move(names)), config_(std::move(config)) {
  if (!resume) {
    if (std::filesystem::exists(path_))
      throw InputError("evaluation log '" + path_ + "' exists already: continue it with --resume, or remove it");
    save();
    return;
  }
  if (!std::filesystem::exists(path_)) throw InputError("--resume: there is no evaluation log at '" + path_ + "'");
  H5File f(path_, H5File::Mode::Read);
  if (f.read_bytes("/parameter_names") != joined(names_))
    throw InputError("evaluation log '" + path_ + "' was made for other parameters (" + f.read_bytes("/parameter_names") + ")");
  if (f.read_bytes("/config") != config_)
    throw InputError("evaluation log '" + path_ + "' was made with another config: resume with the same one");
  for (std::size_t k = 0; f.exists(group_of(k)); ++k) {
    const std::string g = group_of(k);
    calib::Evaluation e;
    e.x = f.read_doubles(g + "/x");
    const auto seeds = f.read_int64s(g + "/seeds");
    e.seeds.assign(seeds.begin(), seeds.end());
    e.values = f.read_doubles(g + "/values");
    e.objective = f.attr_double(g, "objective");
    e.failed = f.attr_int64(g, "failed") != 0;
    e.message = f.attr_string(g, "message");
    e.wall_seconds = f.attr_double(g, "wall_seconds");
    if (f.exists(g + "/index")) e.index = f.read_int64s(g + "/index").at(0);
    records_.push_back(e);
  }
}

void Hdf5EvaluationLog::append(const calib::Evaluation& e) {
  records_.push_back(e);
  save();
}

void Hdf5EvaluationLog::save() const {
  const std::string tmp = path_ + ".tmp";
  {
    H5File f(tmp, H5File::Mode::Create);
    f.set_attr("/", "format", std::string("demcal-evaluation-log"));
    f.set_attr("/", "code_version", std::string(DEMCAL_VERSION));
    f.write_bytes("/parameter_names", joined(names_));
    f.write_bytes("/config", config_);
    f.create_group("/evaluations");
    for (std::size_t k = 0; k < records_.size(); ++k) {
      const auto& e = records_[k];
      const std::string g = group_of(k);
      f.write(g + "/x", e.x);
      f.write(g + "/seeds", std::vector<std::int64_t>(e.seeds.begin(), e.seeds.end()));
      f.write(g + "/values", e.values);
      f.set_attr(g, "objective", e.objective);
      f.set_attr(g, "failed", static_cast<std::int64_t>(e.failed));
      f.set_attr(g, "message", e.message);
      f.set_attr(g, "wall_seconds", e.wall_seconds);
      if (e.index >= 0) f.write(g + "/index", std::vector<std::int64_t>{e.index});
      // the mean over the seeds and its standard error s / sqrt(K) (0 for one seed), for readers
      const SampleStats st = sample_stats(e.values);
      f.set_attr(g, "values_mean", st.mean);
      f.set_attr(g, "values_standard_error", st.standard_error);
    }
    f.flush();
  }
  std::filesystem::rename(tmp, path_);
}

}  // namespace demcal::io

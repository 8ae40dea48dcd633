// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/evaluation_log.hpp"

#include "core/bytes.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/stats.hpp"
#include "io/hdf5_file.hpp"
#include "version.hpp"

namespace demcal::io {

namespace {

constexpr char kRecordMagic[4] = {'D', 'M', 'C', 'J'};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + '\n';
  return s;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string group_of(std::size_t k) {
  char b[48];
  std::snprintf(b, sizeof b, "/evaluations/%06zu", k);
  return b;
}

using bytes::put;
template <class T>
bool get(const std::string& s, std::size_t& at, T& v) {
  return bytes::try_get(s, at, v);
}

// One journal record: magic, sequence number, payload length, payload, hash of number + payload.
std::string record(std::uint64_t k, const std::string& payload) {
  std::string r(kRecordMagic, 4);
  put(r, k);
  put<std::uint64_t>(r, payload.size());
  r += payload;
  put(r, fnv1a(payload.data(), payload.size(), fnv1a(reinterpret_cast<const char*>(&k), sizeof k)));
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string sys_reason() { return std::strerror(errno); }

}  // namespace

Hdf5EvaluationLog::Hdf5EvaluationLog(std::string path, std::vector<std::string> names, std::string config, bool resume)
    : path_(std::move(path)), names_(std::move(names)), config_(std::move(config)) {
  namespace fs = std::filesystem;
  if (!resume) {
    if (fs::exists(path_) || fs::exists(journal_path())) {
      // nothing to lose only when neither the file nor a journal holds an evaluation (a run
      // stopped before its first one, e.g. by a config error found late)
      bool empty = !fs::exists(journal_path()) || fs::file_size(journal_path()) == 0;
      try {
        empty = empty && !H5File(path_, H5File::Mode::Read).exists(group_of(0));
      } catch (const InputError&) {
        empty = false;
      }
      if (!empty)
        throw InputError("evaluation log '" + path_ + "' exists already: continue it with --resume, or remove it");
    }
    save();
    fs::remove(journal_path());
    open_journal();
    return;
  }
  if (!fs::exists(path_)) throw InputError("--resume: there is no evaluation log at '" + path_ + "'");
  load();
  if (fs::exists(journal_path())) {  // merge what the last run appended, then start a fresh journal
    save();
    fs::remove(journal_path());
  }
  open_journal();
}

Hdf5EvaluationLog::~Hdf5EvaluationLog() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr,
                 "demcal: note: evaluation log '%s' not merged (%s); its journal '%s' keeps every "
                 "evaluation and --resume reads it\n",
                 path_.c_str(), e.what(), journal_path().c_str());
  }
}

EvaluationLogContents read_evaluation_log(const std::string& path) {
  EvaluationLogContents c;
  {
    H5File f(path, H5File::Mode::Read);
    c.parameter_names = split_lines(f.read_bytes("/parameter_names"));
    c.config = f.read_bytes("/config");
    for (std::size_t k = 0; f.exists(group_of(k)); ++k) {
      const std::string g = group_of(k);
      Evaluation e;
      e.x = f.read_doubles(g + "/x");
      const auto seeds = f.read_int64s(g + "/seeds");
      e.seeds.assign(seeds.begin(), seeds.end());
      e.values = f.read_doubles(g + "/values");
      e.objective = f.attr_double(g, "objective");
      e.failed = f.attr_int64(g, "failed") != 0;
      e.message = f.attr_string(g, "message");
      if (f.exists(g + "/notes")) e.notes = f.read_bytes(g + "/notes");
      e.wall_seconds = f.attr_double(g, "wall_seconds");
      if (f.exists(g + "/index")) e.index = f.read_int64s(g + "/index").at(0);
      if (f.exists(g + "/measurement_names"))
        for (const std::string& name : split_lines(f.read_bytes(g + "/measurement_names")))
          e.measurements[name] = f.read_doubles(g + "/measurements/" + name);
      c.evaluations.push_back(e);
    }
  }
  // The journal: intact records in order; a torn or damaged tail is dropped (and reported).
  const std::string journal = path + ".journal";
  const std::string j = slurp(journal);
  std::size_t at = 0;
  while (at < j.size()) {
    const std::size_t start = at;
    std::uint64_t k = 0, n = 0, h = 0;
    bool ok = j.size() - at >= 4 && std::memcmp(j.data() + at, kRecordMagic, 4) == 0;
    at += 4;
    ok = ok && get(j, at, k) && get(j, at, n) && n <= j.size() - at;
    std::string payload;
    if (ok) payload = j.substr(at, n), at += n;
    ok = ok && get(j, at, h) &&
         h == fnv1a(payload.data(), payload.size(), fnv1a(reinterpret_cast<const char*>(&k), sizeof k));
    if (ok && k < c.evaluations.size()) continue;  // merged already
    if (ok && k == c.evaluations.size()) {
      try {
        c.evaluations.push_back(unpack_evaluation(payload));
        continue;
      } catch (const std::exception&) {}
    }
    std::fprintf(stderr,
                 "demcal: note: evaluation log journal '%s': %zu bytes from offset %zu are not a whole "
                 "record (a write cut short); dropped\n",
                 journal.c_str(), j.size() - start, start);
    break;
  }
  return c;
}

namespace {

// The same study: the same text, or TOML whose tables are equal (a comment or a blank line edited
// since the log was written does not change what it would compute).
bool same_config(const std::string& logged, const std::string& now) {
  if (logged == now) return true;
  try {
    return toml::parse(logged) == toml::parse(now);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

void Hdf5EvaluationLog::load() {
  EvaluationLogContents c = read_evaluation_log(path_);
  if (c.parameter_names != names_)
    throw InputError("evaluation log '" + path_ + "' was made for other parameters (" + joined(c.parameter_names) +
                     ")");
  if (!same_config(c.config, config_))
    throw InputError("evaluation log '" + path_ + "' was made with another config: resume with the same one");
  records_ = std::move(c.evaluations);
}

void Hdf5EvaluationLog::open_journal() {
  journal_ = ::open(journal_path().c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (journal_ < 0)
    throw OutputError("evaluation log journal '" + journal_path() + "': cannot create it: " + sys_reason());
}

void Hdf5EvaluationLog::append(const Evaluation& e) {
  if (journal_ < 0) throw OutputError("evaluation log '" + path_ + "' is closed");
  const std::string r = record(records_.size(), pack_evaluation(e));
  const off_t before = ::lseek(journal_, 0, SEEK_END);
  std::size_t done = 0;
  while (done < r.size()) {
    const ssize_t w = ::write(journal_, r.data() + done, r.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const std::string reason = w < 0 ? sys_reason() : "the disk took no more bytes";
      if (before >= 0 && ::ftruncate(journal_, before) != 0) {}  // a torn record is dropped on reading anyway
      throw OutputError("evaluation log journal '" + journal_path() + "': cannot append evaluation " +
                        std::to_string(records_.size() + 1) + ": " + reason + " (the " +
                        std::to_string(records_.size()) + " before it are kept)");
    }
    done += static_cast<std::size_t>(w);
  }
  records_.push_back(e);
}

void Hdf5EvaluationLog::close() {
  if (journal_ < 0) return;
  ::close(journal_);
  journal_ = -1;
  save();
  std::filesystem::remove(journal_path());
}

void Hdf5EvaluationLog::save() const {
  H5File f(path_, H5File::Mode::Replace);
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
    if (!e.notes.empty()) f.write_bytes(g + "/notes", e.notes);
    f.set_attr(g, "wall_seconds", e.wall_seconds);
    if (e.index >= 0) f.write(g + "/index", std::vector<std::int64_t>{e.index});
    if (!e.measurements.empty()) {
      std::vector<std::string> names;
      for (const auto& [name, v] : e.measurements) {
        names.push_back(name);
        f.write(g + "/measurements/" + name, v);
      }
      f.write_bytes(g + "/measurement_names", joined(names));
    }
    // the mean over the seeds and its standard error s / sqrt(K) (0 for one seed), for readers
    const SampleStats st = sample_stats(e.values);
    f.set_attr(g, "values_mean", st.mean);
    f.set_attr(g, "values_standard_error", st.standard_error);
  }
  f.commit();
}

}  // namespace demcal::io

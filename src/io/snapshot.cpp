// SPDX-License-Identifier: GPL-3.0-or-later
#include "version.hpp"
#include "io/snapshot.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "sim/contacts.hpp"

namespace demcal::io {

SnapshotWriter::SnapshotWriter(std::string stem, bool with_contacts, bool append, double keep_until)
    : stem_(std::move(stem)), contacts_(with_contacts) {
  if (append && std::filesystem::exists(h5_path())) {
    H5File f(h5_path(), H5File::Mode::Read);
    for (int k = 0;; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "/snapshot_%06d", k);
      if (!f.exists(name)) break;
      const std::string g = name;
      if (f.attr_double(g, "time") > keep_until) break;  // later groups are overwritten as the run goes on
      const std::size_t nc =
          f.exists(g + "/contacts/normal_force") ? f.read_doubles(g + "/contacts/normal_force").size() : 0;
      entries_.push_back({g, f.attr_double(g, "time"), f.read_doubles(g + "/radius").size(), nc});
    }
    write_xdmf();
    return;
  }
  H5File f(h5_path(), H5File::Mode::Create);
  f.set_attr("/", "code_version", std::string(DEMCAL_VERSION));
  f.close();
}

void SnapshotWriter::write(const World& w) {
  // A state at the time of the last snapshot (a stage of no duration: a gate opened, grains struck
  // off) replaces it, so that every snapshot has its own time value (ParaView's time steps).
  const bool replace = !entries_.empty() && entries_.back().time == w.time;
  if (replace) entries_.pop_back();
  char name[64];
  std::snprintf(name, sizeof name, "/snapshot_%06d", count());
  const std::string g = name;
  const Particles& P = w.particles;
  std::vector<Vec3> disp(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) disp[i] = P.x[i] - P.x_origin[i];
  std::vector<double> id(P.id.begin(), P.id.end());
  std::vector<double> mat(P.material.begin(), P.material.end());
  H5File f(h5_path(), H5File::Mode::ReadWrite);
  f.write(g + "/position", P.x);
  f.write(g + "/radius", P.radius);
  f.write(g + "/velocity", P.v);
  f.write(g + "/angular_velocity", P.omega);
  f.write(g + "/displacement", disp);
  f.write(g + "/id", id);
  f.write(g + "/material", mat);
  std::size_t nc = 0;
  if (contacts_) {
    const auto c = collect_contacts(w);
    nc = c.size();
    std::vector<std::int64_t> pairs;
    std::vector<double> fn;
    std::vector<Vec3> pt;
    for (const auto& r : c) {
      pairs.push_back(r.id_i);
      pairs.push_back(r.id_j);
      fn.push_back(r.normal_force);
      pt.push_back(r.point);
    }
    f.write(g + "/contacts/pairs", pairs);  // flattened (i, j) ids; j < 0: wall -1-j
    f.write(g + "/contacts/normal_force", fn);
    f.write(g + "/contacts/point", pt);
  }
  f.set_attr(g, "time", w.time);
  f.set_attr(g, "step", static_cast<std::int64_t>(w.step));
  f.close();  // checked: a snapshot the disk did not take stops the run with the file's name
  entries_.push_back({g, w.time, P.size(), nc});
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  const std::string file = std::filesystem::path(h5_path()).filename().string();
  const std::string tmp = xdmf_path() + ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw OutputError("cannot create '" + tmp + "'");
    o.precision(17);
    o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& e : entries_) {
      const auto n = e.particles;
      auto item = [&](const std::string& ds, int comps) {
        o << "     <DataItem Dimensions=\"" << n;
        if (comps > 1) o << " " << comps;
        o << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":" << e.group << "/" << ds
          << "</DataItem>\n";
      };
      o << "   <Grid Name=\"" << e.group.substr(1) << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << e.time << "\"/>\n"
        << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n";
      item("position", 3);
      o << "    </Geometry>\n";
      for (auto [name, comps] : {std::pair{"radius", 1},
                                 {"velocity", 3},
                                 {"angular_velocity", 3},
                                 {"displacement", 3},
                                 {"id", 1},
                                 {"material", 1}}) {
        o << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << (comps == 1 ? "Scalar" : "Vector")
          << "\" Center=\"Node\">\n";
        item(name, comps);
        o << "    </Attribute>\n";
      }
      o << "   </Grid>\n";
    }
    o << "  </Grid>\n </Domain>\n</Xdmf>\n";
    o.close();
    if (!o) {
      std::filesystem::remove(tmp);
      throw OutputError("cannot write '" + tmp + "' (disk full or a file-size limit?); '" + xdmf_path() + "' is kept");
    }
  }
  std::filesystem::rename(tmp, xdmf_path());
}

}  // namespace demcal::io

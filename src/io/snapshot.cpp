// SPDX-License-Identifier: GPL-3.0-or-later
#include "version.hpp"
#include "io/snapshot.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/replaced_file.hpp"
#include "io/hdf5_file.hpp"
#include "io/paraview.hpp"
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
      Entry e{g, f.attr_double(g, "time"), f.read_doubles(g + "/radius").size(), nc};
      if (f.exists(g + "/walls/wall")) {
        e.wall_triangles = f.read_doubles(g + "/walls/wall").size();
        e.wall_points = f.read_vec3s(g + "/walls/points").size();
      }
      if (f.exists(g + "/chains/normal_force")) e.chains = f.read_doubles(g + "/chains/normal_force").size();
      entries_.push_back(e);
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
  Entry e{g, w.time, P.size(), nc};
  const WallSurfaces walls = wall_surfaces(w);
  if (!walls.wall.empty()) {
    f.write(g + "/walls/points", walls.points);
    f.write(g + "/walls/triangles", walls.triangles);
    f.write(g + "/walls/wall", walls.wall);
    e.wall_points = walls.points.size(), e.wall_triangles = walls.wall.size();
  }
  if (contacts_) {
    const ForceChains chains = force_chains(w);
    if (!chains.normal_force.empty()) {
      std::vector<std::int64_t> nodes(chains.ends.size());
      for (std::size_t k = 0; k < nodes.size(); ++k) nodes[k] = static_cast<std::int64_t>(k);
      f.write(g + "/chains/ends", chains.ends);
      f.write(g + "/chains/nodes", nodes);
      f.write(g + "/chains/normal_force", chains.normal_force);
      e.chains = chains.normal_force.size();
    }
  }
  f.set_attr(g, "time", w.time);
  f.set_attr(g, "step", static_cast<std::int64_t>(w.step));
  f.close();  // checked: a snapshot the disk did not take stops the run with the file's name
  entries_.push_back(e);
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  const std::string file = std::filesystem::path(h5_path()).filename().string();
  const auto data = [&](std::ostringstream& o, const std::string& dims, const char* type, int precision,
                        const std::string& dataset) {
    o << "     <DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << precision
      << "\" Format=\"HDF\">" << file << ":" << dataset << "</DataItem>\n";
  };
  const auto head = [](std::ostringstream& o, const char* name) {
    o.precision(17);
    o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"" << name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  };
  const char* tail = "  </Grid>\n </Domain>\n</Xdmf>\n";
  std::ostringstream o, ow, oc;
  head(o, "particles"), head(ow, "walls"), head(oc, "force chains");
  for (const auto& e : entries_) {
    const std::string n = std::to_string(e.particles);
    o << "   <Grid Name=\"" << e.group.substr(1) << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << e.time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n";
    data(o, n + " 3", "Float", 8, e.group + "/position");
    o << "    </Geometry>\n";
    for (auto [name, comps] : {std::pair{"radius", 1},
                               {"velocity", 3},
                               {"angular_velocity", 3},
                               {"displacement", 3},
                               {"id", 1},
                               {"material", 1}}) {
      o << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << (comps == 1 ? "Scalar" : "Vector")
        << "\" Center=\"Node\">\n";
      data(o, comps == 1 ? n : n + " 3", "Float", 8, e.group + "/" + name);
      o << "    </Attribute>\n";
    }
    o << "   </Grid>\n";
    // One step of cells (walls: triangles; chains: 2-node lines) with one cell value; an empty
    // step (no wall left, no contact) is a grid of no cells, so that the time steps match.
    const auto cells = [&](std::ostringstream& out, const char* topology, std::size_t count, int nodes_per_cell,
                           std::size_t points, const std::string& cell_ds, const std::string& point_ds,
                           const char* value, const std::string& value_ds) {
      out << "   <Grid Name=\"" << e.group.substr(1) << "\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << e.time << "\"/>\n";
      if (count == 0) {
        out << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\"/>\n   </Grid>\n";
        return;
      }
      const std::string nc = std::to_string(count);
      out << "    <Topology TopologyType=\"" << topology << "\""
          << (nodes_per_cell == 2 ? " NodesPerElement=\"2\"" : "") << " NumberOfElements=\"" << nc << "\">\n";
      data(out, nc + " " + std::to_string(nodes_per_cell), "Int", 8, e.group + cell_ds);
      out << "    </Topology>\n    <Geometry GeometryType=\"XYZ\">\n";
      data(out, std::to_string(points) + " 3", "Float", 8, e.group + point_ds);
      out << "    </Geometry>\n    <Attribute Name=\"" << value << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
      data(out, nc, "Float", 8, e.group + value_ds);
      out << "    </Attribute>\n   </Grid>\n";
    };
    cells(ow, "Triangle", e.wall_triangles, 3, e.wall_points, "/walls/triangles", "/walls/points", "wall",
          "/walls/wall");
    if (contacts_)
      cells(oc, "Polyline", e.chains, 2, 2 * e.chains, "/chains/nodes", "/chains/ends", "normal_force",
            "/chains/normal_force");
  }
  o << tail, ow << tail, oc << tail;
  replace_file(xdmf_path(), o.str());
  replace_file(walls_xdmf_path(), ow.str());
  if (contacts_) replace_file(chains_xdmf_path(), oc.str());
}

}  // namespace demcal::io

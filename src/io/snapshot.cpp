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
      e.vertices = f.exists(g + "/vertices");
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
  std::vector<std::int64_t> vertices(P.size());  // one vertex cell per particle: every reader draws them
  for (std::size_t i = 0; i < vertices.size(); ++i) vertices[i] = static_cast<std::int64_t>(i);
  f.write(g + "/vertices", vertices);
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

namespace {

// One <DataItem> of the HDF5 file `file`.
void data_item(std::ostringstream& o, const std::string& file, const std::string& dims, const char* type,
               const std::string& dataset) {
  o << "     <DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"8\" Format=\"HDF\">"
    << file << ":" << dataset << "</DataItem>\n";
}

// A step with nothing to draw (no particle, no wall left, no contact) is a grid of one point (the
// origin) and no cell, so that the files' time steps match: a grid without points made ParaView's
// XDMF Reader crash (SIGSEGV), and every reader refuses an empty data item.
void empty_grid(std::ostringstream& o) {
  o << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\"/>\n"
    << "    <Geometry GeometryType=\"XYZ\">\n"
    << "     <DataItem Dimensions=\"1 3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 0 0</DataItem>\n"
    << "    </Geometry>\n   </Grid>\n";
}

void grid_head(std::ostringstream& o, const std::string& group, double time) {
  o << "   <Grid Name=\"" << group.substr(1) << "\" GridType=\"Uniform\">\n"
    << "    <Time Value=\"" << time << "\"/>\n";
}

// The particles of one step: one vertex cell each (explicit, so that the Xdmf3 readers draw them in
// their default view; they drew points without cells from the implicit form older files keep).
void particle_grid(std::ostringstream& o, const std::string& file, const std::string& group, double time,
                   std::size_t particles, bool vertices) {
  grid_head(o, group, time);
  if (particles == 0) return empty_grid(o);
  const std::string n = std::to_string(particles);
  o << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"";
  if (vertices) {
    o << " NodesPerElement=\"1\">\n";
    data_item(o, file, n + " 1", "Int", group + "/vertices");
    o << "    </Topology>\n";
  } else {
    o << "/>\n";
  }
  o << "    <Geometry GeometryType=\"XYZ\">\n";
  data_item(o, file, n + " 3", "Float", group + "/position");
  o << "    </Geometry>\n";
  for (auto [name, comps] : {std::pair{"radius", 1},
                             {"velocity", 3},
                             {"angular_velocity", 3},
                             {"displacement", 3},
                             {"id", 1},
                             {"material", 1}}) {
    o << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << (comps == 1 ? "Scalar" : "Vector")
      << "\" Center=\"Node\">\n";
    data_item(o, file, comps == 1 ? n : n + " 3", "Float", group + "/" + name);
    o << "    </Attribute>\n";
  }
  o << "   </Grid>\n";
}

// One step of cells (walls: triangles; chains: 2-node lines) with one value per cell.
struct CellGrid {
  const char* topology;
  int nodes_per_cell;
  const char* cells;   // dataset of the cells' nodes, under the step's group
  const char* points;  // dataset of the nodes
  const char* value;   // the cell value's name and its dataset
  const char* value_dataset;
};

void cell_grid(std::ostringstream& o, const std::string& file, const std::string& group, double time, const CellGrid& c,
               std::size_t count, std::size_t points) {
  grid_head(o, group, time);
  if (count == 0) return empty_grid(o);
  const std::string nc = std::to_string(count);
  o << "    <Topology TopologyType=\"" << c.topology << "\"" << (c.nodes_per_cell == 2 ? " NodesPerElement=\"2\"" : "")
    << " NumberOfElements=\"" << nc << "\">\n";
  data_item(o, file, nc + " " + std::to_string(c.nodes_per_cell), "Int", group + c.cells);
  o << "    </Topology>\n    <Geometry GeometryType=\"XYZ\">\n";
  data_item(o, file, std::to_string(points) + " 3", "Float", group + c.points);
  o << "    </Geometry>\n    <Attribute Name=\"" << c.value << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
  data_item(o, file, nc, "Float", group + c.value_dataset);
  o << "    </Attribute>\n   </Grid>\n";
}

}  // namespace

void SnapshotWriter::write_xdmf() const {
  const std::string file = std::filesystem::path(h5_path()).filename().string();
  const auto head = [](std::ostringstream& o, const char* name) {
    o.precision(17);
    o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"" << name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  };
  const char* tail = "  </Grid>\n </Domain>\n</Xdmf>\n";
  constexpr CellGrid walls{"Triangle", 3, "/walls/triangles", "/walls/points", "wall", "/walls/wall"};
  constexpr CellGrid chains{"Polyline", 2, "/chains/nodes", "/chains/ends", "normal_force", "/chains/normal_force"};
  std::ostringstream o, ow, oc;
  head(o, "particles"), head(ow, "walls"), head(oc, "force chains");
  for (const auto& e : entries_) {
    particle_grid(o, file, e.group, e.time, e.particles, e.vertices);
    cell_grid(ow, file, e.group, e.time, walls, e.wall_triangles, e.wall_points);
    if (contacts_) cell_grid(oc, file, e.group, e.time, chains, e.chains, 2 * e.chains);
  }
  o << tail, ow << tail, oc << tail;
  replace_file(xdmf_path(), o.str());
  replace_file(walls_xdmf_path(), ow.str());
  if (contacts_) replace_file(chains_xdmf_path(), oc.str());
}

}  // namespace demcal::io

// SPDX-License-Identifier: GPL-3.0-or-later
// What ParaView opens beside the particles (io/snapshot.hpp), every file an XDMF index over HDF5
// datasets, each time step with its own time value:
//   - the walls as triangle surfaces at their position at that time: a plate without its hole once
//     the gate has opened (four rectangles around it), the lifting cylinder where it has been
//     lifted to, planes clipped to the domain box; removed walls are left out;
//   - the contact force chains: one line segment per particle-particle contact between the two
//     centres (periodic images drawn across the boundary), with the normal force as a cell value;
//   - displacement, PIV and strain grids (x-z plane, y = 0) as structured grids (3DCoRectMesh with
//     one y layer), one time step per frame, every named node field as a point value.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "io/hdf5_file.hpp"
#include "measure/displacement_grid.hpp"
#include "measure/strain.hpp"
#include "sim/world.hpp"

namespace demcal::io {

// The walls of w as triangles: 3 x n_points coordinates and 3 x n_triangles vertex indices, and
// per triangle the wall's index.
struct WallSurfaces {
  std::vector<Vec3> points;
  std::vector<std::int64_t> triangles;  // flattened (a, b, c)
  std::vector<double> wall;             // per triangle
};
WallSurfaces wall_surfaces(const World& w);

// Contact force chains of w: the two ends of each particle-particle contact's segment and its
// normal force.
struct ForceChains {
  std::vector<Vec3> ends;  // 2 per contact
  std::vector<double> normal_force;
};
ForceChains force_chains(const World& w);

// A time series of x-z grids for ParaView: stem.h5 (one group per frame) and stem.xdmf, rewritten
// after each frame so that a run that stops early still opens (live = true), or once by finish()
// for frames written all at once after a run (live = false: no index rewritten per frame). A frame at the time of the
// previous one replaces it (unique time values). Fields are node values in the grid's order
// (index(i, j)); "u" and "w" of the grid are always written, as the vector "displacement" too.
class GridSeriesWriter {
 public:
  explicit GridSeriesWriter(std::string stem, bool live = true);
  void finish() const { write_xdmf(); }  // the index (live writers keep it current themselves)
  void write(double time, const measure::DisplacementGrid& g,
             const std::map<std::string, std::vector<double>>& extra = {});
  int count() const { return static_cast<int>(frames_.size()); }
  std::string xdmf_path() const { return stem_ + ".xdmf"; }

 private:
  struct Frame {
    std::string group;
    double time;
    int nx, nz;
    double x0, z0, dx, dz;
    std::vector<std::string> fields;
  };
  void write_xdmf() const;
  std::string stem_;
  bool live_;
  std::vector<Frame> frames_;
};

// A strain field's node values for GridSeriesWriter: exx, ezz, exz, volumetric, max_shear and
// strain_valid (measure/strain.hpp).
std::map<std::string, std::vector<double>> strain_node_fields(const measure::StrainField& e);

}  // namespace demcal::io

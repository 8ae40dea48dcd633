// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal piv <config>`: an image sequence through the PIV (src/piv), with progress per frame,
// and per frame: CSV (image and physical coordinates, total and incremental displacement, ZNCC,
// validity, strains), a group in piv.h5 written the moment the frame is done, and PNG maps of the
// vertical displacement and the maximum shear strain (like Fig. 6 of the paper).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "io/paraview.hpp"
#include "engine/piv_config.hpp"
#include "io/plot.hpp"
#include "measure/strain.hpp"
#include "piv/scale.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

void field_png(const std::string& path, const measure::DisplacementGrid& g, const std::vector<double>& values,
               const std::vector<unsigned char>& valid, const std::string& title, const std::string& unit,
               bool diverging) {
  io::FieldMap m;
  m.nx = g.nx, m.nz = g.nz, m.x0 = g.x0, m.z0 = g.z0, m.dx = g.dx, m.dz = g.dz;
  m.values = values, m.valid = valid, m.title = title, m.unit = unit, m.diverging = diverging;
  io::write_field_png(path, m);
}

}  // namespace

namespace {

// The strains of the grid node at each PIV subset (NaN where the node has none): exx, ezz, exz,
// volumetric, max_shear.
struct SubsetStrains {
  std::vector<double> exx, ezz, exz, volumetric, max_shear;
};
SubsetStrains subset_strains(const piv::PivField& grid, const measure::DisplacementGrid& g,
                             const measure::StrainField& e, std::size_t subsets) {
  SubsetStrains st;
  st.exx.assign(subsets, NAN), st.ezz = st.exx, st.exz = st.exx, st.volumetric = st.exx, st.max_shear = st.exx;
  for (std::size_t n = 0; n < grid.node.size(); ++n) {
    if (grid.node[n] < 0) continue;
    const int i = static_cast<int>(n % grid.nx), j = grid.ny - 1 - static_cast<int>(n / grid.nx);
    const std::size_t k = g.index(i, j);
    if (!e.valid[k]) continue;
    const int s = grid.node[n];
    st.exx[s] = e.exx[k], st.ezz[s] = e.ezz[k], st.exz[s] = e.exz[k], st.volumetric[s] = e.volumetric[k];
    st.max_shear[s] = e.max_shear[k];
  }
  return st;
}

// Writes each tracked frame the moment it is done: the ParaView grid, frame_NNNN.csv, its group in
// piv.h5 and (every png_every frames and the last) the vertical-displacement and shear maps.
struct PivFrameWriter {
  const engine::PivConfig& c;
  const std::string& out;
  const piv::ImageScale& scale;
  const piv::PivField& grid;
  io::H5File& f;
  io::GridSeriesWriter& grids;
  int frames = 0;

  void operator()(const piv::FrameResult& fr) {
    const measure::DisplacementGrid g = piv::to_displacement_grid(grid, fr, scale);
    const measure::StrainField e = measure::strain_field(g);
    grids.write(fr.frame / c.frame_rate, g, io::strain_node_fields(e));
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d", fr.frame);
    const std::string stem = out + "/" + name;
    SubsetStrains st = subset_strains(grid, g, e, fr.points.size());
    write_csv(stem + ".csv", fr, st);
    write_group(std::string("/") + name, fr, st);
    const bool last = fr.frame == frames - 1;
    if (fr.frame > 0 && (last || (c.png_every > 0 && fr.frame % c.png_every == 0))) {
      std::vector<double> wmm(g.w.size());
      const double to_unit = c.has_scale ? 1e3 : 1.0;  // mm, or px without a scale
      for (std::size_t k = 0; k < g.w.size(); ++k) wmm[k] = g.w[k] * to_unit;
      field_png(stem + "_vertical.png", g, wmm, g.valid,
                std::string("vertical displacement, frame ") + std::to_string(fr.frame),
                c.has_scale ? "w (mm)" : "w (px, upward)", true);
      std::vector<double> gp(e.max_shear.size());
      for (std::size_t k = 0; k < gp.size(); ++k) gp[k] = e.max_shear[k] * 100;
      field_png(stem + "_shear.png", g, gp, e.valid,
                std::string("maximum shear strain, frame ") + std::to_string(fr.frame), "gamma (%)", false);
    }
  }

  void write_csv(const std::string& path, const piv::FrameResult& fr, const SubsetStrains& st) const {
    ReplacedFile csv(path);
    csv << "# demcal " << DEMCAL_VERSION << " PIV, frame " << fr.frame << " (time " << fr.frame / c.frame_rate
        << " s), reference image " << fr.reference << "; image x right, y down; physical x right, z up\n";
    csv << "x_px,y_px,x_m,z_m,u_px,v_px,du_px,dv_px,u_m,w_m,zncc,valid,flag,exx,ezz,exz,volumetric,max_shear\n";
    for (std::size_t s = 0; s < fr.points.size(); ++s) {
      const auto& p = fr.points[s];
      const double m = c.has_scale ? scale.m_per_px : NAN;  // pixels only: no metres
      csv << p.x0 << "," << p.y0 << "," << (p.x0 - scale.origin_x) * m << "," << (scale.origin_y - p.y0) * m << ","
          << p.u << "," << p.v << "," << p.du << "," << p.dv << "," << p.u * m << "," << -p.v * m << "," << p.zncc
          << "," << p.valid() << "," << (p.lost ? "lost" : piv::flag_name(p.flag)) << "," << st.exx[s] << ","
          << st.ezz[s] << "," << st.exz[s] << "," << st.volumetric[s] << "," << st.max_shear[s] << "\n";
    }
    csv.commit();
  }

  void write_group(const std::string& grp, const piv::FrameResult& fr, SubsetStrains& st) {
    std::vector<double> xs, ys, us, vs, dus, dvs, cc, valid;
    for (const auto& p : fr.points) {
      xs.push_back(p.x0), ys.push_back(p.y0), us.push_back(p.u), vs.push_back(p.v), dus.push_back(p.du);
      dvs.push_back(p.dv), cc.push_back(p.zncc), valid.push_back(p.valid());
    }
    f.create_group(grp);
    f.set_attr(grp, "reference_frame", static_cast<std::int64_t>(fr.reference));
    f.set_attr(grp, "time_s", fr.frame / c.frame_rate);
    for (auto [k, v] : {std::pair{"x_px", &xs},
                        {"y_px", &ys},
                        {"u_px", &us},
                        {"v_px", &vs},
                        {"du_px", &dus},
                        {"dv_px", &dvs},
                        {"zncc", &cc},
                        {"valid", &valid},
                        {"exx", &st.exx},
                        {"ezz", &st.ezz},
                        {"exz", &st.exz},
                        {"volumetric", &st.volumetric},
                        {"max_shear", &st.max_shear}})
      f.write(grp + "/" + k, *v);
    f.flush();
  }
};

}  // namespace

int run_piv(const PivOptions& opt) {
  const engine::PivConfig c = engine::load_piv_config(opt.config);
  const std::string out = opt.out_dir.empty() ? c.output_dir : opt.out_dir;
  fs::create_directories(out);
  const piv::Image first = piv::load_image(c.files[0]);
  piv::ImageScale scale;
  if (!c.has_scale)
    scale.m_per_px = 1.0;  // pixels only: the grid's "metres" are pixels; the CSV's metre columns NaN
  else if (c.m_per_px > 0)
    scale.m_per_px = c.m_per_px;
  else
    scale = piv::scale_from_points(c.scale_points[0], c.scale_points[1], c.scale_distance);
  scale.origin_x = c.has_origin ? c.origin.x : 0.0;
  scale.origin_y = c.has_origin ? c.origin.y : first.height - 1.0;
  report::printf("demcal %s piv %s -> %s: %zu images %d x %d px, %s, subset %d px, step %d px\n", DEMCAL_VERSION,
                 opt.config.c_str(), out.c_str(), c.files.size(), first.width, first.height,
                 c.has_scale ? (std::to_string(scale.m_per_px * 1e3) + " mm/px").c_str()
                             : "no [scale]: pixels only (metre columns NaN, maps in px)",
                 c.sequence.piv.subset, c.sequence.piv.step);
  replace_file(out + "/config.toml", c.text);
  const std::string h5 = out + "/piv.h5";
  {
    io::H5File f(h5, io::H5File::Mode::Create);
    f.set_attr("/", "code_version", std::string(DEMCAL_VERSION));
    f.set_attr("/", "config", c.text);
    f.set_attr("/", "m_per_px", c.has_scale ? scale.m_per_px : NAN);
    f.set_attr("/", "axes",
               std::string("image x right, y down (px); physical x right, z up (m); u_m = u_px m_per_px, "
                           "w_m = -v_px m_per_px"));
    f.close();
  }
  const auto t0 = std::chrono::steady_clock::now();
  const int frames = static_cast<int>(c.files.size());
  // each frame is written the moment it is done (HDF5 group, CSV, pictures)
  const piv::PivField grid = piv::make_grid(first.width, first.height, c.sequence.piv);
  io::H5File f(h5, io::H5File::Mode::ReadWrite);
  io::GridSeriesWriter grids(out + "/piv_grid");  // ParaView: piv_grid.xdmf, one structured grid per frame
  PivFrameWriter write_frame{c, out, scale, grid, f, grids, frames};
  const piv::SequenceResult res = piv::track_sequence(
      frames, [&](int k) { return k == 0 ? first : piv::load_image(c.files[k]); }, c.sequence,
      [&](const piv::FrameResult& fr) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        double min_cc = 1;
        for (const auto& p : fr.points)
          if (p.valid()) min_cc = std::min(min_cc, p.zncc);
        char eta[32] = "-";
        if (fr.frame > 0) std::snprintf(eta, sizeof eta, "%.1f s", el / fr.frame * (frames - 1 - fr.frame));
        // one numbering: frame_NNNN as in the output files, with the count beside it
        report::printf(
            "  frame_%04d (%d of %d): reference frame_%04d%s, %d of %zu subsets valid, min ZNCC %.4f, "
            "elapsed %.1f s, ETA %s\n",
            fr.frame, fr.frame + 1, frames, fr.reference, fr.reference_updated ? " (updated)" : "", fr.valid_count(),
            fr.points.size(), min_cc, el, eta);
        if (fr.frame > 0) report::printf("    %s\n", piv::seed_text(fr.seeding).c_str());
        write_frame(fr);
      });
  (void)res;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report::printf("wrote %s (frames), frame_NNNN.csv and PNG maps in %s; %.1f s\n", h5.c_str(), out.c_str(), el);
  return 0;
}

}  // namespace demcal::engine

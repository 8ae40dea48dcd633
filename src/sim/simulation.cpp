// SPDX-License-Identifier: GPL-3.0-or-later
#include "sim/simulation.hpp"

#include <cassert>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <numeric>
#include <sstream>

#include "contact/contact_batch.hpp"
#include "contact/contact_law.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"

namespace demcal {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

void check_positive(const std::string& what, const std::string& name, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(what + " '" + name + "': value " + fmt(v) + " must be a finite number > 0");
}

// Permutes one per-slot array: out[i] = in[old_of_new[i]].
template <class T>
void permute(std::vector<T>& a, const std::vector<int>& old_of_new) {
  std::vector<T> out(old_of_new.size());
  for (std::size_t i = 0; i < old_of_new.size(); ++i) out[i] = a[old_of_new[i]];
  a.swap(out);
}

}  // namespace

// ---------------------------------------------------------------- set-up

void Simulation::set_domain(const Domain& d) {
  for (int a = 0; a < 3; ++a)
    if (!(d.hi[a] > d.lo[a]))
      throw InputError("domain: hi must exceed lo on every axis (axis " + std::to_string(a) + ": lo " + fmt(d.lo[a]) +
                       ", hi " + fmt(d.hi[a]) + ")");
  w_.domain = d;
}

MaterialId Simulation::add_material(const Material& m) {
  check_positive("material", m.name, m.youngs_modulus);
  if (!(m.poisson_ratio >= 0.0 && m.poisson_ratio <= 0.5))
    throw InputError("material '" + m.name + "': poisson_ratio " + fmt(m.poisson_ratio) + " must be in [0, 0.5]");
  check_positive("material", m.name, m.density);
  for (const auto& o : w_.materials)
    if (o.name == m.name) throw InputError("material '" + m.name + "' is defined twice");
  w_.materials.push_back(m);
  const std::size_t n = w_.materials.size();
  w_.interactions.resize(n);
  w_.interaction_given.resize(n);
  for (auto& row : w_.interactions) row.resize(n);
  for (auto& row : w_.interaction_given) row.resize(n, false);
  w_.pair_law.assign(n * n, PairLaw{});
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (w_.interaction_given[a][b])
        w_.pair_law[a * n + b] = make_pair_law(w_.materials[a], w_.materials[b], w_.interactions[a][b]);
  return MaterialId(static_cast<int>(n - 1));
}

MaterialId Simulation::material_index(const std::string& name) const {
  std::string known;
  for (std::size_t k = 0; k < w_.materials.size(); ++k) {
    if (w_.materials[k].name == name) return MaterialId(static_cast<int>(k));
    known += (k ? ", " : "") + w_.materials[k].name;
  }
  throw InputError("unknown material '" + name + "' (defined: " + (known.empty() ? "none" : known) + ")");
}

void Simulation::set_interaction(MaterialId ma, MaterialId mb, const Interaction& in) {
  const int a = ma.index, b = mb.index, n = w_.material_count();
  if (a < 0 || b < 0 || a >= n || b >= n)
    throw InputError("interaction refers to material index " + std::to_string(std::max(a, b)) + " but only " +
                     std::to_string(n) + " materials are defined");
  const std::string pair = "interaction '" + w_.materials[a].name + "'-'" + w_.materials[b].name + "'";
  // the values were range-checked where they were read (a scene's [[interaction]], an experiment's
  // inputs); what is checked here is what the law needs of them
  assert(in.restitution > 0.05 && in.restitution <= 1.0 && in.friction >= 0.0 && in.rolling_friction >= 0.0);
  contact_model().check(in, pair + " (contact model " + w_.contact_model + ")");
  for (auto [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
    w_.interactions[p][q] = in;
    w_.interaction_given[p][q] = true;
    w_.pair_law[p * n + q] = make_pair_law(w_.materials[p], w_.materials[q], in);
  }
}

WallId Simulation::wall_index(const std::string& name) const {
  std::string known;
  for (std::size_t k = 0; k < w_.walls.size(); ++k) {
    if (w_.walls[k].name == name) return WallId(static_cast<int>(k));
    known += (known.empty() ? "" : ", ") + w_.walls[k].name;
  }
  throw InputError("no wall named '" + name + "' (walls: " + (known.empty() ? "none" : known) + ")");
}

Wall& Simulation::wall_at(WallId id, const char* command) {
  const int wall = id.index;
  if (wall < 0 || wall >= static_cast<int>(w_.walls.size()))
    throw InputError(std::string(command) + ": no wall with index " + std::to_string(wall));
  return w_.walls[wall];
}

void Simulation::open_hole_at(WallId wall, double t) {
  Wall& w = wall_at(wall, "open_hole");
  if (!w.has_hole) throw InputError("open_hole: wall '" + w.name + "' has no hole to open");
  w.hole_open_time = t;
  lists_changed();
}

void Simulation::remove_wall_at(WallId wall, double t) {
  wall_at(wall, "remove_wall").remove_time = t;
  lists_changed();
}

void Simulation::move_wall(WallId wall, const Vec3& velocity, double t, double stop) {
  Wall& w = wall_at(wall, "move_wall");
  w.point += w.motion.displacement(t);  // keep where earlier motion took it
  w.motion = {velocity, t, stop};
  lists_changed();
}

void Simulation::stop_wall_at(WallId wall, double t) {
  wall_at(wall, "stop_wall").motion.stop = t;
  lists_changed();
}

void Simulation::set_skin(double skin) {
  check_positive("neighbour", "skin", skin);
  w_.settings.skin = skin;
  w_.skin = skin;
  lists_changed();
}

void Simulation::shake_box(const Vec3& amplitude, double frequency, double t, int cycles) {
  if (!finite(amplitude) || !(frequency > 0) || !std::isfinite(frequency) || !std::isfinite(t) || cycles < 0)
    throw InputError("shake_box: need a finite amplitude, a finite frequency > 0, a finite start and cycles >= 0");
  w_.shaking = {amplitude, frequency, t, t + cycles / frequency};
}

void Simulation::set_contact_model(const std::string& name) {
  const ContactModel& m = find_contact_model(name);
  const int n = w_.material_count();
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b)
      if (w_.interaction_given[a][b])
        m.check(w_.interactions[a][b], "interaction '" + w_.materials[a].name + "'-'" + w_.materials[b].name +
                                           "' (contact model " + name + ")");
  w_.contact_model = name;
}

WallId Simulation::add_wall(Wall w) {
  if (w.material < 0 || w.material >= w_.material_count())
    throw InputError("wall '" + w.name + "': material index " + std::to_string(w.material) + " is not defined");
  if (w.kind == WallKind::Plate) {
    check_positive("wall half width of", w.name, w.half_u);
    check_positive("wall half height of", w.name, w.half_v);
  }
  if (w.kind == WallKind::Cylinder) {
    check_positive("cylinder radius of", w.name, w.radius);
    check_positive("cylinder length of", w.name, w.length);
  }
  w_.walls.push_back(std::move(w));
  w_.wall_history.emplace_back(w_.particles.size());
  w_.wall_touching.emplace_back(w_.particles.size(), 0);
  w_.wall_candidates.emplace_back();
  w_.wall_offset_ref.push_back(w_.walls.back().motion.displacement(w_.time));
  w_.forces_valid = false;
  prepared_ = false;
  return WallId(static_cast<int>(w_.walls.size() - 1));
}

std::vector<std::int64_t> Simulation::add_particles(const std::vector<ParticleSpec>& specs) {
  auto& P = w_.particles;
  const std::size_t n0 = P.size();
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const auto& s = specs[k];
    const std::string who = "particle " + std::to_string(k) + " of this insertion";
    if (!(s.radius > 0.0) || !std::isfinite(s.radius))
      throw InputError(who + ": radius " + fmt(s.radius) + " m must be a finite number > 0");
    if (s.material < 0 || s.material >= w_.material_count())
      throw InputError(who + ": material index " + std::to_string(s.material) + " is not defined (" +
                       std::to_string(w_.material_count()) + " materials)");
    if (!finite(s.x) || !finite(s.v) || !finite(s.omega)) throw InputError(who + ": non-finite position or velocity");
    if (!w_.domain.contains(s.x))
      throw InputError(who + ": position (" + fmt(s.x.x) + ", " + fmt(s.x.y) + ", " + fmt(s.x.z) +
                       ") m is outside the domain");
    if (w_.dt > 0.0) {
      const double tr = rayleigh_time(w_.materials[s.material], s.radius);
      if (w_.dt > w_.settings.max_rayleigh_fraction * tr)
        throw InputError(who + ": radius " + fmt(s.radius) + " m has Rayleigh time " + fmt(tr) +
                         " s, too short for the time step " + fmt(w_.dt) + " s already in use");
    }
  }
  // Refuse overlaps deeper than the guard allows, among the new particles and with the old ones.
  {
    std::vector<Vec3> x(P.x);
    std::vector<double> r(P.radius);
    for (const auto& s : specs) {
      x.push_back(s.x);
      r.push_back(s.radius);
    }
    double rmax = 0.0;
    for (double q : r) rmax = std::max(rmax, q);
    CellGrid grid;
    grid.build(x, w_.domain, 2.0 * rmax);
    PairList probe;
    build_pair_list(x, r, 0.0, w_.domain, grid, probe);
    for (int i = 0; i + 1 < static_cast<int>(probe.offset.size()); ++i)
      for (int k = probe.offset[i]; k < probe.offset[i + 1]; ++k) {
        const int j = probe.partner[k];
        if (static_cast<std::size_t>(j) < n0) continue;  // both old: their business
        Vec3 d = x[i] - x[j];
        if (!probe.shift.empty()) d += probe.shift[k];
        const double overlap = r[i] + r[j] - norm(d);
        const double ratio = overlap / std::min(r[i], r[j]);
        if (ratio > w_.settings.max_overlap_fraction) {
          auto name = [&](int q) {
            return static_cast<std::size_t>(q) < n0 ? "existing particle id " + std::to_string(P.id[q])
                                                    : "new particle " + std::to_string(q - n0);
          };
          throw InputError("overlapping particles: " + name(i) + " and " + name(j) + " overlap by " +
                           fmt(100.0 * ratio) + " % of the smaller radius (limit " +
                           fmt(100.0 * w_.settings.max_overlap_fraction) + " %)");
        }
      }
  }
  std::vector<std::int64_t> ids;
  P.resize(n0 + specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const auto& s = specs[k];
    const std::size_t i = n0 + k;
    const double m = w_.materials[s.material].density * (4.0 / 3.0) * M_PI * s.radius * s.radius * s.radius;
    P.id[i] = w_.next_id++;
    P.material[i] = s.material;
    P.radius[i] = s.radius;
    P.mass[i] = m;
    P.inv_mass[i] = 1.0 / m;
    P.inv_inertia[i] = 1.0 / (0.4 * m * s.radius * s.radius);
    P.x[i] = s.x;
    P.v[i] = s.v;
    P.omega[i] = s.omega;
    P.force[i] = {};
    P.torque[i] = {};
    P.x_origin[i] = s.x;
    ids.push_back(P.id[i]);
  }
  for (auto& h : w_.wall_history) h.resize(P.size());
  for (auto& f : w_.wall_touching) f.resize(P.size(), 0);
  w_.forces_valid = false;
  lists_changed();
  return ids;
}

void Simulation::add_observer(int every_n_steps, Observer f) {
  if (every_n_steps <= 0) throw InputError("observer interval must be >= 1 step, got " + std::to_string(every_n_steps));
  observers_.emplace_back(every_n_steps, std::move(f));
}

void Simulation::check_interactions() const {
  std::vector<bool> used(w_.materials.size(), false), wall_used(w_.materials.size(), false);
  for (int m : w_.particles.material) used[m] = true;
  for (const auto& w : w_.walls) wall_used[w.material] = true;
  for (std::size_t a = 0; a < used.size(); ++a) {
    if (!used[a]) continue;
    for (std::size_t b = 0; b < used.size(); ++b)
      if ((used[b] || wall_used[b]) && !w_.interaction_given[a][b])
        throw InputError("no interaction is defined for materials '" + w_.materials[a].name + "' and '" +
                         w_.materials[b].name + "': give its restitution, friction and rolling_friction");
  }
}

double Simulation::time_step() {
  if (w_.dt > 0.0) return w_.dt;
  const auto& P = w_.particles;
  if (P.size() == 0) throw InputError("cannot choose a time step: there are no particles");
  double tr_min = INFINITY, r_min = 0.0;
  int mat_min = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double tr = rayleigh_time(w_.materials[P.material[i]], P.radius[i]);
    if (tr < tr_min) {
      tr_min = tr;
      r_min = P.radius[i];
      mat_min = P.material[i];
    }
  }
  const Settings& s = w_.settings;
  if (s.dt > 0.0) {
    if (s.dt > s.max_rayleigh_fraction * tr_min)
      throw InputError("time step " + fmt(s.dt) + " s is " + fmt(s.dt / tr_min) + " of the Rayleigh time " +
                       fmt(tr_min) + " s of the smallest particle (radius " + fmt(r_min) + " m, material '" +
                       w_.materials[mat_min].name + "'); the limit is " + fmt(s.max_rayleigh_fraction) +
                       ": lower dt or leave it unset to use " + fmt(s.rayleigh_fraction) + " of the Rayleigh time");
    w_.dt = s.dt;
  } else {
    if (!(s.rayleigh_fraction > 0.0 && s.rayleigh_fraction <= s.max_rayleigh_fraction))
      throw InputError("rayleigh_fraction " + fmt(s.rayleigh_fraction) + " must be in (0, " +
                       fmt(s.max_rayleigh_fraction) + "]");
    w_.dt = s.rayleigh_fraction * tr_min;
  }
  return w_.dt;
}

int default_thread_count() {
  if (const char* env = std::getenv("OMP_NUM_THREADS")) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (end != env && n > 0) return static_cast<int>(n);
  }
  return omp_get_num_procs();
}

int bounded_thread_count(int requested) {
  const int want = requested > 0 ? requested : default_thread_count();
  return std::max(1, std::min(want, omp_get_num_procs()));
}

void Simulation::prepare() {
  // threads = 0 means OMP_NUM_THREADS where that is set, else all cores; set explicitly every time,
  // so that one Simulation's choice never leaks into another's through OpenMP's global default
  // (the neighbour build uses it).
  const int want = bounded_thread_count(w_.settings.threads);
  omp_set_num_threads(want);
  if (want != threads_ || static_cast<int>(queued_.size()) != want) {  // per-thread scratch follows the count
    threads_ = want;
    queued_.resize(threads_);
    worst_.resize(threads_);
    wall_worst_.resize(threads_);
    wall_touch_scratch_.resize(threads_);
    touch_scratch_.resize(threads_);
    batch_scratch_.resize(threads_);
    for (auto& b : batch_scratch_)
      if (!b) b = std::make_unique<ContactBatch>();
    law_batch_scratch_.resize(threads_);
    for (auto& b : law_batch_scratch_)
      if (!b) b = std::make_unique<LawBatch>();
    times_.thread_work.assign(threads_, 0.0);
    times_.thread_wait.assign(threads_, 0.0);
    if (prepared_) set_chunks();
  }
  if (prepared_) return;
  check_interactions();
  time_step();
  if (w_.skin <= 0.0) {
    w_.skin = w_.settings.skin > 0.0 ? w_.settings.skin : 0.5 * w_.particles.max_radius();
  }
  for (int a = 0; a < 3; ++a)
    if (w_.domain.periodic[a]) {
      const double need = 2.0 * (2.0 * w_.particles.max_radius() + w_.skin);
      if (w_.domain.length(a) <= need)
        throw InputError("periodic axis " + std::to_string(a) + ": length " + fmt(w_.domain.length(a)) +
                         " m must exceed 2 (2 R_max + skin) = " + fmt(need) + " m");
    }
  if (w_.x_ref.size() != w_.particles.size())
    rebuild();
  else
    set_chunks();
  prepared_ = true;
}

// ---------------------------------------------------------------- neighbours

void Simulation::set_chunks() {
  // Contiguous slot ranges of about equal cost: a row costs 1 (the slot), + 1 per listed pair
  // (the overlap test) + kContactCost per pair that touched at the last rebuild's positions
  // (gather, law, scatter: about 6 overlap tests, measured on a drainage). The cost is taken from
  // x_ref, which is part of the World, so a restored run splits the slots exactly as the
  // uninterrupted one did (the split fixes the summation order).
  constexpr double kContactCost = 6.0;
  const auto& P = w_.particles;
  const auto& L = w_.pairs;
  const int n = static_cast<int>(P.size());
  chunk_.assign(threads_ + 1, n);
  chunk_[0] = 0;
  if (threads_ == 1 || n == 0) return;
  const bool have_ref = w_.x_ref.size() == P.size() && L.offset.size() == P.size() + 1;
  std::vector<double> cost(n + 1, 0.0);  // prefix sums
  for (int i = 0; i < n; ++i) {
    double c = 1.0;
    if (have_ref) {
      const int r0 = L.offset[i], r1 = L.offset[i + 1];
      c += r1 - r0;
      for (int k = r0; k < r1; ++k) {
        const int j = L.partner[k];
        Vec3 d = w_.x_ref[i] - w_.x_ref[j];
        if (!L.shift.empty()) d += L.shift[k];
        const double rs = P.radius[i] + P.radius[j];
        if (norm2(d) < rs * rs) c += kContactCost;
      }
    }
    cost[i + 1] = cost[i] + c;
  }
  int i = 0;
  for (int t = 1; t < threads_; ++t) {
    const double target = cost[n] * t / threads_;
    while (i < n && cost[i] < target) ++i;
    chunk_[t] = i;
  }
}

std::size_t Simulation::remove_particles(const std::function<bool(const World&, int)>& remove) {
  const int n = static_cast<int>(w_.particles.size());
  std::vector<char> drop(n, 0);
  std::size_t count = 0;
  for (int i = 0; i < n; ++i)
    if (remove(w_, i)) {
      drop[i] = 1;
      ++count;
    }
  if (count == 0) return 0;
  if (!prepared_) prepare();
  rebuild(&drop);
  w_.forces_valid = false;  // the remaining particles lost contacts
  return count;
}

void Simulation::rebuild(const std::vector<char>* drop) {
  auto t0 = Clock::now();
  auto& P = w_.particles;
  const int n = static_cast<int>(P.size());
  const double cutoff = 2.0 * P.max_radius() + w_.skin;

  // 1. Removal (sinks, leaving the domain) and spatial sorting give one permutation.
  std::vector<char> keep(n, 1);
  bool any_removed = false;
  for (int i = 0; i < n; ++i) {
    int sink = drop && (*drop)[i] ? -2 : -3;  // -3: stays
    for (std::size_t s = 0; sink == -3 && s < w_.sinks.size(); ++s)
      if (w_.sinks[s].contains(P.x[i])) sink = static_cast<int>(s);
    if (sink == -3 && !w_.domain.contains(P.x[i])) sink = -1;
    if (sink != -3) {
      keep[i] = 0;
      any_removed = true;
      w_.removed.push_back({w_.time, P.id[i], P.mass[i], sink});
    }
  }
  const bool sort_now = sort_requested_ || (w_.settings.sort_every > 0 && w_.rebuilds % w_.settings.sort_every == 0);
  sort_requested_ = false;
  std::vector<int> old_of_new;
  bool permuted = false;
  CellGrid grid;
  if (sort_now || any_removed) {
    old_of_new.reserve(n);
    for (int i = 0; i < n; ++i)
      if (keep[i]) old_of_new.push_back(i);
    if (sort_now) {
      grid.build(P.x, w_.domain, cutoff);
      const auto& cell = grid.cell_of();
      std::stable_sort(old_of_new.begin(), old_of_new.end(), [&](int a, int b) { return cell[a] < cell[b]; });
    }
    bool identity = static_cast<int>(old_of_new.size()) == n;
    for (int i = 0; identity && i < n; ++i) identity = old_of_new[i] == i;
    permuted = !identity;  // an empty permutation is a real one: every particle left
  }
  if (permuted) {
    P.for_each_array([&](auto& a) { permute(a, old_of_new); });
    for (auto& h : w_.wall_history) permute(h, old_of_new);
    for (auto& f : w_.wall_touching) permute(f, old_of_new);
  }
  // 2. Fresh list from the current positions; history carried over.
  grid.build(P.x, w_.domain, cutoff);
  PairList fresh;
  build_pair_list(P.x, P.radius, w_.skin, w_.domain, grid, fresh);
  if (!permuted) {
    std::vector<int> id(P.size());
    std::iota(id.begin(), id.end(), 0);
    carry_history(w_.pairs, id, fresh);
  } else {
    carry_history(w_.pairs, old_of_new, fresh);
  }
  w_.pairs = std::move(fresh);
  w_.x_ref = P.x;

  // 3. Wall candidates: slots whose sphere is within a skin of the wall.
  for (std::size_t k = 0; k < w_.walls.size(); ++k) {
    const Wall& wall = w_.walls[k];
    const Vec3 off = wall.motion.displacement(w_.time);
    w_.wall_offset_ref[k] = off;
    auto& cand = w_.wall_candidates[k];
    cand.clear();
    if (!wall.active(w_.time)) continue;
    for (int i = 0; i < static_cast<int>(P.size()); ++i)
      if (wall_touch(wall, off, false, P.x[i], P.radius[i]).overlap > -w_.skin) cand.push_back(i);
  }
  ++w_.rebuilds;
  set_chunks();
  times_.neighbour += seconds_since(t0);
}

// ---------------------------------------------------------------- forces

forces::ParticleArrays Simulation::particle_arrays() {
  auto& P = w_.particles;
  return {P.x.data(),    P.v.data(),        P.omega.data(), P.radius.data(),
          P.mass.data(), P.material.data(), P.force.data(), P.torque.data()};
}

void Simulation::contact_forces(bool periodic, double half_kick) {
  auto& P = w_.particles;
  auto& L = w_.pairs;
  const ContactModel& model = contact_model();
  const forces::Laws laws{w_.pair_law.data(), w_.material_count(), w_.dt, w_.settings.max_overlap_fraction,
                          model.batch,        model.law_batch};
  const forces::ParticleArrays pa = particle_arrays();
  // The pairs' rows are derived where the list is made (its build, a checkpoint's reading); formed
  // here too should a list have come another way.
  if (L.row.size() != L.partner.size()) L.index_rows();
  const forces::PairArrays la{L.offset.data(),
                              L.partner.data(),
                              L.row.data(),
                              periodic ? L.shift.data() : nullptr,
                              L.touching.data(),
                              L.history.data(),
                              forces::prefetch_pair_histories(L.partner.size())};
  std::int64_t contacts = 0, wall_contacts_sum = 0;
#pragma omp parallel num_threads(threads_) reduction(+ : contacts, wall_contacts_sum)
  {
    const auto t_start = Clock::now();
    const int t = omp_get_thread_num();
    const int lo = chunk_[t], hi = chunk_[t + 1];
    auto& queue = queued_[t];
    queue.clear();
    Worst worst;
    forces::start_forces(pa.force, pa.torque, pa.mass, lo, hi, w_.settings.gravity - w_.shaking.acceleration(w_.time));
    // Pass 1: which pairs overlap (sim/force_kernels.hpp), into this thread's list.
    auto& touch_list = touch_scratch_[t];
    const int pairs_here = L.offset[hi] - L.offset[lo];
    if (touch_list.size() < static_cast<std::size_t>(pairs_here)) touch_list.resize(pairs_here);
    const int m = forces::pair_overlaps(la, pa, lo, hi, touch_list.data());
    const std::int64_t touching = m;
    // Pass 2, in blocks: gather the pairs' state into the batch, evaluate the law in SIMD lanes
    // (contact/contact_batch.hpp), scatter histories, forces and torques back in list order.
    forces::pair_contacts(la, pa, laws, touch_list.data(), m, hi, *batch_scratch_[t], queue, worst);
    worst_[t] = worst;
    Worst wall_worst;
    const std::int64_t wall_contacts = wall_forces(t, lo, hi, laws, pa, wall_worst);
    wall_worst_[t] = wall_worst;
    contacts += touching;
    wall_contacts_sum += wall_contacts;
    // The contributions queued for this thread's slots by earlier threads, in thread and queue
    // order (the order a serial pass over the queues would apply them), then the closing half
    // kick of the step, while this thread's forces are still in its cache.
    const auto t_done = Clock::now();
#pragma omp barrier
    const auto t_resumed = Clock::now();
    for (int u = 0; u < t; ++u)
      for (const Queued& q : queued_[u])
        if (q.j >= lo && q.j < hi) {
          P.force[q.j] += q.f;
          P.torque[q.j] += q.t;
        }
    if (half_kick > 0.0)
      forces::half_kick(pa.v, pa.omega, pa.force, pa.torque, P.inv_mass.data(), P.inv_inertia.data(), lo, hi,
                        half_kick);
    times_.thread_work[t] += std::chrono::duration<double>(t_done - t_start).count() + seconds_since(t_resumed);
    times_.thread_wait[t] += std::chrono::duration<double>(t_resumed - t_done).count();
  }
  last_pair_contacts_ = contacts;
  last_contacts_ = contacts + wall_contacts_sum;
}

std::int64_t Simulation::wall_forces(int t, int lo, int hi, const forces::Laws& laws, const forces::ParticleArrays& pa,
                                     Worst& worst) {
  // The wall contacts of the slots [lo, hi), which thread t owns: no other thread writes them here.
  std::int64_t contacts = 0;
  auto& list = touch_scratch_[t];
  auto& touches = wall_touch_scratch_[t];
  LawBatch& B = *law_batch_scratch_[t];
  if (laws.nmat == 1)
    for (int c = 0; c < LawBatch::kSize; ++c) B.set_law(c, w_.pair_law[0]);  // every lane, every wall
  for (std::size_t k = 0; k < w_.walls.size(); ++k) {
    const Wall& wall = w_.walls[k];
    if (!wall.active(w_.time)) continue;
    const auto& cand = w_.wall_candidates[k];  // ascending slots
    const int q0 = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), lo) - cand.begin());
    const int q1 = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), hi) - cand.begin());
    if (list.size() < static_cast<std::size_t>(q1 - q0)) list.resize(q1 - q0);
    if (touches.size() < static_cast<std::size_t>(q1 - q0)) touches.resize(q1 - q0);
    const forces::WallState ws{&wall,
                               static_cast<int>(k),
                               wall.motion.displacement(w_.time),
                               wall.motion.velocity_at(w_.time),
                               wall.hole_open(w_.time),
                               w_.wall_history[k].data(),
                               w_.wall_touching[k].data()};
    contacts += forces::wall_contacts(ws, pa, laws, cand.data(), q0, q1, list.data(), touches.data(), B, worst);
  }
  return contacts;
}

void Simulation::compute_forces(bool update_history, double half_kick) {
  auto t0 = Clock::now();
  // The set-up pass (forces for a state whose forces are unknown) must not advance any history.
  std::vector<ContactHistory> saved_pairs;
  std::vector<std::uint8_t> saved_touching;
  std::vector<std::vector<ContactHistory>> saved_walls;
  std::vector<std::vector<std::uint8_t>> saved_wall_touching;
  if (!update_history) {
    saved_pairs = w_.pairs.history;
    saved_touching = w_.pairs.touching;
    saved_walls = w_.wall_history;
    saved_wall_touching = w_.wall_touching;
  }
  contact_forces(w_.domain.any_periodic(), half_kick);
  for (const auto& wv : worst_)
    if (wv.ratio > w_.settings.max_overlap_fraction) overlap_failure(wv.i, wv.j, false, wv.ratio);
  Worst wall_worst;  // the worst over the threads; the lowest thread on a tie
  for (const auto& wv : wall_worst_)
    if (wv.ratio > wall_worst.ratio) wall_worst = wv;
  if (wall_worst.i >= 0) overlap_failure(wall_worst.i, wall_worst.j, true, wall_worst.ratio);
  if (!update_history) {
    w_.pairs.history.swap(saved_pairs);
    w_.pairs.touching.swap(saved_touching);
    w_.wall_history.swap(saved_walls);
    w_.wall_touching.swap(saved_wall_touching);
  }
  w_.forces_valid = true;
  times_.force += seconds_since(t0);
}

void Simulation::overlap_failure(int i, int j, bool wall, double ratio) const {
  const auto& P = w_.particles;
  std::ostringstream s;
  s.precision(4);
  s << "unstable at step " << w_.step << " (t = " << w_.time << " s): particle id " << P.id[i] << " (radius "
    << P.radius[i] << " m, speed " << norm(P.v[i]) << " m/s) overlaps ";
  if (wall)
    s << "wall '" << w_.walls[j].name << "'";
  else
    s << "particle id " << P.id[j] << " (radius " << P.radius[j] << " m, speed " << norm(P.v[j]) << " m/s)";
  s << " by " << 100.0 * ratio << " % of the radius (limit " << 100.0 * w_.settings.max_overlap_fraction << " %). ";
  if (w_.step == 0) {  // before any motion: the placement, not the time step (issue 30 item 21)
    if (wall)
      s << "This is the starting state: the particles were placed inside wall '" << w_.walls[j].name
        << "' (a plane's normal points into the domain, towards the particles: check its point and normal, and that "
           "the insertion region lies on the open side of every wall).";
    else
      s << "This is the starting state: the particles were placed overlapping (check the insertion or the "
           "packing file).";
    throw SimulationError(s.str(), w_.step);
  }
  const double tr = rayleigh_time(w_.materials[P.material[i]], P.radius[i]);
  s << "Likely cause: the time step " << w_.dt << " s (" << w_.dt / tr
    << " of this particle's Rayleigh time) is too large for the stiffness (Young's modulus "
    << w_.materials[P.material[i]].youngs_modulus
    << " Pa) at this impact speed, or particles were placed overlapping, or a wall moved into them.";
  throw SimulationError(s.str(), w_.step);
}

// ---------------------------------------------------------------- time integration

void Simulation::step() {
  const auto t_step = Clock::now();
  prepare();
  auto& P = w_.particles;
  const int n = static_cast<int>(P.size());
  const double dt = w_.dt, half = 0.5 * dt;
  if (!w_.forces_valid) compute_forces(false, 0.0);

  auto t0 = Clock::now();
  const double limit2 = 0.25 * w_.skin * w_.skin;
  bool need_rebuild = false, bad = false;
  int bad_slot = -1;
  // Each thread its share of the slots (as schedule(static) splits them), through the clone of
  // sim/force_kernels.hpp; a slot's update does not depend on the others, so the split changes no bit.
#pragma omp parallel num_threads(threads_) reduction(|| : need_rebuild, bad)
  {
    const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int lo = static_cast<int>(n * t / nt), hi = static_cast<int>(n * (t + 1) / nt);
    const int r = forces::kick_drift(P.x.data(), P.v.data(), P.omega.data(), P.force.data(), P.torque.data(),
                                     P.inv_mass.data(), P.inv_inertia.data(), w_.x_ref.data(), lo, hi, dt, limit2);
    if (r & 1) need_rebuild = true;
    if (r & 2) bad = true;
  }
  w_.time += dt;
  ++w_.step;
  times_.integrate += seconds_since(t0);
  if (bad) {
    for (int i = 0; i < n; ++i)
      if (!finite(P.x[i])) {
        bad_slot = i;
        break;
      }
    std::ostringstream s;
    s.precision(4);
    s << "non-finite state at step " << w_.step << " (t = " << w_.time << " s): particle id "
      << (bad_slot >= 0 ? P.id[bad_slot] : -1)
      << " has a NaN or infinite position. Likely cause: a time step too large for the contact stiffness ("
      << "dt = " << dt << " s), or invalid input forces.";
    throw SimulationError(s.str(), w_.step);
  }
  for (std::size_t k = 0; k < w_.walls.size() && !need_rebuild; ++k)
    if (norm2(w_.walls[k].motion.displacement(w_.time) - w_.wall_offset_ref[k]) > limit2) need_rebuild = true;
  if (need_rebuild) rebuild();

  compute_forces(true, half);  // with the closing half kick

  const int m = static_cast<int>(P.size());
  times_.particle_steps += static_cast<double>(m);
  times_.stepping += seconds_since(t_step);
  for (auto& [every, f] : observers_)
    if (w_.step % every == 0) f(w_);
  check_cancelled(w_.step);  // core/cancel.hpp: a caller's stop request ends the run after this step
}

void Simulation::run_steps(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) step();
}

void Simulation::run_for(double duration) {
  const double dt = time_step();
  run_steps(static_cast<std::int64_t>(std::llround(duration / dt)));
}

bool Simulation::run_until(const std::function<bool(const World&)>& done, double max_duration, int check_every) {
  const double dt = time_step();
  const std::int64_t max_steps = static_cast<std::int64_t>(std::llround(max_duration / dt));
  for (std::int64_t k = 0; k < max_steps; ++k) {
    step();
    // Checked on the global step count, so that a resumed run stops at the same step.
    if (w_.step % check_every == 0 && done(w_)) return true;
  }
  return done(w_);
}

// ---------------------------------------------------------------- observables

double Simulation::kinetic_energy() const {
  const auto& P = w_.particles;
  double e = 0.0;
  for (std::size_t i = 0; i < P.size(); ++i)
    e += 0.5 * P.mass[i] * norm2(P.v[i]) + 0.5 / P.inv_inertia[i] * norm2(P.omega[i]);
  return e;
}

double Simulation::max_speed() const {
  double v2 = 0.0;
  for (const auto& v : w_.particles.v) v2 = std::max(v2, norm2(v));
  return std::sqrt(v2);
}

std::int64_t Simulation::contact_count() const { return last_contacts_; }

}  // namespace demcal

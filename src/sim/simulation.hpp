// SPDX-License-Identifier: GPL-3.0-or-later
// The step loop: velocity Verlet for translation and rotation (LIGGGHTS fix nve/sphere ordering,
// contact-model.md section 6), gravity, pair and wall contacts, neighbour rebuilds with a skin,
// spatial sorting, sink removal, stability guards and observer hooks.
//
// Threads: forces are computed over contiguous slot ranges, one per thread, balanced by estimated
// cost (listed pairs and the pairs touching at the last rebuild). Pair contacts are evaluated in
// SIMD blocks (contact/contact_batch.hpp); a slot's wall contacts by the thread that owns it, in
// the same parallel region. A thread writes the force of a slot only if it owns that slot; a
// contribution to a partner owned by a later thread is queued and applied after the parallel
// loop in a fixed order. The result is
// race-free and bit-reproducible for a given thread count (not across thread counts: the summation
// order at range boundaries differs).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_batch.hpp"
#include "contact/registry.hpp"
#include "sim/force_kernels.hpp"
#include "sim/ids.hpp"
#include "sim/world.hpp"

namespace demcal {

struct ParticleSpec {
  Vec3 x{};
  double radius = 0.0;
  int material = 0;
  Vec3 v{};
  Vec3 omega{};
};

// Wall-clock seconds spent in each phase since the simulation was created.
struct PhaseTimes {
  double neighbour = 0.0;
  double force = 0.0;           // contacts and gravity, with the closing half kick of each step
  double integrate = 0.0;       // the opening half kick and drift
  double stepping = 0.0;        // all of step(), observers excluded
  double particle_steps = 0.0;  // sum over steps of the particle count
  // Per thread of the force pass (since the thread count was last set): its own work (its slots'
  // pairs and walls, then the contributions queued for them and the half kick) and its wait at the
  // pass's barrier for the slowest thread; a balanced split waits little (bench prints both).
  std::vector<double> thread_work, thread_wait;
};

// Threads used when settings.threads is 0: OMP_NUM_THREADS where it is set to a positive number
// (so that a batch job or the test runner can share the cores), else every core of the machine.
int default_thread_count();
// The threads a run uses for `requested` (0: default_thread_count()): at most the machine's cores.
// More OpenMP threads than cores only slow a run down, and past a few thousand the OpenMP runtime
// crashes (issue 30 item 17: -t 100000 ended in SIGSEGV); the command line notes the bound.
int bounded_thread_count(int requested);

class Simulation {
 public:
  using Observer = std::function<void(const World&)>;

  Simulation() = default;
  explicit Simulation(World world) : w_(std::move(world)) {}

  // --- scene set-up (validated; errors are InputError naming the offending item) ---
  void set_domain(const Domain& d);
  void set_settings(const Settings& s) { w_.settings = s; }
  MaterialId add_material(const Material& m);
  MaterialId material_index(const std::string& name) const;
  // The pair's interaction. Its values were range-checked where they were read (a scene's
  // [[interaction]], an experiment's inputs); InputError for an unknown material or for what the
  // contact model lacks (its registry row's check).
  void set_interaction(MaterialId a, MaterialId b, const Interaction& in);
  // The contact law (a name of contact/registry.cpp); every interaction given so far and later is
  // checked against what the law needs. InputError for an unknown name or a missing parameter.
  void set_contact_model(const std::string& name);
  const ContactModel& contact_model() const { return find_contact_model(w_.contact_model); }
  WallId add_wall(Wall w);
  void add_sink(const SinkRegion& s) { w_.sinks.push_back(s); }
  std::vector<std::int64_t> add_particles(const std::vector<ParticleSpec>& specs);
  // Removes the particles for which remove(world, slot) holds (recorded with sink index -2).
  // Returns how many were removed.
  std::size_t remove_particles(const std::function<bool(const World&, int)>& remove);

  // --- wall commands: each keeps the neighbour and wall-candidate lists consistent itself (the
  // next step rebuilds them), so no caller has to remember to. `wall` is a handle from add_wall or
  // wall_index; InputError names a wall that does not exist or cannot do what is asked.
  WallId wall_index(const std::string& name) const;
  void open_hole_at(WallId wall, double t);  // the wall's hole (its trapdoor gate) is open from t on
  void remove_wall_at(WallId wall, double t);
  // From t, the wall moves at `velocity` until `stop`, starting from where earlier motion took it.
  void move_wall(WallId wall, const Vec3& velocity, double t, double stop);
  void stop_wall_at(WallId wall, double t);  // holds it where it is at t
  // From t, the whole box (every wall at once) shakes for `cycles` whole cycles of the acceleration
  // amplitude w^2 sin(w (t' - t)), w = 2 pi frequency (world.hpp BoxShaking), in the box's frame.
  void shake_box(const Vec3& amplitude, double frequency, double t, int cycles);
  // The next neighbour rebuild also sorts the slots spatially (after many particles were appended).
  void sort_at_next_rebuild() { sort_requested_ = true; }
  // The neighbour skin from now on (m, finite and > 0; InputError otherwise): the next step
  // rebuilds the lists with it, as if the state had been made with it (`demcal bench --skin`, to
  // time a state on the skin another code is given).
  void set_skin(double skin);

  // --- running ---
  void step();
  void run_steps(std::int64_t n);
  void run_for(double duration);
  // Runs until done(world) holds (checked every check_every steps) or max_duration has passed.
  // Returns whether done() was met.
  bool run_until(const std::function<bool(const World&)>& done, double max_duration, int check_every = 100);
  void add_observer(int every_n_steps, Observer f);
  void clear_observers() { observers_.clear(); }

  // --- inspection ---
  const World& world() const { return w_; }
  World& mutable_world() { return w_; }  // for checkpoint restore and tests
  double time_step();                    // fixes dt (and skin) if not done yet
  // Forgets the fixed dt: the next step chooses it again from the settings (dt or
  // rayleigh_fraction), e.g. a packing made at one time step and run at another.
  void reset_time_step() { w_.dt = 0.0; }
  double kinetic_energy() const;  // translational + rotational, J
  double max_speed() const;
  std::int64_t contact_count() const;  // pair + wall contacts with overlap > 0 at the last force pass
  std::int64_t pair_contact_count() const { return last_pair_contacts_; }
  const PhaseTimes& phase_times() const { return times_; }
  int threads() const { return threads_; }

 private:
  // After a wall command, appended particles or a new skin: the next step rebuilds the neighbour
  // and wall-candidate lists.
  void lists_changed() {
    w_.x_ref.clear();
    prepared_ = false;
  }
  Wall& wall_at(WallId wall, const char* command);
  void prepare();
  void check_interactions() const;
  void rebuild(const std::vector<char>* drop = nullptr);
  // Forces for the current positions; half_kick > 0 also applies the step's closing half kick
  // (v += half_kick F / m, omega likewise) in the same parallel region.
  void compute_forces(bool update_history, double half_kick);
  // Pair and wall contacts in one parallel region: each thread its slot range (set_chunks).
  void contact_forces(bool periodic, double half_kick);
  [[noreturn]] void overlap_failure(int i, int j_or_wall, bool wall, double ratio) const;
  void set_chunks();

  using Queued = forces::Queued;
  using Worst = forces::Worst;
  forces::ParticleArrays particle_arrays();
  // The walls' contacts of slots [lo, hi) (thread `thread`'s), with contact_forces' laws and arrays;
  // returns the contacts.
  std::int64_t wall_forces(int thread, int lo, int hi, const forces::Laws& laws, const forces::ParticleArrays& pa,
                           Worst& worst);

  World w_;
  std::vector<std::pair<int, Observer>> observers_;
  std::vector<int> chunk_;  // thread t owns slots [chunk_[t], chunk_[t+1])
  std::vector<std::vector<Queued>> queued_;
  std::vector<Worst> worst_, wall_worst_;
  std::vector<std::vector<WallTouch>> wall_touch_scratch_;
  std::vector<std::vector<int>> touch_scratch_;               // per thread: the touching pairs of its slots
  std::vector<std::unique_ptr<ContactBatch>> batch_scratch_;  // per thread: the SIMD block
  std::vector<std::unique_ptr<LawBatch>> law_batch_scratch_;  // per thread: the walls' SIMD block
  std::int64_t last_contacts_ = 0;
  std::int64_t last_pair_contacts_ = 0;
  int threads_ = 1;
  bool prepared_ = false;
  bool sort_requested_ = false;
  PhaseTimes times_;
};

}  // namespace demcal

// SPDX-License-Identifier: GPL-3.0-or-later
#include "sim/force_kernels.hpp"

#include <algorithm>

#include "core/dispatch.hpp"

namespace demcal::forces {

namespace {

// Each body below is written once and compiled per clone (DEMCAL_KERNEL_CLONES). Arrays are read
// and written through local pointers: GCC would otherwise reload each array's address after every
// store into the block, which may alias any double as far as it knows. (Where a loop needs GCC to
// know that the arrays do not overlap, to vectorise it, restrict is on the body's parameters:
// GCC ignores it on local pointers.)

// The per-slot loops (the force reset, the kicks, the drift) are written component by component on
// the arrays' doubles, each the same operations in the same order as the Vec3 expressions they
// replace (a + s * b, componentwise; norm2 as (x x + y y) + z z): GCC vectorises them so, and not a
// loop that assigns a Vec3 ("more than one data ref in stmt").

[[gnu::always_inline]] inline void start_forces_body(Vec3* __restrict force, Vec3* __restrict torque,
                                                     const double* __restrict mass, int lo, int hi, const Vec3& g) {
  double* f = &force[0].x;
  double* t = &torque[0].x;
  const double gx = g.x, gy = g.y, gz = g.z;
  for (int i = lo; i < hi; ++i) {
    const double m = mass[i];
    f[3 * i] = m * gx, f[3 * i + 1] = m * gy, f[3 * i + 2] = m * gz;
    t[3 * i] = 0.0, t[3 * i + 1] = 0.0, t[3 * i + 2] = 0.0;
  }
}

[[gnu::always_inline]] inline int pair_overlaps_body(const PairArrays& l, const ParticleArrays& p, int lo, int hi,
                                                     int* list, int* row) {
  // (Through local pointers: a store to the one-byte flags may alias anything.)
  const int* offset = l.offset;
  const int* partner = l.partner;
  const Vec3* shift = l.shift;
  std::uint8_t* flag = l.touching;
  const Vec3* x = p.x;
  const double* radius = p.radius;
  int* out = list;
  int* out_row = row;
  const bool periodic = shift != nullptr;
  int m = 0;
  for (int i = lo; i < hi; ++i) {
    const Vec3 xi = x[i];
    const double ri = radius[i];
    for (int k = offset[i], k1 = offset[i + 1]; k < k1; ++k) {
      const int j = partner[k];
      Vec3 d = xi - x[j];
      if (periodic) d += shift[k];
      const double rsum = ri + radius[j];
      const bool now = norm2(d) < rsum * rsum;
      out[m] = 2 * k + flag[k];
      out_row[m] = i;
      flag[k] = now;
      m += now;
    }
  }
  return m;
}

// kPrefetch (PairArrays::prefetch_history): what the gather of a contact kAhead on will load (its
// history, the partner's position, velocity and spin) and what the scatter of this one will
// write (the partner's force and torque) is prefetched.
constexpr int kAhead = 16;
template <bool kPrefetch>
[[gnu::always_inline]] inline void pair_block_loop(const PairArrays& l, const ParticleArrays& pa, const Laws& laws,
                                                   const int* list_in, const int* row_in, int m, int hi,
                                                   ContactBatch& B, std::vector<Queued>& queue, Worst& worst) {
  const int* partner = l.partner;
  const Vec3* shift = l.shift;
  ContactHistory* history = l.history;
  const Vec3* x = pa.x;
  const Vec3* v = pa.v;
  const Vec3* omega = pa.omega;
  const double* radius = pa.radius;
  const double* mass = pa.mass;
  const int* material = pa.material;
  Vec3* force = pa.force;
  Vec3* torque = pa.torque;
  const int* list = list_in;
  const int* row = row_in;
  const bool periodic = shift != nullptr;
  const bool single_material = laws.nmat == 1;
  const int nmat = laws.nmat;
  const double overlap_limit = laws.overlap_limit;
  if (single_material)
    for (int c = 0; c < ContactBatch::kSize; ++c) B.set_law(c, laws.pair_law[0]);  // every lane, once
  for (int b0 = 0; b0 < m; b0 += ContactBatch::kSize) {
    const int nb = std::min(ContactBatch::kSize, m - b0);
    for (int c = 0; c < nb; ++c) {
      if (kPrefetch && b0 + c + kAhead < m) {
        // kAhead contacts on: both lines of the history, and the partner's position and spins
        const int ka = list[b0 + c + kAhead] >> 1, ja = partner[ka];
        const char* h = reinterpret_cast<const char*>(history + ka);
        __builtin_prefetch(h, 1), __builtin_prefetch(h + sizeof(ContactHistory) - 1, 1);
        __builtin_prefetch(x + ja), __builtin_prefetch(v + ja), __builtin_prefetch(omega + ja);
      }
      const int e = list[b0 + c], k = e >> 1, i = row[b0 + c], j = partner[k];
      if (kPrefetch) __builtin_prefetch(force + j, 1), __builtin_prefetch(torque + j, 1);  // for the scatter
      Vec3 d = x[i] - x[j];
      if (periodic) d += shift[k];
      const Vec3 vr = v[i] - v[j];
      B.dx[c] = d.x, B.dy[c] = d.y, B.dz[c] = d.z;
      B.ri[c] = radius[i], B.rj[c] = radius[j], B.mi[c] = mass[i], B.mj[c] = mass[j];
      B.vx[c] = vr.x, B.vy[c] = vr.y, B.vz[c] = vr.z;
      B.wix[c] = omega[i].x, B.wiy[c] = omega[i].y, B.wiz[c] = omega[i].z;
      B.wjx[c] = omega[j].x, B.wjy[c] = omega[j].y, B.wjz[c] = omega[j].z;
      if (!single_material) B.set_law(c, laws.pair_law[material[i] * nmat + material[j]]);
      // a new contact starts with no memory
      const ContactHistory h = (e & 1) ? history[k] : ContactHistory{};
      B.sx[c] = h.spring.x, B.sy[c] = h.spring.y, B.sz[c] = h.spring.z;
      B.mx[c] = h.rolling_torque.x, B.my[c] = h.rolling_torque.y, B.mz[c] = h.rolling_torque.z;
    }
    laws.batch(B, nb, laws.dt);
    for (int c = 0; c < nb; ++c) {
      const int k = list[b0 + c] >> 1, i = row[b0 + c], j = partner[k];
      history[k] = {{B.sx[c], B.sy[c], B.sz[c]}, {B.mx[c], B.my[c], B.mz[c]}};
      if (B.near_limit(c, overlap_limit)) {  // rare: the exact ratio, kept for the error
        const double ratio = B.overlap_ratio(c);
        if (ratio > overlap_limit && ratio > worst.ratio) worst = {ratio, i, j, false};
      }
      const Vec3 f{B.fx[c], B.fy[c], B.fz[c]};
      const Vec3 tj{B.tjx[c], B.tjy[c], B.tjz[c]};
      force[i] += f;
      torque[i] += Vec3{B.tix[c], B.tiy[c], B.tiz[c]};
      if (j < hi) {
        force[j] -= f;
        torque[j] += tj;
      } else {
        queue.push_back({j, -1.0 * f, tj});
      }
    }
  }
}

[[gnu::always_inline]] inline void pair_contacts_body(const PairArrays& l, const ParticleArrays& pa, const Laws& laws,
                                                      const int* list, const int* row, int m, int hi, ContactBatch& B,
                                                      std::vector<Queued>& queue, Worst& worst) {
  if (l.prefetch_history)
    pair_block_loop<true>(l, pa, laws, list, row, m, hi, B, queue, worst);
  else
    pair_block_loop<false>(l, pa, laws, list, row, m, hi, B, queue, worst);
}

[[gnu::always_inline]] inline int wall_contacts_body(const WallState& w, const ParticleArrays& pa, const Laws& laws,
                                                     const int* cand_in, int q0, int q1, int* list_out,
                                                     WallTouch* touches_out, LawBatch& B, Worst& worst) {
  const Wall& wall = *w.wall;
  const Vec3* x = pa.x;
  const Vec3* v = pa.v;
  const Vec3* omega = pa.omega;
  const double* radius = pa.radius;
  const double* mass = pa.mass;
  const int* material = pa.material;
  Vec3* force = pa.force;
  Vec3* torque = pa.torque;
  ContactHistory* hist = w.history;
  std::uint8_t* flag = w.touching;
  const int* cand = cand_in;
  int* list = list_out;
  WallTouch* touch = touches_out;
  const bool single_material = laws.nmat == 1;
  const double limit = laws.overlap_limit;
  // Pass 1, branch-free: who touches; a contact that starts again starts with no memory
  // (LIGGGHTS primitive walls reset the history at separation: the same thing). A plane's test
  // is wall_touch's own arithmetic, inline and out of its switch.
  int m = 0;
  if (wall.kind == WallKind::Plane) {
    const Vec3 p = wall.point + w.offset, n = wall.normal;
    for (int q = q0; q < q1; ++q) {
      const int i = cand[q];
      const double overlap = radius[i] - dot(x[i] - p, n);
      list[m] = 2 * i + flag[i];
      touch[m] = {n, overlap};
      flag[i] = overlap > 0.0;
      m += overlap > 0.0;
    }
  } else {
    for (int q = q0; q < q1; ++q) {
      const int i = cand[q];
      const WallTouch tw = wall_touch(wall, w.offset, w.hole_open, x[i], radius[i]);
      const bool now = tw.overlap > 0.0;
      list[m] = 2 * i + flag[i];
      touch[m] = tw;
      flag[i] = now;
      m += now;
    }
  }
  // Pass 2, in blocks: each contact's geometry (the per-contact path's), the law in SIMD lanes
  // (contact/contact_batch.hpp's LawBatch), histories, forces and torques back in list order.
  for (int e0 = 0; e0 < m; e0 += LawBatch::kSize) {
    const int nb = std::min(LawBatch::kSize, m - e0);
    for (int c = 0; c < nb; ++c) {
      const int e = list[e0 + c], i = e >> 1;
      const WallTouch& tw = touch[e0 + c];
      const ContactGeometry geo = wall_geometry(tw.n, tw.overlap, radius[i], mass[i], v[i], omega[i], w.velocity);
      // a contact that starts again starts with no memory
      B.set_state(c, geo, (e & 1) ? hist[i] : ContactHistory{});
      if (!single_material) B.set_law(c, laws.pair_law[material[i] * laws.nmat + wall.material]);
    }
    laws.law_batch(B, nb, laws.dt);
    for (int c = 0; c < nb; ++c) {
      const int i = list[e0 + c] >> 1;
      const WallTouch& tw = touch[e0 + c];
      const double ri = radius[i];
      if (tw.overlap > limit * ri && tw.overlap / ri > worst.ratio) worst = {tw.overlap / ri, i, w.wall_index, true};
      hist[i] = B.history(c);
      const ContactResult r = B.result(c, tw.n);
      force[i] += r.force_i;
      torque[i] -= lever_arm(ri, tw.overlap) * cross(tw.n, r.tangential) + r.rolling;
    }
  }
  return m;
}

// W slots at a time on the arrays' doubles: 3W doubles, three vectors of W, whose per-slot scale
// (h / m) is spread by shuffles (W = 4: [s0 s0 s0 s1] [s1 s1 s2 s2] [s2 s3 s3 s3]; W = 2: [s0 s0]
// [s0 s1] [s1 s1]); each element is the same product and sum as the scalar loop's, so the bits are
// the same. GCC vector types: one source for every clone. W = 4 for the AVX2 and AVX-512 clones,
// W = 2 for SSE2, whose registers hold 2 (4 there would split each vector in two and cross the
// halves in every shuffle).
template <int W>
struct Slots;
template <>
struct Slots<4> {
  using V = double __attribute__((vector_size(32)));
  using M = long long __attribute__((vector_size(32)));
  [[gnu::always_inline]] static V splat(double a) { return V{a, a, a, a}; }
  [[gnu::always_inline]] static void spread(V s, V& s0, V& s1, V& s2) {
    s0 = __builtin_shuffle(s, M{0, 0, 0, 1}), s1 = __builtin_shuffle(s, M{1, 1, 2, 2}),
    s2 = __builtin_shuffle(s, M{2, 3, 3, 3});
  }
  // the squares of the 3W doubles, q0 = [x0 y0 z0 x1], q1 = [y1 z1 x2 y2], q2 = [z2 x3 y3 z3],
  // regrouped into the x, y and z of the W slots
  [[gnu::always_inline]] static void regroup(V q0, V q1, V q2, V& qx, V& qy, V& qz) {
    const V a01 = __builtin_shuffle(q0, q1, M{0, 3, 6, 0}), b01 = __builtin_shuffle(q0, q1, M{1, 4, 7, 0}),
            c01 = __builtin_shuffle(q0, q1, M{2, 5, 0, 0});
    qx = __builtin_shuffle(a01, q2, M{0, 1, 2, 5}), qy = __builtin_shuffle(b01, q2, M{0, 1, 2, 6}),
    qz = __builtin_shuffle(c01, q2, M{0, 1, 4, 7});
  }
};
template <>
struct Slots<2> {
  using V = double __attribute__((vector_size(16)));
  using M = long long __attribute__((vector_size(16)));
  [[gnu::always_inline]] static V splat(double a) { return V{a, a}; }
  [[gnu::always_inline]] static void spread(V s, V& s0, V& s1, V& s2) {
    s0 = __builtin_shuffle(s, M{0, 0}), s1 = s, s2 = __builtin_shuffle(s, M{1, 1});
  }
  // q0 = [x0 y0], q1 = [z0 x1], q2 = [y1 z1]
  [[gnu::always_inline]] static void regroup(V q0, V q1, V q2, V& qx, V& qy, V& qz) {
    qx = __builtin_shuffle(q0, q1, M{0, 3}), qy = __builtin_shuffle(q0, q2, M{1, 2}),
    qz = __builtin_shuffle(q1, q2, M{0, 3});
  }
};

template <class V>
[[gnu::always_inline]] inline V load_v(const double* p) {
  V r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}
template <class V>
[[gnu::always_inline]] inline void store_v(double* p, V r) {
  __builtin_memcpy(p, &r, sizeof r);
}

// a += s * b for the 3W doubles of W slots at a (and b), s the W slots' scales
template <int W>
[[gnu::always_inline]] inline void axpy_slots(double* a, const double* b, typename Slots<W>::V s) {
  using V = typename Slots<W>::V;
  V s0, s1, s2;
  Slots<W>::spread(s, s0, s1, s2);
  store_v(a, load_v<V>(a) + s0 * load_v<V>(b));
  store_v(a + W, load_v<V>(a + W) + s1 * load_v<V>(b + W));
  store_v(a + 2 * W, load_v<V>(a + 2 * W) + s2 * load_v<V>(b + 2 * W));
}

template <int W>
[[gnu::always_inline]] inline void half_kick_body(Vec3* __restrict v_io, Vec3* __restrict omega_io,
                                                  const Vec3* __restrict force, const Vec3* __restrict torque,
                                                  const double* __restrict inv_mass,
                                                  const double* __restrict inv_inertia, int lo, int hi, double h) {
  using V = typename Slots<W>::V;
  const double* f = &force[0].x;
  const double* t = &torque[0].x;
  double* v = &v_io[0].x;
  double* w = &omega_io[0].x;
  const V hw = Slots<W>::splat(h);
  int i = lo;
  for (; i + W <= hi; i += W) {
    axpy_slots<W>(v + 3 * i, f + 3 * i, hw * load_v<V>(inv_mass + i));
    axpy_slots<W>(w + 3 * i, t + 3 * i, hw * load_v<V>(inv_inertia + i));
  }
  for (; i < hi; ++i) {
    const double sm = h * inv_mass[i], si = h * inv_inertia[i];
    v[3 * i] += sm * f[3 * i], v[3 * i + 1] += sm * f[3 * i + 1], v[3 * i + 2] += sm * f[3 * i + 2];
    w[3 * i] += si * t[3 * i], w[3 * i + 1] += si * t[3 * i + 1], w[3 * i + 2] += si * t[3 * i + 2];
  }
}

// (restrict on the parameters: GCC ignores it on local pointers)
template <int W>
[[gnu::always_inline]] inline int kick_drift_body(Vec3* __restrict x_io, Vec3* __restrict v_io,
                                                  Vec3* __restrict omega_io, const Vec3* __restrict force_in,
                                                  const Vec3* __restrict torque_in, const double* __restrict inv_mass,
                                                  const double* __restrict inv_inertia, const Vec3* __restrict x_ref_in,
                                                  int lo, int hi, double dt, double limit2) {
  using V = typename Slots<W>::V;
  using M = typename Slots<W>::M;
  double* x = &x_io[0].x;
  double* v = &v_io[0].x;
  double* w = &omega_io[0].x;
  const double* f = &force_in[0].x;
  const double* t = &torque_in[0].x;
  const double* r = &x_ref_in[0].x;
  const double half = 0.5 * dt;
  const V half_w = Slots<W>::splat(half), dt_w = Slots<W>::splat(dt);
  const V limit_w = Slots<W>::splat(limit2), huge_w = Slots<W>::splat(1e300);
  M rebuild_w = {}, bad_w = {};
  int i = lo;
  for (; i + W <= hi; i += W) {
    double* xi = x + 3 * i;
    double* vi = v + 3 * i;
    axpy_slots<W>(vi, f + 3 * i, half_w * load_v<V>(inv_mass + i));  // v += (dt/2) F / m
    axpy_slots<W>(xi, vi, dt_w);                                     // x += dt v (the same scale for all)
    axpy_slots<W>(w + 3 * i, t + 3 * i, half_w * load_v<V>(inv_inertia + i));
    // |x - x_ref|^2 per slot as norm2 forms it, (ex ex + ey ey) + ez ez
    const V e0 = load_v<V>(xi) - load_v<V>(r + 3 * i), e1 = load_v<V>(xi + W) - load_v<V>(r + 3 * i + W),
            e2 = load_v<V>(xi + 2 * W) - load_v<V>(r + 3 * i + 2 * W);
    V qx, qy, qz;
    Slots<W>::regroup(e0 * e0, e1 * e1, e2 * e2, qx, qy, qz);
    const V d2 = qx + qy + qz;
    rebuild_w |= d2 > limit_w;
    bad_w |= ~(d2 < huge_w);  // NaN or inf
  }
  bool need_rebuild = false, bad = false;
  for (int c = 0; c < W; ++c) need_rebuild |= rebuild_w[c] != 0, bad |= bad_w[c] != 0;
  for (; i < hi; ++i) {
    const double sm = half * inv_mass[i], si = half * inv_inertia[i];
    const double vx = v[3 * i] + sm * f[3 * i], vy = v[3 * i + 1] + sm * f[3 * i + 1],
                 vz = v[3 * i + 2] + sm * f[3 * i + 2];
    v[3 * i] = vx, v[3 * i + 1] = vy, v[3 * i + 2] = vz;
    const double px = x[3 * i] + dt * vx, py = x[3 * i + 1] + dt * vy, pz = x[3 * i + 2] + dt * vz;
    x[3 * i] = px, x[3 * i + 1] = py, x[3 * i + 2] = pz;
    w[3 * i] += si * t[3 * i], w[3 * i + 1] += si * t[3 * i + 1], w[3 * i + 2] += si * t[3 * i + 2];
    const double ex = px - r[3 * i], ey = py - r[3 * i + 1], ez = pz - r[3 * i + 2];
    const double d2 = ex * ex + ey * ey + ez * ez;
    need_rebuild |= d2 > limit2;
    bad |= !(d2 < 1e300);  // NaN or inf
  }
  return (need_rebuild ? 1 : 0) | (bad ? 2 : 0);
}

}  // namespace

DEMCAL_KERNEL_CLONES(void, start_forces, start_forces_body,
                     (Vec3 * force, Vec3* torque, const double* mass, int lo, int hi, const Vec3& g),
                     (force, torque, mass, lo, hi, g))
DEMCAL_KERNEL_CLONES(int, pair_overlaps, pair_overlaps_body,
                     (const PairArrays& l, const ParticleArrays& p, int lo, int hi, int* list, int* row),
                     (l, p, lo, hi, list, row))
DEMCAL_KERNEL_CLONES(void, pair_contacts, pair_contacts_body,
                     (const PairArrays& l, const ParticleArrays& p, const Laws& laws, const int* list, const int* row,
                      int m, int hi, ContactBatch& b, std::vector<Queued>& queue, Worst& worst),
                     (l, p, laws, list, row, m, hi, b, queue, worst))
DEMCAL_KERNEL_CLONES(int, wall_contacts, wall_contacts_body,
                     (const WallState& w, const ParticleArrays& p, const Laws& laws, const int* cand, int q0, int q1,
                      int* list, WallTouch* touches, LawBatch& b, Worst& worst),
                     (w, p, laws, cand, q0, q1, list, touches, b, worst))
DEMCAL_KERNEL_CLONES_EACH(void, half_kick, half_kick_body<4>, half_kick_body<4>, half_kick_body<2>,
                          (Vec3 * v, Vec3* omega, const Vec3* force, const Vec3* torque, const double* inv_mass,
                           const double* inv_inertia, int lo, int hi, double h),
                          (v, omega, force, torque, inv_mass, inv_inertia, lo, hi, h))
DEMCAL_KERNEL_CLONES_EACH(int, kick_drift, kick_drift_body<4>, kick_drift_body<4>, kick_drift_body<2>,
                          (Vec3 * x, Vec3* v, Vec3* omega, const Vec3* force, const Vec3* torque,
                           const double* inv_mass, const double* inv_inertia, const Vec3* x_ref, int lo, int hi,
                           double dt, double limit2),
                          (x, v, omega, force, torque, inv_mass, inv_inertia, x_ref, lo, hi, dt, limit2))

}  // namespace demcal::forces

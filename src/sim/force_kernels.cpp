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
                                                     int* list) {
  // (Through local pointers: a store to the one-byte flags may alias anything.)
  const int* offset = l.offset;
  const int* partner = l.partner;
  const Vec3* shift = l.shift;
  std::uint8_t* flag = l.touching;
  const Vec3* x = p.x;
  const double* radius = p.radius;
  int* out = list;
  const bool periodic = shift != nullptr;
  const int* pair_row = l.row;
  int m = 0;
  // Each position's x and y loaded as one pair (fewer loads: this loop is bound by them), the
  // arithmetic the Vec3 code's, element by element: (dx dx + dy dy) + dz dz.
  using H = double __attribute__((vector_size(16)));
  const double* xd = &x[0].x;
  const double* sd = periodic ? &shift[0].x : nullptr;
  for (int k = offset[lo], k1 = offset[hi]; k < k1; ++k) {
    const int i = pair_row[k], j = partner[k];
    const double* a = xd + 3L * i;
    const double* b = xd + 3L * j;
    H pa, pb;
    __builtin_memcpy(&pa, a, sizeof pa), __builtin_memcpy(&pb, b, sizeof pb);
    H dxy = pa - pb;
    double dz = a[2] - b[2];
    if (periodic) {
      H s;
      __builtin_memcpy(&s, sd + 3L * k, sizeof s);
      dxy += s, dz += sd[3L * k + 2];
    }
    const H q = dxy * dxy;
    const double rsum = radius[i] + radius[j];
    const bool now = (q[0] + q[1]) + dz * dz < rsum * rsum;
    out[m] = 2 * k + flag[k];
    flag[k] = now;
    m += now;
  }
  return m;
}

// The gather W contacts at a time (W = 4, the x86-64-v3 and v4 clones; SSE2's gathers one at a
// time, as two at a time was slower there by up to 5 %, results/bench/gather_lanes.md): each
// Vec3-like triple of the W slots (at base + at[u]) loaded as its x, y pair
// and its z, the pairs transposed into the lanes' x and y vectors by shuffles, and each vector
// stored into the block at once, where the scalar gather stored every double on its own. The
// lanes' arithmetic (x_i - x_j, the periodic shift, v_i - v_j) is the scalar code's, element by
// element: the same bits.
template <int W>
struct GatherLanes;
template <>
struct GatherLanes<4> {
  using V = double __attribute__((vector_size(32)));
  using H = double __attribute__((vector_size(16)));
  using M = long long __attribute__((vector_size(32)));
  [[gnu::always_inline]] static void triple(const double* base, const long* at, V& X, V& Y, V& Z) {
    H a, b, c, d;
    __builtin_memcpy(&a, base + at[0], sizeof a), __builtin_memcpy(&b, base + at[1], sizeof b);
    __builtin_memcpy(&c, base + at[2], sizeof c), __builtin_memcpy(&d, base + at[3], sizeof d);
    const V ac = __builtin_shufflevector(a, c, 0, 1, 2, 3), bd = __builtin_shufflevector(b, d, 0, 1, 2, 3);
    X = __builtin_shufflevector(ac, bd, 0, 4, 2, 6), Y = __builtin_shufflevector(ac, bd, 1, 5, 3, 7);
    Z = V{base[at[0] + 2], base[at[1] + 2], base[at[2] + 2], base[at[3] + 2]};
  }
  [[gnu::always_inline]] static V one(const double* a, const int* at) {
    return V{a[at[0]], a[at[1]], a[at[2]], a[at[3]]};
  }
};

template <class V>
[[gnu::always_inline]] inline void put(double* p, V r) {
  __builtin_memcpy(p, &r, sizeof r);
}

// kPrefetch (PairArrays::prefetch_history): what the gather of a contact kAhead on will load (its
// history, the partner's position, velocity and spin) and what the scatter of this one will
// write (the partner's force and torque) is prefetched.
constexpr int kAhead = 16;
template <bool kPrefetch, int W>
[[gnu::always_inline]] inline void pair_block_loop(const PairArrays& l, const ParticleArrays& pa, const Laws& laws,
                                                   const int* list_in, int m, int hi, ContactBatch& B,
                                                   std::vector<Queued>& queue, Worst& worst) {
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
  const int* row = l.row;
  const bool periodic = shift != nullptr;
  const bool single_material = laws.nmat == 1;
  const int nmat = laws.nmat;
  const double overlap_limit = laws.overlap_limit;
  if (single_material)
    for (int c = 0; c < ContactBatch::kSize; ++c) B.set_law(c, laws.pair_law[0]);  // every lane, once
  const double* xd = &x[0].x;
  const double* vd = &v[0].x;
  const double* wd = &omega[0].x;
  const double* hd = reinterpret_cast<const double*>(history);
  const double* sd = periodic ? &shift[0].x : nullptr;
  static_assert(sizeof(ContactHistory) == 6 * sizeof(double) && sizeof(Vec3) == 3 * sizeof(double));
  for (int b0 = 0; b0 < m; b0 += ContactBatch::kSize) {
    const int nb = std::min(ContactBatch::kSize, m - b0);
    int c = 0;
    if constexpr (W > 1) {  // the SSE2 clone (W = 1) gathers one contact at a time: faster there
      using G = GatherLanes<W>;
      using V = typename G::V;
      using M = typename G::M;
      for (; c + W <= nb; c += W) {
        int ii[W], jj[W];
        long i3[W], j3[W], k3[W], k6[W];
        M fresh;
        for (int u = 0; u < W; ++u) {
          if (kPrefetch && b0 + c + u + kAhead < m) {
            const int ka = list[b0 + c + u + kAhead] >> 1, ja = partner[ka];
            const char* h = reinterpret_cast<const char*>(history + ka);
            __builtin_prefetch(h, 1), __builtin_prefetch(h + sizeof(ContactHistory) - 1, 1);
            __builtin_prefetch(x + ja), __builtin_prefetch(v + ja), __builtin_prefetch(omega + ja);
          }
          const int e = list[b0 + c + u], k = e >> 1, i = row[k], j = partner[k];
          if (kPrefetch) __builtin_prefetch(force + j, 1), __builtin_prefetch(torque + j, 1);  // for the scatter
          ii[u] = i, jj[u] = j;
          i3[u] = 3L * i, j3[u] = 3L * j, k3[u] = 3L * k, k6[u] = 6L * k;
          fresh[u] = (e & 1) ? -1 : 0;  // a new contact starts with no memory
          if (!single_material) B.set_law(c + u, laws.pair_law[material[i] * nmat + material[j]]);
        }
        V ax, ay, az, bx, by, bz;
        // the carried histories first (their indices are then free), and +0.0 for a new contact (as ContactHistory{})
        auto keep = [&](V h) { return (V)((M)h & fresh); };
        G::triple(hd, k6, ax, ay, az);
        put(B.sx + c, keep(ax)), put(B.sy + c, keep(ay)), put(B.sz + c, keep(az));
        for (int u = 0; u < W; ++u) k6[u] += 3;
        G::triple(hd, k6, ax, ay, az);
        put(B.mx + c, keep(ax)), put(B.my + c, keep(ay)), put(B.mz + c, keep(az));
        put(B.ri + c, G::one(radius, ii)), put(B.rj + c, G::one(radius, jj));
        put(B.mi + c, G::one(mass, ii)), put(B.mj + c, G::one(mass, jj));
        G::triple(xd, i3, ax, ay, az), G::triple(xd, j3, bx, by, bz);
        V dx = ax - bx, dy = ay - by, dz = az - bz;
        if (periodic) {
          G::triple(sd, k3, ax, ay, az);
          dx += ax, dy += ay, dz += az;
        }
        put(B.dx + c, dx), put(B.dy + c, dy), put(B.dz + c, dz);
        G::triple(vd, i3, ax, ay, az), G::triple(vd, j3, bx, by, bz);
        put(B.vx + c, ax - bx), put(B.vy + c, ay - by), put(B.vz + c, az - bz);
        G::triple(wd, i3, ax, ay, az), G::triple(wd, j3, bx, by, bz);
        put(B.wix + c, ax), put(B.wiy + c, ay), put(B.wiz + c, az);
        put(B.wjx + c, bx), put(B.wjy + c, by), put(B.wjz + c, bz);
      }
    }
    for (; c < nb; ++c) {
      if (kPrefetch && b0 + c + kAhead < m) {
        // kAhead contacts on: both lines of the history, and the partner's position and spins
        const int ka = list[b0 + c + kAhead] >> 1, ja = partner[ka];
        const char* h = reinterpret_cast<const char*>(history + ka);
        __builtin_prefetch(h, 1), __builtin_prefetch(h + sizeof(ContactHistory) - 1, 1);
        __builtin_prefetch(x + ja), __builtin_prefetch(v + ja), __builtin_prefetch(omega + ja);
      }
      const int e = list[b0 + c], k = e >> 1, i = row[k], j = partner[k];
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
      const int k = list[b0 + c] >> 1, i = row[k], j = partner[k];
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

template <int W>
[[gnu::always_inline]] inline void pair_contacts_body(const PairArrays& l, const ParticleArrays& pa, const Laws& laws,
                                                      const int* list, int m, int hi, ContactBatch& B,
                                                      std::vector<Queued>& queue, Worst& worst) {
  if (l.prefetch_history)
    pair_block_loop<true, W>(l, pa, laws, list, m, hi, B, queue, worst);
  else
    pair_block_loop<false, W>(l, pa, laws, list, m, hi, B, queue, worst);
}

// A wall block's geometry in lanes: lane c holds the contact's n, overlap, R (r_eff), m (m_eff),
// and v_i in tx, ty, tz and omega_i in wx, wy, wz; these become wall_geometry's v_n, v_tr and
// omega_rel (wall velocity vw), each formed by its operations in its order, so the bits are its.
[[gnu::always_inline]] inline void wall_geometry_lanes(LawBatch& B, int nb, const Vec3& vw) {
  const double wvx = vw.x, wvy = vw.y, wvz = vw.z;
#pragma GCC ivdep
  for (int c = 0; c < nb; ++c) {
    const double nx = B.nx[c], ny = B.ny[c], nz = B.nz[c], overlap = B.overlap[c], r = B.r_eff[c];
    const double vrx = B.tx[c] - wvx, vry = B.ty[c] - wvy, vrz = B.tz[c] - wvz;
    const double v_n = vrx * nx + vry * ny + vrz * nz;
    const double arm = r - 0.5 * overlap;
    const double wx = B.wx[c], wy = B.wy[c], wz = B.wz[c];
    const double cwx = arm * wx, cwy = arm * wy, cwz = arm * wz;
    B.v_n[c] = v_n;
    B.tx[c] = (vrx - v_n * nx) + (ny * cwz - nz * cwy);
    B.ty[c] = (vry - v_n * ny) + (nz * cwx - nx * cwz);
    B.tz[c] = (vrz - v_n * nz) + (nx * cwy - ny * cwx);
    const double s = arm / (r - overlap);
    B.wx[c] = s * wx, B.wy[c] = s * wy, B.wz[c] = s * wz;
  }
}

// A wall block's force on i, f_n n + F_t (LawBatch::result), and the torque taken from i,
// lever_arm(R, overlap) (n x F_t) + M, in lanes.
[[gnu::always_inline]] inline void wall_results_lanes(LawBatch& B, int nb) {
#pragma GCC ivdep
  for (int c = 0; c < nb; ++c) {
    const double nx = B.nx[c], ny = B.ny[c], nz = B.nz[c], f_n = B.f_n[c];
    const double ftx = B.ftx[c], fty = B.fty[c], ftz = B.ftz[c];
    B.fx[c] = f_n * nx + ftx, B.fy[c] = f_n * ny + fty, B.fz[c] = f_n * nz + ftz;
    const double arm = B.r_eff[c] - 0.5 * B.overlap[c];
    B.qx[c] = arm * (ny * ftz - nz * fty) + B.rx[c];
    B.qy[c] = arm * (nz * ftx - nx * ftz) + B.ry[c];
    B.qz[c] = arm * (nx * fty - ny * ftx) + B.rz[c];
  }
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
  // Pass 2, in blocks: the contacts' state into the block, their geometry in SIMD lanes (what
  // wall_geometry forms, operation for operation), the law in lanes (contact/contact_batch.hpp's
  // LawBatch), the force and torque in lanes (what LawBatch::result and the lever arm give), then
  // histories, forces and torques back in list order.
  for (int e0 = 0; e0 < m; e0 += LawBatch::kSize) {
    const int nb = std::min(LawBatch::kSize, m - e0);
    for (int c = 0; c < nb; ++c) {
      const int e = list[e0 + c], i = e >> 1;
      const WallTouch& tw = touch[e0 + c];
      B.nx[c] = tw.n.x, B.ny[c] = tw.n.y, B.nz[c] = tw.n.z, B.overlap[c] = tw.overlap;
      B.r_eff[c] = radius[i], B.m_eff[c] = mass[i];
      B.tx[c] = v[i].x, B.ty[c] = v[i].y, B.tz[c] = v[i].z;              // v_i, until the geometry
      B.wx[c] = omega[i].x, B.wy[c] = omega[i].y, B.wz[c] = omega[i].z;  // omega_i, until the geometry
      // a contact that starts again starts with no memory
      const ContactHistory h = (e & 1) ? hist[i] : ContactHistory{};
      B.sx[c] = h.spring.x, B.sy[c] = h.spring.y, B.sz[c] = h.spring.z;
      B.mx[c] = h.rolling_torque.x, B.my[c] = h.rolling_torque.y, B.mz[c] = h.rolling_torque.z;
      if (!single_material) B.set_law(c, laws.pair_law[material[i] * laws.nmat + wall.material]);
    }
    wall_geometry_lanes(B, nb, w.velocity);
    laws.law_batch(B, nb, laws.dt);
    wall_results_lanes(B, nb);
    for (int c = 0; c < nb; ++c) {
      const int i = list[e0 + c] >> 1;
      const double ri = B.r_eff[c], overlap = B.overlap[c];
      if (overlap > limit * ri && overlap / ri > worst.ratio) worst = {overlap / ri, i, w.wall_index, true};
      hist[i] = B.history(c);
      force[i] += Vec3{B.fx[c], B.fy[c], B.fz[c]};
      torque[i] -= Vec3{B.qx[c], B.qy[c], B.qz[c]};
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
                     (const PairArrays& l, const ParticleArrays& p, int lo, int hi, int* list), (l, p, lo, hi, list))
DEMCAL_KERNEL_CLONES_EACH(void, pair_contacts, pair_contacts_body<4>, pair_contacts_body<4>, pair_contacts_body<1>,
                          (const PairArrays& l, const ParticleArrays& p, const Laws& laws, const int* list, int m,
                           int hi, ContactBatch& b, std::vector<Queued>& queue, Worst& worst),
                          (l, p, laws, list, m, hi, b, queue, worst))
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

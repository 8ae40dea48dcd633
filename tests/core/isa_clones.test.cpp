// SPDX-License-Identifier: GPL-3.0-or-later
// Every clone of the hot kernels (core/dispatch.hpp: x86-64, x86-64-v3, x86-64-v4, as many as this
// CPU runs) gives the same bits (issue 29): the contact laws' block path on random contacts, a
// short DEM scene through the CLI (`DEMCAL_ISA=... demcal bench`, its state hash) and a PIV pair
// (every subset's displacement, shape, ZNCC and iteration count). Skipped where the build has no
// clones (native and sanitizer builds). Also: DEMCAL_ISA's bad values are refused with status 2.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "contact/registry.hpp"
#include "core/dispatch.hpp"
#include "core/error.hpp"
#include "piv/correlate.hpp"
#include "support/speckle.hpp"

using namespace demcal;

namespace {

std::vector<Isa> clones_here() {
  std::vector<Isa> v;
  for (const Isa i : kAllIsas)
    if (cpu_runs(i)) v.push_back(i);
  return v;
}

// Restores the clone the process started with.
struct IsaScope {
  Isa was = kernel_isa_level();
  ~IsaScope() { use_kernel_isa(was); }
};

ContactBatch random_batch(unsigned seed, const PairLaw& law) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), radius(0.9e-3, 1.5e-3), frac(0.0, 0.05);
  ContactBatch b{};
  for (int c = 0; c < ContactBatch::kSize; ++c) {
    const double ri = radius(rng), rj = radius(rng), dirx = u(rng), diry = u(rng), dirz = u(rng);
    const double len = std::sqrt(dirx * dirx + diry * diry + dirz * dirz), d = (ri + rj) * (1 - frac(rng));
    b.dx[c] = d * dirx / len, b.dy[c] = d * diry / len, b.dz[c] = d * dirz / len;
    b.ri[c] = ri, b.rj[c] = rj, b.mi[c] = 2650 * 4.18879 * ri * ri * ri, b.mj[c] = 2650 * 4.18879 * rj * rj * rj;
    b.vx[c] = 0.5 * u(rng), b.vy[c] = 0.5 * u(rng), b.vz[c] = 0.5 * u(rng);
    b.wix[c] = 300 * u(rng), b.wiy[c] = 300 * u(rng), b.wiz[c] = 300 * u(rng);
    b.wjx[c] = 300 * u(rng), b.wjy[c] = 300 * u(rng), b.wjz[c] = 300 * u(rng);
    b.set_law(c, law);
    const double s = c % 2 ? 1e-5 : 1e-8;  // sliding and sticking springs, capped and free torques
    b.sx[c] = s * u(rng), b.sy[c] = s * u(rng), b.sz[c] = s * u(rng);
    b.mx[c] = s * u(rng), b.my[c] = s * u(rng), b.mz[c] = s * u(rng);
  }
  return b;
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  const int rc = pclose(p);
  out += "\nrc=" + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1);
  return out;
}

}  // namespace

TEST(IsaClones, TheContactLawsGiveTheSameBitsOnEveryClone) {
  const auto isas = clones_here();
  if (isas.size() < 2) GTEST_SKIP() << "fewer than two kernel clones here (" << kernel_isa() << ")";
  IsaScope keep;
  const Material sand{"sand", 3e8, 0.3, 2650};
  for (const auto& model : contact_models()) {
    Interaction in;
    in.restitution = 0.2, in.friction = 0.4, in.rolling_friction = 0.3;
    if (model.name == "hooke_history")
      in.normal_stiffness = 2e5, in.tangential_stiffness = 6e4, in.rolling_friction = 0;
    const PairLaw l = make_pair_law(sand, sand, in);
    ContactBatch first{};
    for (std::size_t k = 0; k < isas.size(); ++k) {
      use_kernel_isa(isas[k]);
      ContactBatch b = random_batch(5, l);
      model.batch(b, ContactBatch::kSize - 3, 2.9e-6);  // a partial last vector in every clone
      if (k == 0) {
        first = b;
        continue;
      }
      EXPECT_EQ(std::memcmp(&first, &b, sizeof b), 0)
          << model.name << ": " << isa_name(isas[k]) << " differs from " << isa_name(isas[0]);
    }
  }
}

TEST(IsaClones, AShortDemSceneGivesTheSameBitsOnEveryClone) {
  const auto isas = clones_here();
  if (isas.size() < 2) GTEST_SKIP() << "fewer than two kernel clones here (" << kernel_isa() << ")";
  std::string first;
  for (const Isa i : isas) {
    // each clone settles its own packing (a cache folder of its own) and then times 150 steps
    const std::string cache = ::testing::TempDir() + "isa_clones_" + isa_name(i);
    std::filesystem::remove_all(cache);
    const std::string out =
        run("DEMCAL_ISA=" + std::string(isa_name(i)) + " " + DEMCAL_EXE +
            " bench --particles 1200 --steps 150 --settle-time 0.02 --threads 2 --cache " + cache + " 2>&1");
    ASSERT_NE(out.find("rc=0"), std::string::npos) << out;
    ASSERT_NE(out.find(std::string("kernels ") + isa_name(i)), std::string::npos) << out;
    const auto at = out.find("state hash");
    ASSERT_NE(at, std::string::npos) << out;
    const std::string hash = out.substr(at, out.find('\n', at) - at);
    if (first.empty()) first = hash;
    EXPECT_EQ(hash, first) << isa_name(i);
  }
}

TEST(IsaClones, PivGivesTheSameBitsOnEveryClone) {
  const auto isas = clones_here();
  if (isas.size() < 2) GTEST_SKIP() << "fewer than two kernel clones here (" << kernel_isa() << ")";
  IsaScope keep;
  const demcal::testing::Speckle sp(160, 160, 2.0, 0.6, 3);
  const piv::Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, 1.0, 1);
  const piv::Image def = sp.render(
      [](double x, double y, double& u, double& v) { u = 1.3 + 0.01 * (x - 80), v = -0.7 + 0.004 * (y - 80); }, 1.0, 2);
  piv::PivSettings s;
  s.subset = 25, s.step = 10;
  s.roi = {20, 20, 139, 139, {}, {}};
  std::vector<piv::Subset> first;
  for (const Isa i : isas) {
    use_kernel_isa(i);
    const piv::PivField f = piv::correlate(ref, def, piv::make_grid(160, 160, s), s);
    ASSERT_GT(f.valid_count(), 50) << isa_name(i);
    if (first.empty()) {
      first = f.subsets;
      continue;
    }
    ASSERT_EQ(f.subsets.size(), first.size());
    int differ = 0;
    for (std::size_t k = 0; k < first.size(); ++k) {
      const auto &a = first[k], &b = f.subsets[k];
      differ += std::memcmp(&a.u, &b.u, sizeof(double)) || std::memcmp(&a.v, &b.v, sizeof(double)) ||
                std::memcmp(&a.ux, &b.ux, sizeof(double)) || std::memcmp(&a.vy, &b.vy, sizeof(double)) ||
                std::memcmp(&a.zncc, &b.zncc, sizeof(double)) || a.iterations != b.iterations || a.flag != b.flag;
    }
    EXPECT_EQ(differ, 0) << "subsets of " << first.size() << " that differ between " << isa_name(isas[0]) << " and "
                         << isa_name(i);
  }
}

TEST(IsaClones, ABadDemcalIsaIsRefusedWithStatus2) {
  const std::string out = run(std::string("DEMCAL_ISA=avx2 ") + DEMCAL_EXE + " --version 2>&1");
  EXPECT_NE(out.find("rc=2"), std::string::npos) << out;
  EXPECT_NE(out.find("DEMCAL_ISA = 'avx2'"), std::string::npos) << out;
#if DEMCAL_HAVE_CLONES
  EXPECT_NE(out.find("expected x86-64, x86-64-v3 or x86-64-v4"), std::string::npos) << out;
  EXPECT_THROW(use_kernel_isa(static_cast<Isa>(7)), InputError);
#endif
}

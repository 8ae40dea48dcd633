// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/dispatch.hpp"

#include <cstdlib>
#include <cstring>

#include "core/error.hpp"

namespace demcal {

const char* isa_name(Isa i) {
  switch (i) {
    case Isa::X86_64_V4:
      return "x86-64-v4";
    case Isa::X86_64_V3:
      return "x86-64-v3";
    default:
      return "x86-64";
  }
}

bool cpu_runs(Isa i) {
#if DEMCAL_HAVE_CLONES
  __builtin_cpu_init();
  switch (i) {
    case Isa::X86_64_V4:
      return __builtin_cpu_supports("x86-64-v4");
    case Isa::X86_64_V3:
      return __builtin_cpu_supports("x86-64-v3");
    case Isa::X86_64:
      return true;
    default:
      return false;
  }
#else
  (void)i;
  return false;
#endif
}

namespace detail {
std::atomic<int>& isa_slot() {
  static std::atomic<int> v{-1};
  return v;
}
}  // namespace detail

namespace {

std::string supported_list() {
  std::string s;
  for (const Isa i : kAllIsas)
    if (cpu_runs(i)) s += (s.empty() ? "" : ", ") + std::string(isa_name(i));
  return s;
}

Isa resolve() {
  const char* env = std::getenv("DEMCAL_ISA");
  if (env == nullptr || *env == '\0') {
    for (const Isa i : {Isa::X86_64_V4, Isa::X86_64_V3})
      if (cpu_runs(i)) return i;
    return Isa::X86_64;
  }
#if !DEMCAL_HAVE_CLONES
  throw InputError("DEMCAL_ISA = '" + std::string(env) + "': this build has one version of its kernels (" +
                   kernel_isa() + "), none to choose; unset DEMCAL_ISA or use the portable build (DEMCAL_NATIVE=OFF)");
#else
  for (const Isa i : kAllIsas)
    if (std::strcmp(env, isa_name(i)) == 0) {
      if (!cpu_runs(i))
        throw InputError("DEMCAL_ISA = '" + std::string(env) + "': this CPU does not run " + isa_name(i) +
                         " (it runs: " + supported_list() + ")");
      return i;
    }
  throw InputError("DEMCAL_ISA = '" + std::string(env) +
                   "': expected x86-64, x86-64-v3 or x86-64-v4 (this CPU runs: " + supported_list() + ")");
#endif
}

}  // namespace

Isa kernel_isa_level() {
  std::atomic<int>& v = detail::isa_slot();
  int i = v.load(std::memory_order_relaxed);
  if (i < 0) v.store(i = static_cast<int>(resolve()), std::memory_order_relaxed);  // the same value from any thread
  return static_cast<Isa>(i);
}

void use_kernel_isa(Isa i) {
  if (!cpu_runs(i))
    throw InputError(std::string("kernel clone ") + isa_name(i) + " is not available here (" +
                     (DEMCAL_HAVE_CLONES ? "this CPU runs: " + supported_list() : kernel_isa()) + ")");
  detail::isa_slot().store(static_cast<int>(i), std::memory_order_relaxed);
}

std::string kernel_isa() {
#if DEMCAL_HAVE_CLONES
  static const char* what[] = {" (SSE2)", " (AVX2)", " (AVX-512)"};
  const Isa i = kernel_isa_level();
  std::string s = std::string(isa_name(i)) + what[static_cast<int>(i)];
  if (const char* env = std::getenv("DEMCAL_ISA"); env != nullptr && *env != '\0') s += ", from DEMCAL_ISA";
  return s;
#elif defined(DEMCAL_NATIVE_BUILD)
  return "native (-march=native)";
#else
  return "the build's target";
#endif
}

}  // namespace demcal

// SPDX-License-Identifier: GPL-3.0-or-later
// An uninitialised array of a trivial type for large per-frame data (B-spline coefficients,
// gradients): aligned to 2 MiB and, on Linux, marked for transparent huge pages, so that its first
// touch costs one page fault per 2 MiB instead of one per 4 KiB. The caller writes every element
// before reading it (in parallel, where the first touch should be spread over the threads).
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace demcal {

template <class T>
class BigBuffer {
  static_assert(std::is_trivially_default_constructible_v<T> && std::is_trivially_destructible_v<T>);

 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t n) : n_(n) {
    constexpr std::size_t kAlign = std::size_t{2} << 20;
    const std::size_t bytes = (std::max<std::size_t>(n * sizeof(T), 1) + kAlign - 1) / kAlign * kAlign;
    void* p = std::aligned_alloc(kAlign, bytes);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without it the buffer still works
#endif
    p_.reset(static_cast<T*>(p));
  }
  std::size_t size() const { return n_; }
  T* data() { return p_.get(); }
  const T* data() const { return p_.get(); }
  T& operator[](std::size_t i) { return p_[i]; }
  const T& operator[](std::size_t i) const { return p_[i]; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> p_;
  std::size_t n_ = 0;
};

}  // namespace demcal

// SPDX-License-Identifier: GPL-3.0-or-later
// Memory a job is about to need, checked before it is allocated. Linux over-commits: an allocation
// far above what the machine has does not throw std::bad_alloc but gets the process killed
// (SIGKILL, no message) when the pages are touched. Where a job's size follows from its input (an
// image's pixels), the need is compared with what the machine has available first.
#pragma once
#include <cstddef>
#include <string>

namespace demcal {

// The memory available to new allocations now (Linux: MemAvailable of /proc/meminfo; elsewhere
// the physical memory), in bytes; 0 where it cannot be told.
std::size_t available_memory_bytes();

// InputError "<what> needs about X GiB (<how>), more than the Y GiB this machine has available"
// when `bytes` exceed the available memory; nothing where it cannot be told.
void require_memory(double bytes, const std::string& what, const std::string& how);

}  // namespace demcal

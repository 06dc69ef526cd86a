// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// reserve_huge(v, n): v.reserve(n), then asks the kernel to back the reserved storage with
// transparent huge pages (madvise MADV_HUGEPAGE, Linux) before it is first written.
//
// Why: a reader's time at 10^6 elements was mostly the first-touch page faults of the arrays it
// returns (perf: 42 % of ReadMeshb/1000000 in the kernel). With 2 MiB pages there are 512 times
// fewer faults. bench_io at 10^6, three alternated runs each way on this 2-core VM (THP "madvise"):
// ReadMedit 298-305 -> 423-444 MB/s, ReadGmsh 309-314 -> 413-420, ReadMeshb 954-980 -> 1111-1124,
// ReadGmshBinary 2008-2229 -> 2420-2477; at 10^5 no change (docs/io.md). Where THP is off (or not
// Linux) this is v.reserve(n).

#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace bitemesh::detail {

inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: failure is harmless
#else
  (void)data, (void)bytes;
#endif
}

template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace bitemesh::detail

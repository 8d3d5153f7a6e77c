#pragma once
// std::vector storage aligned to 64 bytes (one cache line, one AVX-512 register), so that the
// lattice rows that LatticeBlock aligns are aligned in memory too.

#include <cstddef>
#include <new>
#include <vector>

namespace cortexflow {

template <class T, std::size_t alignment = 64> struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <class U> AlignedAllocator(const AlignedAllocator<U, alignment>& /*other*/) noexcept {}
  // The name is fixed by the standard allocator interface.
  // NOLINTNEXTLINE(readability-identifier-naming)
  template <class U> struct rebind { using other = AlignedAllocator<U, alignment>; };
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{alignment}));
  }
  void deallocate(T* p, std::size_t /*n*/) noexcept {
    ::operator delete (p, std::align_val_t{alignment});
  }
  friend bool operator==(const AlignedAllocator&, const AlignedAllocator&) { return true; }
};

template <class T> using AlignedVector = std::vector<T, AlignedAllocator<T>>;

} // namespace cortexflow

#pragma once
/// The vector register of the build's target as a GCC/Clang vector type: AVX-512's 64 bytes, AVX's
/// 32, or the 16 of SSE2 and NEON that every x86-64 and AArch64 has (GAITLAB_PORTABLE builds).
///
/// Vector arithmetic is element-wise and rounds as the scalar code does; the compiler contracts
/// a * b + c into one fused multiply-add where the target has one, for vectors and scalars alike.
/// Loads and stores go through memcpy, so a pointer needs no particular alignment.

#include <cstring>

namespace agent::simd {

#if defined(__AVX512F__)
inline constexpr int kVectorBytes = 64;
inline constexpr int kRegisters = 32;
#elif defined(__AVX__)
inline constexpr int kVectorBytes = 32;
inline constexpr int kRegisters = 16;
#else
inline constexpr int kVectorBytes = 16;
inline constexpr int kRegisters = 16;  // SSE2 has 16 (NEON 32: 16 is the count both have)
#endif

template <typename Scalar, int kBytes>
struct VectorOf {
  typedef Scalar type __attribute__((vector_size(kBytes)));
};

/// `kBytes / sizeof(Scalar)` lanes of Scalar; one register by default.
template <typename Scalar, int kBytes = kVectorBytes>
using Vector = typename VectorOf<Scalar, kBytes>::type;

/// Lanes of one register of Scalar.
template <typename Scalar>
inline constexpr int kLanes = kVectorBytes / static_cast<int>(sizeof(Scalar));

template <typename V, typename Scalar>
inline V Load(const Scalar* p) {
  V v;
  std::memcpy(&v, p, sizeof(V));
  return v;
}

template <typename V, typename Scalar>
inline void Store(Scalar* p, const V& v) {
  std::memcpy(p, &v, sizeof(V));
}

}  // namespace agent::simd

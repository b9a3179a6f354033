#pragma once
// Two doubles in one register (GCC/Clang vector extensions; SSE2 on x86-64,
// element-wise elsewhere), and what the pair kernels need of them. Kernels
// are templates on T = double or T = Lanes with the same expressions, so the
// scalar and the two-lane paths give bitwise the same numbers (SSE2 rounds
// each lane as the scalar unit does; no contraction into FMA without
// -march). Branches on data become lane_select: both sides are computed and
// the mask picks, so a lane's result does not depend on its neighbour's.
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rheo2d {

using Lanes = double __attribute__((vector_size(16)));
using LaneMask = decltype(Lanes{} < Lanes{});  // all bits set where true
using LaneInt = decltype(LaneMask{}[0] + 0);    // its 64-bit element

inline double lane_sqrt(double x) { return std::sqrt(x); }
inline Lanes lane_sqrt(Lanes x) {
#if defined(__SSE2__)
  return std::bit_cast<Lanes>(_mm_sqrt_pd(std::bit_cast<__m128d>(x)));
#else
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}
inline double lane_abs(double x) { return std::abs(x); }
inline Lanes lane_abs(Lanes x) {
  constexpr LaneInt all_but_sign = static_cast<LaneInt>(~0ull >> 1);
  const LaneMask magnitude = {all_but_sign, all_but_sign};
  return std::bit_cast<Lanes>(std::bit_cast<LaneMask>(x) & magnitude);
}
// |magnitude| with the sign of `sign` (std::copysign lane by lane).
inline double lane_copysign(double magnitude, double sign) { return std::copysign(magnitude, sign); }
inline Lanes lane_copysign(Lanes magnitude, Lanes sign) {
  constexpr LaneInt sign_bit = static_cast<LaneInt>(1ull << 63);
  const LaneMask s = {sign_bit, sign_bit};
  return std::bit_cast<Lanes>((std::bit_cast<LaneMask>(magnitude) & ~s) | (std::bit_cast<LaneMask>(sign) & s));
}
inline bool lane_not(bool m) { return !m; }
inline LaneMask lane_not(LaneMask m) { return ~m; }
inline double lane_select(bool m, double a, double b) { return m ? a : b; }
inline Lanes lane_select(LaneMask m, Lanes a, Lanes b) {
  return std::bit_cast<Lanes>((std::bit_cast<LaneMask>(a) & m) | (std::bit_cast<LaneMask>(b) & ~m));
}
template <class T>
using LaneBool = decltype(T{} < T{});

// The value x in every lane of T.
template <class T>
inline T lane_broadcast(double x) {
  if constexpr (std::is_same_v<T, double>)
    return x;
  else
    return T{x, x};
}

}  // namespace rheo2d

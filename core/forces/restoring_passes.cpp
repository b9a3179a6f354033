// The restoring forces' passes over the flowing particles: the Harmonic
// method's two (the bulk's height sums and counts, then the force added to
// fy) and the profile and test forces' one, at the register widths of
// PassWidth: scalar, two particles per register (SSE2, every x86-64) and four
// (AVX2, chosen at run time where the CPU has it). The profile and test pass
// has no two-lane form (SSE2 lacks the floor and the gather it needs): there
// it runs the scalar one.
//
// They run every step over every particle, so they must stay a small
// fraction of a step (~30-40 ns per particle at N ~ 10^3): no branch (species
// are random along the particle order, a branch on them would mispredict half
// the time), masks instead of multipliers, species converted to masks in
// registers. Every width gives the same bits: a
// sum is accumulated per residue r of the particle index mod 4, in index
// order (SSE2 keeps residues 0, 1 and 2, 3 in two registers, AVX2 all four in
// one), reduced as (S_0 + S_1) + (S_2 + S_3), and the particles past the last
// block of four are added in order; counts are sums of 0/1, exact in any
// order. A masked-out lane adds +0, which leaves every sum unchanged; every
// width adds the +0 to fy too (so a force of -0 becomes +0 outside the bulk
// at every width).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "forces/restoring.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RHEO2D_X86_PASSES 1
#endif

namespace rheo2d {

namespace {

// The sums of one pass: residues mod 4 of the heights, and the counts.
struct BulkSums {
  double all[4] = {0, 0, 0, 0}, big[4] = {0, 0, 0, 0};
  double count = 0, count_big = 0;
};

// The particles from `i` on (fewer than four), in order, after the
// reduction of the residues.
RestoringForce finish(const BulkSums& s, const ParticleStore& p, const BulkRegion& bulk, std::size_t i,
                      double stiffness, double pressure) {
  const auto reduce = [](const double* r) { return (r[0] + r[1]) + (r[2] + r[3]); };
  double all = reduce(s.all), big = reduce(s.big);
  double count = s.count, count_big = s.count_big;
  for (; i < p.n_flowing; ++i) {
    const double y = p.y[i];
    if (!bulk.contains(y)) continue;
    all += y;
    count += 1;
    if (p.species[i] & 1u) big += y, count_big += 1;
  }
  RestoringForce f;
  f.n_big = count_big;
  f.n_small = count - count_big;
  if (f.n_big == 0 || f.n_small == 0) return f;
  // The small discs' height sum is the bulk's minus the big ones' (heights
  // are O(100) <d>: the difference loses nothing that matters).
  const double y_big = big / f.n_big, y_small = (all - big) / f.n_small;
  f.big = -stiffness * pressure * (y_big - y_small) * count / f.n_big;
  f.small = -f.big * f.n_big / f.n_small;
  return f;
}

// With `g0` != 0 every particle first gets -m g0: add_gravity's constant
// kind, the same operation, in the same pass.
void apply_from(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f, double g0, std::size_t i) {
  const double by_species[2] = {f.small, f.big};
  for (; i < p.n_flowing; ++i) {
    if (g0 != 0) p.fy[i] -= p.mass[i] * g0;
    p.fy[i] += bulk.contains(p.y[i]) ? by_species[p.species[i] & 1u] : 0.0;
  }
}

// The height-dependent force on one particle: the scalar form of the vector
// passes' operations (the clamps as max then min, which send NaN to the
// lower bound as the vector instructions do).
double height_force_of(const HeightForce& f, double per_length, double y, unsigned big) {
  const double t = (y - f.y_bottom) * per_length;
  if (f.table) {
    const double last = static_cast<double>(f.bins - 1);
    double k = std::floor(t);
    k = k > 0.0 ? k : 0.0;
    k = k < last ? k : last;
    return f.table[2 * static_cast<int>(k) + static_cast<int>(big)];
  }
  const double by_species = big ? f.big : f.small;
  if (!f.linear) return by_species;
  double w = 1.0 - t;
  w = w > 0.0 ? w : 0.0;
  w = w < 1.0 ? w : 1.0;
  return by_species * w;
}

// The height force's sums: residues mod 4 of the forces on big and small
// bulk particles, and the counts.
struct HeightSums {
  double big[4] = {0, 0, 0, 0}, small[4] = {0, 0, 0, 0};
  double count = 0, count_big = 0;
};

// Adds the force to the particles from `i` on, in order, after the
// reduction of the residues; the means.
RestoringForce finish_height(const HeightSums& s, ParticleStore& p, const BulkRegion& bulk, const HeightForce& f,
                             double per_length, std::size_t i) {
  double total_big = (s.big[0] + s.big[1]) + (s.big[2] + s.big[3]);
  double total_small = (s.small[0] + s.small[1]) + (s.small[2] + s.small[3]);
  double count = s.count, count_big = s.count_big;
  for (; i < p.n_flowing; ++i) {
    if (!bulk.contains(p.y[i])) {
      p.fy[i] += 0.0;
      continue;
    }
    const unsigned big = p.species[i] & 1u;
    const double force = height_force_of(f, per_length, p.y[i], big);
    p.fy[i] += force;
    count += 1;
    if (big) total_big += force, count_big += 1;
    else total_small += force;
  }
  RestoringForce out;
  out.n_big = count_big;
  out.n_small = count - count_big;
  out.big = count_big > 0 ? total_big / count_big : 0.0;
  out.small = out.n_small > 0 ? total_small / out.n_small : 0.0;
  return out;
}

double per_length_of(const HeightForce& f) { return (f.table ? static_cast<double>(f.bins) : 1.0) / f.gap; }

#if defined(RHEO2D_X86_PASSES)
// Four species bytes as four 64-bit masks (all ones: big), SSE2 halves.
inline void big_masks_sse2(const std::uint8_t* species, __m128d& lo, __m128d& hi) {
  std::int32_t four;
  std::memcpy(&four, species, 4);
  const __m128i zero = _mm_setzero_si128();
  const __m128i bits = _mm_and_si128(_mm_cvtsi32_si128(four), _mm_set1_epi8(1));
  const __m128i dwords = _mm_unpacklo_epi16(_mm_unpacklo_epi8(bits, zero), zero);
  // 0 - 1 is all ones in a 64-bit lane, 0 - 0 nothing.
  lo = _mm_castsi128_pd(_mm_sub_epi64(zero, _mm_unpacklo_epi32(dwords, zero)));
  hi = _mm_castsi128_pd(_mm_sub_epi64(zero, _mm_unpackhi_epi32(dwords, zero)));
}

inline __m128d in_bulk_sse2(__m128d y, __m128d lo, __m128d hi) {
  return _mm_and_pd(_mm_cmpge_pd(y, lo), _mm_cmplt_pd(y, hi));
}

RestoringForce harmonic_sse2(const ParticleStore& p, const BulkRegion& bulk, double stiffness, double pressure) {
  const std::size_t n = p.n_flowing;
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const __m128d lo = _mm_set1_pd(bulk.lo), hi = _mm_set1_pd(bulk.hi), one = _mm_set1_pd(1.0);
  __m128d all[2], big[2], count = _mm_setzero_pd(), count_big = count;
  for (int k = 0; k < 2; ++k) all[k] = big[k] = _mm_setzero_pd();
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128d b[2];
    big_masks_sse2(species + i, b[0], b[1]);
    for (int k = 0; k < 2; ++k) {
      const __m128d yv = _mm_loadu_pd(y + i + 2 * k);
      const __m128d in = in_bulk_sse2(yv, lo, hi);
      const __m128d yin = _mm_and_pd(yv, in);
      all[k] = _mm_add_pd(all[k], yin);
      big[k] = _mm_add_pd(big[k], _mm_and_pd(yin, b[k]));
      count = _mm_add_pd(count, _mm_and_pd(in, one));
      count_big = _mm_add_pd(count_big, _mm_and_pd(_mm_and_pd(in, b[k]), one));
    }
  }
  BulkSums s;
  for (int k = 0; k < 2; ++k) {
    _mm_storeu_pd(s.all + 2 * k, all[k]);
    _mm_storeu_pd(s.big + 2 * k, big[k]);
  }
  double c[2], cb[2];
  _mm_storeu_pd(c, count);
  _mm_storeu_pd(cb, count_big);
  s.count = c[0] + c[1];
  s.count_big = cb[0] + cb[1];
  return finish(s, p, bulk, i, stiffness, pressure);
}

template <bool WithGravity>
void apply_sse2(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f, double g0) {
  const std::size_t n = p.n_flowing;
  double* fy = p.fy.data();
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const __m128d lo = _mm_set1_pd(bulk.lo), hi = _mm_set1_pd(bulk.hi);
  const __m128d big_force = _mm_set1_pd(f.big), small_force = _mm_set1_pd(f.small), weight = _mm_set1_pd(g0);
  const double* mass = p.mass.data();
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {  // elementwise: any block length gives the same bits
    __m128d b[2];
    big_masks_sse2(species + i, b[0], b[1]);
    for (int k = 0; k < 2; ++k) {
      const __m128d in = in_bulk_sse2(_mm_loadu_pd(y + i + 2 * k), lo, hi);
      const __m128d force = _mm_or_pd(_mm_and_pd(b[k], big_force), _mm_andnot_pd(b[k], small_force));
      __m128d fv = _mm_loadu_pd(fy + i + 2 * k);
      if constexpr (WithGravity) fv = _mm_sub_pd(fv, _mm_mul_pd(_mm_loadu_pd(mass + i + 2 * k), weight));
      _mm_storeu_pd(fy + i + 2 * k, _mm_add_pd(fv, _mm_and_pd(force, in)));
    }
  }
  apply_from(p, bulk, f, g0, i);
}

// Four species bytes as four 64-bit masks (all ones: big).
__attribute__((target("avx2"))) inline __m256d big_masks_avx2(const std::uint8_t* species) {
  std::int32_t four;
  std::memcpy(&four, species, 4);
  const __m256i one = _mm256_set1_epi64x(1);
  const __m256i flags = _mm256_and_si256(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(four)), one);
  return _mm256_castsi256_pd(_mm256_cmpeq_epi64(flags, one));
}

// One block of four particles into a residue register. The counts are
// integers in 64-bit lanes: subtracting a mask (all ones, -1) adds 1.
struct Avx2Sums {
  __m256d all, big;
  __m256i count, count_big;
};
__attribute__((target("avx2"))) inline void add_block_avx2(const double* y, const std::uint8_t* species, __m256d lo,
                                                           __m256d hi, Avx2Sums& s) {
  const __m256d yv = _mm256_loadu_pd(y);
  const __m256d in = _mm256_and_pd(_mm256_cmp_pd(yv, lo, _CMP_GE_OQ), _mm256_cmp_pd(yv, hi, _CMP_LT_OQ));
  const __m256d in_big = _mm256_and_pd(in, big_masks_avx2(species));
  s.all = _mm256_add_pd(s.all, _mm256_and_pd(yv, in));
  s.big = _mm256_add_pd(s.big, _mm256_and_pd(yv, in_big));
  s.count = _mm256_sub_epi64(s.count, _mm256_castpd_si256(in));
  s.count_big = _mm256_sub_epi64(s.count_big, _mm256_castpd_si256(in_big));
}

__attribute__((target("avx2"))) RestoringForce harmonic_avx2(const ParticleStore& p, const BulkRegion& bulk,
                                                             double stiffness, double pressure) {
  const std::size_t n = p.n_flowing;
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const __m256d lo = _mm256_set1_pd(bulk.lo), hi = _mm256_set1_pd(bulk.hi), zero = _mm256_setzero_pd();
  Avx2Sums r = {zero, zero, _mm256_setzero_si256(), _mm256_setzero_si256()};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) add_block_avx2(y + i, species + i, lo, hi, r);
  BulkSums s;
  _mm256_storeu_pd(s.all, r.all);
  _mm256_storeu_pd(s.big, r.big);
  std::int64_t c[4], cb[4];
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(c), r.count);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(cb), r.count_big);
  s.count = static_cast<double>((c[0] + c[1]) + (c[2] + c[3]));
  s.count_big = static_cast<double>((cb[0] + cb[1]) + (cb[2] + cb[3]));
  return finish(s, p, bulk, i, stiffness, pressure);
}

template <bool WithGravity>
__attribute__((target("avx2"))) void apply_avx2(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f,
                                                double g0) {
  const std::size_t n = p.n_flowing;
  double* fy = p.fy.data();
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const __m256d lo = _mm256_set1_pd(bulk.lo), hi = _mm256_set1_pd(bulk.hi);
  const __m256d big_force = _mm256_set1_pd(f.big), small_force = _mm256_set1_pd(f.small), weight = _mm256_set1_pd(g0);
  const double* mass = p.mass.data();
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d yv = _mm256_loadu_pd(y + i);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(yv, lo, _CMP_GE_OQ), _mm256_cmp_pd(yv, hi, _CMP_LT_OQ));
    const __m256d force = _mm256_blendv_pd(small_force, big_force, big_masks_avx2(species + i));
    __m256d fv = _mm256_loadu_pd(fy + i);
    if constexpr (WithGravity) fv = _mm256_sub_pd(fv, _mm256_mul_pd(_mm256_loadu_pd(mass + i), weight));
    _mm256_storeu_pd(fy + i, _mm256_add_pd(fv, _mm256_and_pd(force, in)));
  }
  apply_from(p, bulk, f, g0, i);
}
__attribute__((target("avx2"))) RestoringForce height_avx2(ParticleStore& p, const BulkRegion& bulk,
                                                           const HeightForce& f) {
  const std::size_t n = p.n_flowing;
  double* fy = p.fy.data();
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const double per_length = per_length_of(f);
  const __m256d lo = _mm256_set1_pd(bulk.lo), hi = _mm256_set1_pd(bulk.hi), zero = _mm256_setzero_pd();
  const __m256d one = _mm256_set1_pd(1.0), bottom = _mm256_set1_pd(f.y_bottom), scale = _mm256_set1_pd(per_length);
  const __m256d last = _mm256_set1_pd(static_cast<double>(f.bins - 1));
  const __m256d big_force = _mm256_set1_pd(f.big), small_force = _mm256_set1_pd(f.small);
  __m256d sum_big = zero, sum_small = zero, count = zero, count_big = zero;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d yv = _mm256_loadu_pd(y + i);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(yv, lo, _CMP_GE_OQ), _mm256_cmp_pd(yv, hi, _CMP_LT_OQ));
    const __m256d b = big_masks_avx2(species + i);
    const __m256d t = _mm256_mul_pd(_mm256_sub_pd(yv, bottom), scale);
    __m256d force;
    if (f.table) {
      const __m256d k = _mm256_min_pd(_mm256_max_pd(_mm256_floor_pd(t), zero), last);
      const __m128i bin = _mm256_cvttpd_epi32(k);
      std::int32_t four;
      std::memcpy(&four, species + i, 4);
      const __m128i big = _mm_and_si128(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(four)), _mm_set1_epi32(1));
      // (the masked form: the plain one leaves its source undefined, which
      // GCC warns of)
      force = _mm256_mask_i32gather_pd(zero, f.table, _mm_add_epi32(_mm_add_epi32(bin, bin), big),
                                       _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
    } else {
      force = _mm256_blendv_pd(small_force, big_force, b);
      if (f.linear)
        force = _mm256_mul_pd(force, _mm256_min_pd(_mm256_max_pd(_mm256_sub_pd(one, t), zero), one));
    }
    const __m256d push = _mm256_and_pd(force, in);
    _mm256_storeu_pd(fy + i, _mm256_add_pd(_mm256_loadu_pd(fy + i), push));
    sum_big = _mm256_add_pd(sum_big, _mm256_and_pd(push, b));
    sum_small = _mm256_add_pd(sum_small, _mm256_andnot_pd(b, push));
    count = _mm256_add_pd(count, _mm256_and_pd(in, one));
    count_big = _mm256_add_pd(count_big, _mm256_and_pd(_mm256_and_pd(in, b), one));
  }
  HeightSums s;
  _mm256_storeu_pd(s.big, sum_big);
  _mm256_storeu_pd(s.small, sum_small);
  double c[4], cb[4];
  _mm256_storeu_pd(c, count);
  _mm256_storeu_pd(cb, count_big);
  s.count = (c[0] + c[1]) + (c[2] + c[3]);
  s.count_big = (cb[0] + cb[1]) + (cb[2] + cb[3]);
  return finish_height(s, p, bulk, f, per_length, i);
}
#endif  // RHEO2D_X86_PASSES

}  // namespace

bool pass_width_available(PassWidth width) {
#if defined(RHEO2D_X86_PASSES)
  switch (width) {
    case PassWidth::scalar:
    case PassWidth::two: return true;
    case PassWidth::four: {
      static const bool avx2 = __builtin_cpu_supports("avx2");
      return avx2;
    }
  }
  return false;
#else
  return width == PassWidth::scalar;
#endif
}

PassWidth widest_pass_width() {
  static const PassWidth widest = pass_width_available(PassWidth::four)  ? PassWidth::four
                                  : pass_width_available(PassWidth::two) ? PassWidth::two
                                                                          : PassWidth::scalar;
  return widest;
}

RestoringForce harmonic_restoring_force(const ParticleStore& p, const BulkRegion& bulk, double stiffness,
                                        double pressure, PassWidth width) {
#if defined(RHEO2D_X86_PASSES)
  if (width == PassWidth::four && pass_width_available(width)) return harmonic_avx2(p, bulk, stiffness, pressure);
  if (width != PassWidth::scalar) return harmonic_sse2(p, bulk, stiffness, pressure);
#endif
  // Scalar: the residues mod 4 literally, in the same order.
  BulkSums s;
  std::size_t i = 0;
  for (; i + 4 <= p.n_flowing; i += 4)
    for (int r = 0; r < 4; ++r) {
      const double y = p.y[i + r];
      if (!bulk.contains(y)) continue;
      s.all[r] += y;
      s.count += 1;
      if (p.species[i + r] & 1u) s.big[r] += y, s.count_big += 1;
    }
  return finish(s, p, bulk, i, stiffness, pressure);
}

void apply_restoring_force(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f, double g0,
                           PassWidth width) {
  if (f.big == 0 && f.small == 0 && g0 == 0) return;
#if defined(RHEO2D_X86_PASSES)
  const bool gravity = g0 != 0;
  if (width == PassWidth::four && pass_width_available(width))
    return gravity ? apply_avx2<true>(p, bulk, f, g0) : apply_avx2<false>(p, bulk, f, g0);
  if (width != PassWidth::scalar)
    return gravity ? apply_sse2<true>(p, bulk, f, g0) : apply_sse2<false>(p, bulk, f, g0);
#endif
  (void)width;
  apply_from(p, bulk, f, g0, 0);
}

}  // namespace rheo2d

namespace rheo2d {

RestoringForce add_height_force(ParticleStore& p, const BulkRegion& bulk, const HeightForce& f, PassWidth width) {
#if defined(RHEO2D_X86_PASSES)
  if (width == PassWidth::four && pass_width_available(width)) return height_avx2(p, bulk, f);
#endif
  (void)width;
  // Scalar (also the two-lane width): the residues mod 4 literally.
  const double per_length = per_length_of(f);
  HeightSums s;
  std::size_t i = 0;
  for (; i + 4 <= p.n_flowing; i += 4)
    for (int r = 0; r < 4; ++r) {
      const double y = p.y[i + r];
      if (!bulk.contains(y)) {
        p.fy[i + r] += 0.0;
        continue;
      }
      const unsigned big = p.species[i + r] & 1u;
      const double force = height_force_of(f, per_length, y, big);
      p.fy[i + r] += force;
      s.count += 1;
      if (big) s.big[r] += force, s.count_big += 1;
      else s.small[r] += force;
    }
  return finish_height(s, p, bulk, f, per_length, i);
}

}  // namespace rheo2d

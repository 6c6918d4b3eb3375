#pragma once
// Forward-mode automatic differentiation to second order for the lap NLP's small per-interval
// functions (engine/lap/lap_model.hpp). A Dual2<K> carries a value, its gradient with respect
// to K inputs and the packed lower triangle of its Hessian, so one evaluation of a function of
// K <= 8 inputs gives the exact Jacobian row and Hessian block Ipopt needs. Everything is on
// the stack: no allocation, so it is safe inside Ipopt's callbacks.
#include <array>
#include <cmath>

#include "engine/model/physics.hpp"

// The operations are small and called in long chains on stack temporaries; GCC keeps the larger
// ones (K >= 3) out of line by its size heuristics, which costs a call and a copy of the result
// per operation (~30 % of the evaluations' instructions). Forcing them inline lets the
// temporaries live in registers and the loops be fused.
#define PITWALL_DUAL_INLINE [[gnu::always_inline]] inline

namespace pitwall::engine::lap {

// Packed index of the Hessian entry (i, j), i >= j.
constexpr int packed_index(int i, int j) {
  return i * (i + 1) / 2 + j;
}

template <int K>
struct Dual2 {
  static constexpr int kInputs = K;
  static constexpr int kPacked = K * (K + 1) / 2;
  double v = 0.0;
  std::array<double, K> g{};
  std::array<double, kPacked> h{};

  Dual2() = default;
  // Constants convert implicitly.
  // NOLINTNEXTLINE(google-explicit-constructor)
  Dual2(double value) : v(value) {}

  // The i-th input, with value `value`.
  PITWALL_DUAL_INLINE static Dual2 input(double value, int i) {
    Dual2 d(value);
    d.g[i] = 1.0;
    return d;
  }

  PITWALL_DUAL_INLINE Dual2& operator+=(const Dual2& b) {
    v += b.v;
    for (int i = 0; i < K; ++i) g[i] += b.g[i];
    for (int k = 0; k < kPacked; ++k) h[k] += b.h[k];
    return *this;
  }
  PITWALL_DUAL_INLINE Dual2& operator-=(const Dual2& b) {
    v -= b.v;
    for (int i = 0; i < K; ++i) g[i] -= b.g[i];
    for (int k = 0; k < kPacked; ++k) h[k] -= b.h[k];
    return *this;
  }
  PITWALL_DUAL_INLINE Dual2& operator+=(double b) {
    v += b;
    return *this;
  }
  PITWALL_DUAL_INLINE Dual2& operator-=(double b) {
    v -= b;
    return *this;
  }
  PITWALL_DUAL_INLINE Dual2& operator*=(double b) {
    v *= b;
    for (int i = 0; i < K; ++i) g[i] *= b;
    for (int k = 0; k < kPacked; ++k) h[k] *= b;
    return *this;
  }
};

// Value of a scalar, for the few places that branch or evaluate a piecewise function.
inline double value_of(double x) {
  return x;
}
template <int K>
double value_of(const Dual2<K>& x) {
  return x.v;
}

// f(a) from f, f'(a) and f''(a): the chain rule to second order.
template <int K>
PITWALL_DUAL_INLINE Dual2<K> chain(const Dual2<K>& a, double f, double df, double d2f) {
  Dual2<K> r(f);
  for (int i = 0; i < K; ++i) r.g[i] = df * a.g[i];
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j <= i; ++j) {
      const int k = packed_index(i, j);
      r.h[k] = df * a.h[k] + d2f * a.g[i] * a.g[j];
    }
  }
  return r;
}

template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator-(const Dual2<K>& a) {
  Dual2<K> r = a;
  r *= -1.0;
  return r;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator+(Dual2<K> a, const Dual2<K>& b) {
  return a += b;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator-(Dual2<K> a, const Dual2<K>& b) {
  return a -= b;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator+(Dual2<K> a, double b) {
  return a += b;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator+(double a, Dual2<K> b) {
  return b += a;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator-(Dual2<K> a, double b) {
  return a -= b;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator-(double a, const Dual2<K>& b) {
  Dual2<K> r = -b;
  return r += a;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator*(Dual2<K> a, double b) {
  return a *= b;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator*(double a, Dual2<K> b) {
  return b *= a;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator*(const Dual2<K>& a, const Dual2<K>& b) {
  Dual2<K> r(a.v * b.v);
  for (int i = 0; i < K; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
  // Two passes, so that the first is one straight loop over the packed triangle (vectorised)
  // and the second a contiguous run per row; the sum is formed in the same order as
  // a.v b_h + b.v a_h + a_i b_j + a_j b_i, so the result is bitwise that of one pass.
  for (int k = 0; k < Dual2<K>::kPacked; ++k) r.h[k] = a.v * b.h[k] + b.v * a.h[k];
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j <= i; ++j) {
      const int k = packed_index(i, j);
      r.h[k] = r.h[k] + a.g[i] * b.g[j] + a.g[j] * b.g[i];
    }
  }
  return r;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> reciprocal(const Dual2<K>& a) {
  const double inv = 1.0 / a.v;
  return chain(a, inv, -inv * inv, 2.0 * inv * inv * inv);
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator/(const Dual2<K>& a, const Dual2<K>& b) {
  return a * reciprocal(b);
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator/(const Dual2<K>& a, double b) {
  return a * (1.0 / b);
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> operator/(double a, const Dual2<K>& b) {
  return a * reciprocal(b);
}

using std::sqrt;
template <int K>
PITWALL_DUAL_INLINE Dual2<K> sqrt(const Dual2<K>& a) {
  const double r = std::sqrt(a.v);
  return chain(a, r, 0.5 / r, -0.25 / (r * a.v));
}

// smooth_hinge (engine/model/physics.hpp) of a Dual2: softplus, with sigma = 1 / (1 + e^(-z)).
template <int K>
PITWALL_DUAL_INLINE Dual2<K> smooth_hinge(const Dual2<K>& a, double w) {
  const double z = a.v / w;
  const double sigma = z > 0.0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
  return chain(a, physics::smooth_hinge(a.v, w), sigma, sigma * (1.0 - sigma) / w);
}

inline double square(double a) {
  return a * a;
}
template <int K>
PITWALL_DUAL_INLINE Dual2<K> square(const Dual2<K>& a) {
  return chain(a, a.v * a.v, 2.0 * a.v, 2.0);
}

}  // namespace pitwall::engine::lap

// Smoothing kernels of compact support for the particle methods (MFM/MFV, SPH), written in terms of
// the support radius H (W = 0 for r >= H) and q = r / H:
//     W(r, H) = sigma_d / H^d * f(q),   dW/dr = sigma_d / H^(d+1) * f'(q),
// each normalised so that the integral of W over d-dimensional space is 1 (tests/common/kernels_test).
//
//  - cubic     : the M4 B-spline of Monaghan & Lattanzio (1985), thesis eq. 3.35:
//                f = 1 - 6q^2 + 6q^3 (q < 1/2), 2(1-q)^3 (q < 1); sigma = 4/3, 40/(7 pi), 8/pi.
//  - quintic   : Hopkins (2015) eq. 4 / thesis eq. 3.36, the M6 spline on [0, 1]:
//                f = (1-q)^5 - 6(2/3-q)^5_+ + 15(1/3-q)^5_+; sigma = 243/40, 15309/(478 pi), 2187/(40 pi).
//  - wendland_c2, wendland_c4: Wendland (1995) as tabulated by Dehnen & Aly (2012, MNRAS 425, 1068)
//                table 1: 1D psi_{3,1} = (1-q)^3 (1+3q), psi_{3,2} = (1-q)^5 (1+5q+8q^2);
//                2D/3D psi_{3,1} = (1-q)^4 (1+4q), psi_{3,2} = (1-q)^6 (1+6q+35/3 q^2);
//                sigma 1D 5/4, 3/2; 2D 7/pi, 9/pi; 3D 21/(2 pi), 495/(32 pi).
//
// Dehnen & Aly (2012) §2.5, eq. 18: Wendland kernels do not pair, but their density estimate is
// biased high by the self contribution; subtracting eps * W(0) with eps = 0.0294 (N/100)^-0.977 (C2)
// or 0.01342 (N/100)^-1.579 (C4), N the neighbour number (4 pi / 3) H^3 n, removes the bias. The fits
// are for 3D; dehnen_aly_epsilon returns 0 in 1D and 2D and for the splines.
//
// The effective neighbour number of a particle with support H and kernel sum n = sum_j W(r_ij, H)
// (self included) is N = V_d H^d n, V_d = 2, pi, 4 pi / 3 the volume of the unit ball (Springel &
// Hernquist 2002; GIZMO and the thesis count neighbours this way).
#pragma once
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "problems/vocabulary/errors.hpp"

namespace hb {

enum class KernelKind { cubic, quintic, wendland_c2, wendland_c4 };

inline KernelKind kernel_from_name(std::string_view s) {
  if (s == "cubic") return KernelKind::cubic;
  if (s == "quintic") return KernelKind::quintic;
  if (s == "wendland_c2" || s == "wc2") return KernelKind::wendland_c2;
  if (s == "wendland_c4" || s == "wc4") return KernelKind::wendland_c4;
  throw ConfigError("command line", "opt.kernel", "expected one of cubic|quintic|wendland_c2|wendland_c4");
}

// The kernels by their option names, in the order `--opt kernel=` lists them.
inline std::vector<std::pair<std::string, KernelKind>> kernel_choices() {
  return {{"cubic", KernelKind::cubic},
          {"quintic", KernelKind::quintic},
          {"wendland_c2", KernelKind::wendland_c2},
          {"wendland_c4", KernelKind::wendland_c4}};
}

inline const char* kernel_name(KernelKind k) {
  switch (k) {
    case KernelKind::cubic:
      return "cubic";
    case KernelKind::quintic:
      return "quintic";
    case KernelKind::wendland_c2:
      return "wendland_c2";
    case KernelKind::wendland_c4:
      return "wendland_c4";
  }
  return "?";
}

// Volume of the unit ball in d dimensions.
inline constexpr double unit_ball_volume(int dim) {
  return dim == 1 ? 2.0 : dim == 2 ? 3.14159265358979323846 : 4.18879020478639098461;
}

// Default neighbour numbers (V_d H^d n): cubic 4 / 20 / 32 (GADGET-2 and GIZMO's 32 in 3D, the
// thesis' 20 for the 2D Gresho), quintic 6 / 40 / 64 (the thesis uses "up to 128" in 3D), Wendland
// C2 / C4 with Dehnen & Aly's recommended 3D values 100 / 200 and proportionate 1D/2D values.
inline double default_neighbours(KernelKind k, int dim) {
  static const double t[4][3] = {{4, 20, 32}, {6, 40, 64}, {5, 40, 100}, {6, 60, 200}};
  return t[int(k)][dim - 1];
}

// Dehnen & Aly (2012) eq. 18 self-contribution correction factor (see the file comment).
inline double dehnen_aly_epsilon(KernelKind k, int dim, double neighbours) {
  if (dim != 3) return 0.0;
  if (k == KernelKind::wendland_c2) return 0.0294 * std::pow(neighbours / 100.0, -0.977);
  if (k == KernelKind::wendland_c4) return 0.01342 * std::pow(neighbours / 100.0, -1.579);
  return 0.0;
}

// c ? a : b by a bit mask. g++ compiles a ?: on doubles into a branch, and where c is random from one
// call to the next (q < 1/2 over a particle's neighbours) the branch is mispredicted half the time.
inline double bit_select(bool c, double a, double b) {
  const std::uint64_t m = std::uint64_t(0) - std::uint64_t(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

namespace kernel_shape {

// Both pieces are evaluated and one is selected (bit_select): the same values as the piecewise form,
// without a branch on where the neighbour lies.
inline double cubic(double q) {
  const double t = 1 - q;
  const double f = bit_select(q < 0.5, 1 + q * q * (6 * q - 6), 2 * t * t * t);
  return bit_select(q >= 1, 0.0, f);
}
inline double cubic_d(double q) {
  const double t = 1 - q;
  const double f = bit_select(q < 0.5, q * (18 * q - 12), -6 * t * t);
  return bit_select(q >= 1, 0.0, f);
}

inline double p5(double t) { return t * t * t * t * t; }
inline double p4(double t) { return t * t * t * t; }

inline double quintic(double q) {
  if (q >= 1) return 0;
  double f = p5(1 - q);
  if (q < 2.0 / 3) f -= 6 * p5(2.0 / 3 - q);
  if (q < 1.0 / 3) f += 15 * p5(1.0 / 3 - q);
  return f;
}
inline double quintic_d(double q) {
  if (q >= 1) return 0;
  double f = -5 * p4(1 - q);
  if (q < 2.0 / 3) f += 30 * p4(2.0 / 3 - q);
  if (q < 1.0 / 3) f -= 75 * p4(1.0 / 3 - q);
  return f;
}

// Wendland C2: 1D (1-q)^3 (1+3q); 2D/3D (1-q)^4 (1+4q).
inline double wc2(double q, int dim) {
  if (q >= 1) return 0;
  const double t = 1 - q;
  if (dim == 1) return t * t * t * (1 + 3 * q);
  return t * t * t * t * (1 + 4 * q);
}
inline double wc2_d(double q, int dim) {
  if (q >= 1) return 0;
  const double t = 1 - q;
  if (dim == 1) return -12 * q * t * t;  // d/dq (1-q)^3 (1+3q)
  return -20 * q * t * t * t;            // d/dq (1-q)^4 (1+4q)
}

// Wendland C4: 1D (1-q)^5 (1+5q+8q^2); 2D/3D (1-q)^6 (1+6q+35/3 q^2).
inline double wc4(double q, int dim) {
  if (q >= 1) return 0;
  const double t = 1 - q;
  if (dim == 1) return p5(t) * (1 + q * (5 + 8 * q));
  return p5(t) * t * (1 + q * (6 + (35.0 / 3) * q));
}
inline double wc4_d(double q, int dim) {
  if (q >= 1) return 0;
  const double t = 1 - q;
  if (dim == 1) return -14 * q * (1 + 4 * q) * p4(t);  // d/dq (1-q)^5 (1+5q+8q^2)
  return -(56.0 / 3) * q * (1 + 5 * q) * p5(t);        // d/dq (1-q)^6 (1+6q+35/3 q^2)
}

}  // namespace kernel_shape

// A kernel of a given kind in a given dimension: W, dW/dr and the normalisation, chosen at run time.
class Kernel {
 public:
  Kernel() = default;
  Kernel(KernelKind kind, int dim) : kind_(kind), dim_(dim), sigma_(normalisation(kind, dim)) {}

  KernelKind kind() const { return kind_; }
  int dim() const { return dim_; }
  double sigma() const { return sigma_; }

  // The dimensionless shape f(q) and its derivative f'(q), zero for q >= 1. Always inlined: in a loop
  // over neighbours with a local copy of the kernel the compiler then hoists the switch (unswitching).
  [[gnu::always_inline]] double f(double q) const {
    switch (kind_) {
      case KernelKind::cubic:
        return kernel_shape::cubic(q);
      case KernelKind::quintic:
        return kernel_shape::quintic(q);
      case KernelKind::wendland_c2:
        return kernel_shape::wc2(q, dim_);
      case KernelKind::wendland_c4:
        return kernel_shape::wc4(q, dim_);
    }
    return 0;
  }
  [[gnu::always_inline]] double df(double q) const {
    switch (kind_) {
      case KernelKind::cubic:
        return kernel_shape::cubic_d(q);
      case KernelKind::quintic:
        return kernel_shape::quintic_d(q);
      case KernelKind::wendland_c2:
        return kernel_shape::wc2_d(q, dim_);
      case KernelKind::wendland_c4:
        return kernel_shape::wc4_d(q, dim_);
    }
    return 0;
  }
  // sigma_d / H^d
  double norm(double H) const {
    const double ih = 1.0 / H;
    return dim_ == 1 ? sigma_ * ih : dim_ == 2 ? sigma_ * ih * ih : sigma_ * ih * ih * ih;
  }
  double W(double r, double H) const { return norm(H) * f(r / H); }
  double dW_dr(double r, double H) const { return norm(H) / H * df(r / H); }

  static double normalisation(KernelKind k, int dim) {
    constexpr double pi = 3.14159265358979323846;
    switch (k) {
      case KernelKind::cubic:
        return dim == 1 ? 4.0 / 3.0 : dim == 2 ? 40.0 / (7.0 * pi) : 8.0 / pi;
      case KernelKind::quintic:
        return dim == 1 ? 243.0 / 40.0 : dim == 2 ? 15309.0 / (478.0 * pi) : 2187.0 / (40.0 * pi);
      case KernelKind::wendland_c2:
        return dim == 1 ? 5.0 / 4.0 : dim == 2 ? 7.0 / pi : 21.0 / (2.0 * pi);
      case KernelKind::wendland_c4:
        return dim == 1 ? 3.0 / 2.0 : dim == 2 ? 9.0 / pi : 495.0 / (32.0 * pi);
    }
    return 0;
  }

 private:
  KernelKind kind_ = KernelKind::cubic;
  int dim_ = 3;
  double sigma_ = 8.0 / 3.14159265358979323846;
};

}  // namespace hb

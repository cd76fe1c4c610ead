// Sub-ray sampling of the elliptical Gaussian footprint (beam.hpp).
#include "mfcalib/sim/beam.hpp"

#include <Eigen/Geometry>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/random.hpp"

namespace mfcalib::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kGoldenAngle = kPi * (3.0 - 2.23606797749979);  // 2 pi / phi^2

/// tan(x) for the footprint's offsets (|x| < 0.05 rad in practice): x + x^3/3 + 2x^5/15 is exact to
/// 1e-11 relative there and spares a libm call per sub-ray; larger angles take std::tan.
inline double smallTan(double x) {
  if (std::abs(x) > 0.05) return std::tan(x);
  const double x2 = x * x;
  return x * (1.0 + x2 * (1.0 / 3.0 + x2 * (2.0 / 15.0)));
}
}  // namespace

void BeamSamplingOptions::check() const {
  if (sub_rays < 1 || sub_rays > 4096) throw Error("beam: sub_rays must be in [1, 4096]");
  if (!(rim_share >= 0.0 && rim_share <= 0.9)) throw Error("beam: rim_share must be in [0, 0.9]");
  if (!(rim_sigmas > 0.0)) throw Error("beam: rim_sigmas must be positive");
}

BeamSampler::BeamSampler(const BeamModel& beam, const BeamSamplingOptions& options)
    : beam_(beam), options_(options) {
  options_.check();
  sigma_v_ = beam.sigmaVerticalRad();
  sigma_h_ = beam.sigmaHorizontalRad();
  const double o = beam.orientation_deg * kPi / 180.0;
  cos_o_ = std::cos(o);
  sin_o_ = std::sin(o);
  const int n = options_.sub_rays;
  if (n == 1) {
    unit_.push_back(Eigen::Vector2d::Zero());
    weight_.push_back(1.0);
    rim_begin_ = 1;
    return;
  }
  // The footprint is the Gaussian clipped at tail_sigmas (core/lidar_model.hpp): the strata cover the
  // mass F(R) = 1 - exp(-R^2 / 2) inside it. Equal-probability radial strata, P(radius < rho) =
  // 1 - exp(-rho^2 / 2): n_core of them over the mass inside rim_sigmas and n - n_core over the rim,
  // each sub-ray weighted by its stratum's share of the clipped beam (1/n when rim_share is 0).
  const auto mass = [](double rho) { return 1.0 - std::exp(-0.5 * rho * rho); };
  const double total = mass(beam.tail_sigmas);
  const bool rim = options_.rim_share > 0.0 && options_.rim_sigmas < beam.tail_sigmas;
  const int n_rim = rim ? std::max(1, static_cast<int>(std::lround(options_.rim_share * n))) : 0;
  const int n_core = n - n_rim;
  rim_begin_ = n_core;
  const double split = rim ? mass(options_.rim_sigmas) : total;
  for (int i = 0; i < n; ++i) {
    const bool in_core = i < n_core;
    const double lo = in_core ? 0.0 : split, hi = in_core ? split : total;
    const int k = in_core ? i : i - n_core, m = in_core ? n_core : n_rim;
    const double u = lo + (hi - lo) * (k + 0.5) / m;
    const double rho = std::sqrt(-2.0 * std::log(1.0 - u));
    const double phi = i * kGoldenAngle;
    unit_.emplace_back(rho * std::cos(phi), rho * std::sin(phi));
    weight_.push_back((hi - lo) / m / total);
  }
}

void BeamSampler::rotation(std::uint64_t seed, std::uint64_t pulse_index, double* c, double* s) const {
  *c = 1.0;
  *s = 0.0;
  if (options_.rotate_per_pulse && unit_.size() > 1) {
    RandomStream rng(seed, pulse_index, /*purpose=*/1);
    const double a = 2.0 * kPi * rng.uniform();
    *c = std::cos(a);
    *s = std::sin(a);
  }
}

void BeamSampler::offsets(std::uint64_t seed, std::uint64_t pulse_index, SubRayOffset* out) const {
  double c = 1.0, s = 0.0;
  rotation(seed, pulse_index, &c, &s);
  for (std::size_t i = 0; i < unit_.size(); ++i) {
    const Eigen::Vector2d& p = unit_[i];
    out[i].along_vertical = sigma_v_ * (c * p.x() - s * p.y());
    out[i].along_horizontal = sigma_h_ * (s * p.x() + c * p.y());
    out[i].weight = weight_[i];
  }
}

void BeamSampler::axes(const Eigen::Vector3d& d, Eigen::Vector3d* vertical, Eigen::Vector3d* horizontal) const {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - d.z() * d;
  if (up.squaredNorm() < 1e-12) up = Eigen::Vector3d::UnitX() - d.x() * d;
  up.normalize();
  const Eigen::Vector3d side = up.cross(d);  // d = x, up = z  ->  side = y (left)
  *vertical = cos_o_ * up + sin_o_ * side;
  *horizontal = -sin_o_ * up + cos_o_ * side;
}

void BeamSampler::directions(const Eigen::Vector3d& d, std::uint64_t seed, std::uint64_t pulse_index,
                             Eigen::Vector3d* dirs, double* weights) const {
  Eigen::Vector3d v, h;
  axes(d, &v, &h);
  thread_local std::vector<SubRayOffset> offs;
  offs.resize(unit_.size());
  offsets(seed, pulse_index, offs.data());
  directionsFromOffsets(d, v, h, offs.data(), offs.size(), dirs);
  for (std::size_t i = 0; i < unit_.size(); ++i) weights[i] = offs[i].weight;
}

void BeamSampler::directionsOf(const Eigen::Vector3d& d, std::uint64_t seed, std::uint64_t pulse_index,
                               const int* which, int count, Eigen::Vector3d* dirs) const {
  Eigen::Vector3d v, h;
  axes(d, &v, &h);
  double c = 1.0, s = 0.0;
  rotation(seed, pulse_index, &c, &s);
  thread_local std::vector<SubRayOffset> offs;
  offs.resize(static_cast<std::size_t>(count));
  for (int j = 0; j < count; ++j) {
    const Eigen::Vector2d& p = unit_[static_cast<std::size_t>(which[j])];
    offs[static_cast<std::size_t>(j)].along_vertical = sigma_v_ * (c * p.x() - s * p.y());
    offs[static_cast<std::size_t>(j)].along_horizontal = sigma_h_ * (s * p.x() + c * p.y());
    offs[static_cast<std::size_t>(j)].weight = weight_[static_cast<std::size_t>(which[j])];
  }
  directionsFromOffsets(d, v, h, offs.data(), offs.size(), dirs);
}

void BeamSampler::directionsFromOffsets(const Eigen::Vector3d& d, const Eigen::Vector3d& v, const Eigen::Vector3d& h,
                                        const SubRayOffset* offs, std::size_t count, Eigen::Vector3d* dirs) {
  std::size_t i = 0;
#if defined(__SSE2__)
  // Two sub-rays at a time, with the operations of the scalar expression below in its order (Eigen
  // sums a Vector3d's squares as (x^2 + y^2) + z^2): the same bits, half the divisions.
  const __m128d limit = _mm_set1_pd(0.05), sign = _mm_set1_pd(-0.0);
  const __m128d third = _mm_set1_pd(1.0 / 3.0), two_15th = _mm_set1_pd(2.0 / 15.0), one = _mm_set1_pd(1.0);
  for (; i + 1 < count; i += 2) {
    const __m128d av = _mm_set_pd(offs[i + 1].along_vertical, offs[i].along_vertical);
    const __m128d ah = _mm_set_pd(offs[i + 1].along_horizontal, offs[i].along_horizontal);
    const __m128d big = _mm_or_pd(_mm_cmpgt_pd(_mm_andnot_pd(sign, av), limit),
                                  _mm_cmpgt_pd(_mm_andnot_pd(sign, ah), limit));
    if (_mm_movemask_pd(big) != 0) break;  // an offset beyond smallTan's polynomial: the scalar loop
    const auto tan2 = [&](__m128d x) {
      const __m128d x2 = _mm_mul_pd(x, x);
      return _mm_mul_pd(x, _mm_add_pd(one, _mm_mul_pd(x2, _mm_add_pd(third, _mm_mul_pd(x2, two_15th)))));
    };
    const __m128d tv = tan2(av), th = tan2(ah);
    const auto component = [&](double dk, double vk, double hk) {
      return _mm_add_pd(_mm_add_pd(_mm_set1_pd(dk), _mm_mul_pd(tv, _mm_set1_pd(vk))), _mm_mul_pd(th, _mm_set1_pd(hk)));
    };
    const __m128d x = component(d.x(), v.x(), h.x()), y = component(d.y(), v.y(), h.y());
    const __m128d z = component(d.z(), v.z(), h.z());
    const __m128d n2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)), _mm_mul_pd(z, z));
    if (_mm_movemask_pd(_mm_cmpgt_pd(n2, _mm_setzero_pd())) != 3) break;
    const __m128d len = _mm_sqrt_pd(n2);
    alignas(16) double xs[2], ys[2], zs[2];
    _mm_store_pd(xs, _mm_div_pd(x, len));
    _mm_store_pd(ys, _mm_div_pd(y, len));
    _mm_store_pd(zs, _mm_div_pd(z, len));
    dirs[i] = Eigen::Vector3d(xs[0], ys[0], zs[0]);
    dirs[i + 1] = Eigen::Vector3d(xs[1], ys[1], zs[1]);
  }
#endif
  for (; i < count; ++i)
    dirs[i] = (d + smallTan(offs[i].along_vertical) * v + smallTan(offs[i].along_horizontal) * h).normalized();
}

}  // namespace mfcalib::sim

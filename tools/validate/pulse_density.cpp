#include "validate/pulse_density.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::validate {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

void PulseDensityOptions::check() const {
  if (!(cell_deg > 0.0 && cell_deg <= 5.0)) throw Error("pulse density: cell_deg must be in (0, 5]");
  if (!(half_across_deg > 0.0) || !(half_along_deg > 0.0) || !(max_half_along_deg >= half_along_deg) ||
      !(max_half_along_deg <= 10.0))
    throw Error("pulse density: the window's half sizes must be positive, half_along_deg <= max_half_along_deg <= 10");
  if (min_count < 1) throw Error("pulse density: min_count must be at least 1");
}

PulseDensity::PulseDensity(const sim::ScanPattern& pattern, std::uint64_t first, std::uint64_t count,
                           const PulseDensityOptions& options)
    : options_(options), cell_(options.cell_deg * kDeg) {
  options_.check();
  // Directions in parallel (each pulse is independent of the others), then a serial counting sort
  // by cell: the index does not depend on the thread count.
  if (count > (std::uint64_t{1} << 31)) throw Error("pulse density: more than 2^31 pulses");
  std::vector<Eigen::Vector3f> all(static_cast<std::size_t>(count));
  std::vector<char> valid(all.size(), 0);
  tbb::parallel_for(std::size_t{0}, all.size(), std::size_t{4096}, [&](std::size_t begin) {
    const std::size_t end = std::min(all.size(), begin + 4096);
    for (std::size_t i = begin; i < end; ++i) {
      const sim::PulseDirection p = pattern.pulse(first + i);
      if (!p.valid) continue;
      all[i] = p.direction.normalized().cast<float>();
      valid[i] = 1;
    }
  }, tbb::simple_partitioner());
  // The elevation rows the pulses occupy; azimuth always spans the full circle (spinning sensors).
  int el_lo = 0, el_hi = -1;
  const auto elCell = [&](const Eigen::Vector3f& u) {
    return static_cast<int>(std::floor(std::asin(std::clamp(static_cast<double>(u.z()), -1.0, 1.0)) / cell_));
  };
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!valid[i]) continue;
    const int e = elCell(all[i]);
    if (el_hi < el_lo) el_lo = el_hi = e;
    el_lo = std::min(el_lo, e);
    el_hi = std::max(el_hi, e);
  }
  n_az_ = static_cast<int>(std::ceil(2.0 * M_PI / cell_));
  az0_ = -n_az_ / 2;
  el0_ = el_lo;
  n_el_ = std::max(0, el_hi - el_lo + 1);
  start_.assign(static_cast<std::size_t>(n_az_) * n_el_ + 1, 0);
  std::vector<std::uint32_t> cell_of(all.size(), 0);
  const auto cellOf = [&](const Eigen::Vector3f& u) {
    int a = static_cast<int>(std::floor(std::atan2(static_cast<double>(u.y()), static_cast<double>(u.x())) / cell_)) - az0_;
    a = ((a % n_az_) + n_az_) % n_az_;
    const int e = std::clamp(elCell(u) - el0_, 0, n_el_ - 1);
    return static_cast<std::uint32_t>(e * n_az_ + a);
  };
  for (std::size_t i = 0; i < all.size(); ++i)
    if (valid[i]) ++start_[(cell_of[i] = cellOf(all[i])) + 1];
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  dirs_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < all.size(); ++i)
    if (valid[i]) dirs_[fill[cell_of[i]]++] = all[i];
}

int PulseDensity::count(const Eigen::Vector3d& u, const Eigen::Vector3d& across, const Eigen::Vector3d& along,
                        double h, double a) const {
  if (n_el_ == 0) return 0;
  const double reach = std::sqrt(h * h + a * a);
  const double el = std::asin(std::clamp(u.z(), -1.0, 1.0)), az = std::atan2(u.y(), u.x());
  const int e_lo = std::max(0, static_cast<int>(std::floor((el - reach) / cell_)) - el0_);
  const int e_hi = std::min(n_el_ - 1, static_cast<int>(std::floor((el + reach) / cell_)) - el0_);
  const double cos_max = std::max(std::cos(std::min(M_PI / 2, std::abs(el) + reach)), 1e-6);
  // At most the whole ring once (no cell visited twice).
  const int half_az = std::min((n_az_ - 1) / 2, static_cast<int>(std::ceil(reach / cos_max / cell_)) + 1);
  const int a_mid = static_cast<int>(std::floor(az / cell_)) - az0_;
  const Eigen::Vector3f uf = u.cast<float>(), xf = across.cast<float>(), yf = along.cast<float>();
  int n = 0;
  for (int e = e_lo; e <= e_hi; ++e)
    for (int da = -half_az; da <= half_az; ++da) {
      const int c = e * n_az_ + (((a_mid + da) % n_az_) + n_az_) % n_az_;
      for (std::uint32_t k = start_[static_cast<std::size_t>(c)]; k < start_[static_cast<std::size_t>(c) + 1]; ++k) {
        const Eigen::Vector3f& v = dirs_[k];
        const float p = v.dot(uf);
        if (!(p > 0.0f)) continue;
        // Gnomonic (tangent-plane) coordinates about u.
        if (std::abs(v.dot(xf)) <= h * p && std::abs(v.dot(yf)) <= a * p) ++n;
      }
    }
  return n;
}

double PulseDensity::density(const Eigen::Vector3d& u_in, const Eigen::Vector3d& across_in) const {
  const Eigen::Vector3d u = u_in.normalized();
  Eigen::Vector3d across = across_in - across_in.dot(u) * u;
  if (!(across.norm() > 1e-9)) return 0.0;
  across.normalize();
  const Eigen::Vector3d along = u.cross(across);
  const double h = options_.half_across_deg * kDeg;
  for (double a = options_.half_along_deg * kDeg;; a *= 2.0) {
    const int n = count(u, across, along, h, a);
    if (n >= options_.min_count) return n / (4.0 * h * a);
    // Too few pulses even in the longest window: a density from a handful of them would make a few
    // weights tens of times the others (a 1.5 s rosette holds about 4 there).
    if (a * 2.0 > options_.max_half_along_deg * kDeg * (1.0 + 1e-9)) return 0.0;
  }
}

}  // namespace mfcalib::validate

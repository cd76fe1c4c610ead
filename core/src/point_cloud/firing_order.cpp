// Rings from the firing order (firing_order.hpp).
#include "mfcalib/core/firing_order.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace {

constexpr double kTurn = 2.0 * M_PI;
constexpr double kDeg = M_PI / 180.0;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

double wrapPi(double a) {  // into (-pi, pi]
  a = std::fmod(a, kTurn);
  if (a > M_PI) a -= kTurn;
  if (a <= -M_PI) a += kTurn;
  return a;
}

// One laser's cone: z = h + d tan(theta) over the horizontal distance d. A laser sits off the
// rotation axis (an HDL-64's upper block some 20 cm above the origin), so its elevation seen from
// the origin changes with range and a cone with an apex offset h is what its points lie on.
struct Cone {
  double h = 0.0, t = 0.0;
  bool valid = false;
  /// The angle between the point and the cone, seen from the origin (rad).
  double residual(double d, double z) const { return std::fabs(z - (h + d * t)) / std::hypot(d, z); }
};

// Least squares, then again on the points within 0.25 deg of the first fit (a few points of
// another laser, or mixed returns, must not tilt it). Points closer than 1 m are left out.
Cone fitCone(const std::vector<std::array<float, 2>>& dz) {
  Cone c;
  std::vector<char> use(dz.size(), 1);
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, sd = 0, sz = 0, sdd = 0, sdz = 0;
    for (std::size_t i = 0; i < dz.size(); ++i) {
      if (!use[i] || dz[i][0] < 1.0f) continue;
      const double d = dz[i][0], z = dz[i][1];
      n += 1, sd += d, sz += z, sdd += d * d, sdz += d * z;
    }
    const double det = n * sdd - sd * sd;
    if (n < 3 || det <= 1e-9 * n * sdd) {
      if (pass == 0) return c;
      break;
    }
    c.t = (n * sdz - sd * sz) / det;
    c.h = (sz - c.t * sd) / n;
    c.valid = true;
    for (std::size_t i = 0; i < dz.size(); ++i) use[i] = c.residual(dz[i][0], dz[i][1]) <= 0.25 * kDeg;
  }
  return c;
}

struct Sweep {
  std::vector<double> v;   // per point: azimuth swept since the first point (rad), forward
  std::vector<std::array<float, 2>> dz;  // horizontal distance and height (m); d < 0: no bearing
  double span = 0.0;       // v of the last point
  double forward_fraction = 0.0;
  bool ccw = true;
};

// The swept azimuth of every point, turning the way most steps turn.
Sweep sweepOf(const PointCloud& cloud, double max_jitter_rad) {
  const std::size_t n = cloud.size();
  std::vector<double> az(n, NAN);
  Sweep s;
  s.dz.assign(n, {-1.0f, 0.0f});
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const double h = std::hypot(double(p.x()), double(p.y()));
    if (!p.allFinite() || h < 1e-6) continue;
    az[i] = std::atan2(double(p.y()), double(p.x()));
    s.dz[i] = {static_cast<float>(h), p.z()};
  }
  std::size_t pos = 0, neg = 0;
  double prev = NAN;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(az[i])) continue;
    if (!std::isnan(prev)) {
      const double d = wrapPi(az[i] - prev);
      pos += d > 0.0;
      neg += d < 0.0;
    }
    prev = az[i];
  }
  s.ccw = pos >= neg;
  s.forward_fraction = pos + neg == 0 ? 0.0 : double(std::max(pos, neg)) / double(pos + neg);
  const double dir = s.ccw ? 1.0 : -1.0;
  s.v.assign(n, 0.0);
  prev = NAN;
  double u = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isnan(az[i])) {
      if (!std::isnan(prev)) {
        double d = dir * wrapPi(az[i] - prev);
        if (d < -max_jitter_rad) d += kTurn;  // a forward gap of more than half a turn
        u += d;
      }
      prev = az[i];
    }
    s.v[i] = u;  // a point without a bearing stays with the point before it
  }
  s.span = u;
  return s;
}

// The seam offset s in (-window, 0] (relative to the first point) at which the points near the
// seam fit the cones of their lasers best. Only points whose swept azimuth modulo a turn lies
// within `window` of a full turn change ring with s; the others give each laser's cone.
double bestSeam(const Sweep& s, int rings, double window) {
  const std::size_t n = s.v.size();
  std::vector<std::vector<std::array<float, 2>>> fixed(static_cast<std::size_t>(rings));
  struct Moving { double threshold; std::size_t ring0; std::array<float, 2> dz; };
  std::vector<Moving> moving;
  for (std::size_t i = 0; i < n; ++i) {
    const double turns = std::floor(s.v[i] / kTurn);
    const double q = s.v[i] - turns * kTurn;
    const auto r0 = static_cast<std::size_t>(std::min<double>(turns, rings - 1));
    if (q > kTurn - window) moving.push_back({q - kTurn, r0, s.dz[i]});
    else if (s.dz[i][0] >= 0.0f) fixed[r0].push_back(s.dz[i]);
  }
  if (moving.empty()) return 0.0;
  std::vector<Cone> cone(static_cast<std::size_t>(rings));
  for (std::size_t r = 0; r < cone.size(); ++r) cone[r] = fitCone(fixed[r]);
  const double cap = 1.0 * kDeg;  // a point of another laser costs at most this
  auto cost = [&](std::size_t r, const std::array<float, 2>& dz) {
    if (r >= cone.size() || dz[0] < 0.0f || !cone[r].valid) return cap;
    return std::min(cap, cone[r].residual(dz[0], dz[1]));
  };
  // s just below 0: every moving point in ring0. Lowering s past a point's threshold moves it to
  // ring0 + 1.
  std::sort(moving.begin(), moving.end(), [](const Moving& a, const Moving& b) { return a.threshold > b.threshold; });
  double total = 0.0;
  for (const Moving& m : moving) total += cost(m.ring0, m.dz);
  double best = total, best_s = 0.0;
  for (std::size_t k = 0; k < moving.size(); ++k) {
    const Moving& m = moving[k];
    total += cost(m.ring0 + 1, m.dz) - cost(m.ring0, m.dz);
    const double next = k + 1 < moving.size() ? moving[k + 1].threshold : -window;
    if (total < best - 1e-12) {
      best = total;
      best_s = 0.5 * (m.threshold + next);  // between this point and the next one down
    }
  }
  return best_s;
}

}  // namespace

void FiringOrderOptions::check() const {
  auto fail = [](const std::string& m) { throw Error("FiringOrderOptions", m); };
  if (!(min_forward_fraction > 0.5 && min_forward_fraction <= 1.0)) fail("min_forward_fraction must be in (0.5, 1]");
  if (!(max_jitter_deg >= 0.0 && max_jitter_deg < 90.0)) fail("max_jitter_deg must be in [0, 90)");
  if (min_rings < 1 || max_rings < min_rings || max_rings > 65535) fail("need 1 <= min_rings <= max_rings <= 65535");
  if (!(min_ring_fraction >= 0.0 && min_ring_fraction < 1.0)) fail("min_ring_fraction must be in [0, 1)");
  if (!(far_range_m >= 0.0)) fail("far_range_m must be >= 0");
  if (!(elevation_tolerance_deg > 0.0)) fail("elevation_tolerance_deg must be > 0");
  if (!(min_consistent_fraction >= 0.0 && min_consistent_fraction <= 1.0)) fail("min_consistent_fraction must be in [0, 1]");
}

FiringOrderRings ringsFromFiringOrder(const PointCloud& cloud, const FiringOrderOptions& o) {
  o.check();
  FiringOrderRings out;
  const std::size_t n = cloud.size();
  if (n < static_cast<std::size_t>(o.min_rings) * 16) {
    out.problem = "too few points (" + std::to_string(n) + ") for " + std::to_string(o.min_rings) + " or more lasers";
    return out;
  }
  const Sweep s = sweepOf(cloud, o.max_jitter_deg * kDeg);
  out.counter_clockwise = s.ccw;
  out.turns = s.span / kTurn;
  if (s.forward_fraction < o.min_forward_fraction) {
    out.problem = "consecutive points turn both ways (" + fmt("%.1f", 100.0 * s.forward_fraction) +
                  " % of the steps one way, a firing order laser by laser turns one way at almost every step)";
    return out;
  }
  const int rings = static_cast<int>(std::ceil(out.turns - 1e-6));
  if (rings < o.min_rings || rings > o.max_rings) {
    out.problem = "the points sweep " + fmt("%.2f", out.turns) + " turns: not " + std::to_string(o.min_rings) + "-" +
                  std::to_string(o.max_rings) + " lasers one after the other";
    return out;
  }
  const double window = rings * kTurn - s.span;  // azimuth missing at the seam, over the whole sweep
  const double seam = bestSeam(s, rings, window);
  out.seam_azimuth_deg = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (s.dz[i][0] >= 0.0f) {
      const Eigen::Vector3f& p = cloud.points[i];
      const double az0 = std::atan2(double(p.y()), double(p.x()));
      out.seam_azimuth_deg = wrapPi(az0 + (s.ccw ? seam : -seam)) / kDeg;
      break;
    }

  out.ring.resize(n);
  std::vector<std::size_t> count(static_cast<std::size_t>(rings), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::floor((s.v[i] - seam) / kTurn);
    const auto k = static_cast<std::uint16_t>(std::clamp<double>(r, 0.0, rings - 1));
    out.ring[i] = k;
    ++count[k];
  }
  const double mean = double(n) / rings;
  for (int k = 0; k < rings; ++k)
    if (double(count[static_cast<std::size_t>(k)]) < o.min_ring_fraction * mean) {
      out.problem = "laser " + std::to_string(k) + " of " + std::to_string(rings) + " would hold " +
                    std::to_string(count[static_cast<std::size_t>(k)]) + " points (the mean is " + fmt("%.0f", mean) +
                    "): the turns do not split into lasers";
      out.ring.clear();
      return out;
    }

  // One laser's far points lie on one cone.
  std::vector<std::vector<std::array<float, 2>>> per_ring(static_cast<std::size_t>(rings));
  for (std::size_t i = 0; i < n; ++i)
    if (s.dz[i][0] >= 0.0f) per_ring[out.ring[i]].push_back(s.dz[i]);
  std::size_t far_total = 0, consistent = 0;
  const double far2 = o.far_range_m * o.far_range_m;
  for (const auto& pts : per_ring) {
    const Cone c = fitCone(pts);
    for (const auto& dz : pts) {
      if (double(dz[0]) * dz[0] + double(dz[1]) * dz[1] <= far2) continue;
      ++far_total;
      consistent += c.valid && c.residual(dz[0], dz[1]) <= o.elevation_tolerance_deg * kDeg;
    }
  }
  out.consistent_fraction = far_total == 0 ? 0.0 : double(consistent) / double(far_total);
  if (far_total == 0 || out.consistent_fraction < o.min_consistent_fraction) {
    out.problem = "the lasers' far points do not lie on cones (" + fmt("%.1f", 100.0 * out.consistent_fraction) +
                  " % within " + fmt("%.2f", o.elevation_tolerance_deg) + " deg of their laser's cone)";
    out.ring.clear();
    return out;
  }
  out.rings = rings;
  out.ok = true;
  return out;
}

}  // namespace mfcalib

#include "validate/beam_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/echo.hpp"
#include "validate/beam_surfaces.hpp"

namespace mfcalib::validate {

void BeamStudyOptions::check() const {
  if (!(range_bin_m > 0)) throw Error("beam study: range_bin_m must be positive");
  if (orientation_bins < 1) throw Error("beam study: orientation_bins must be at least 1");
  if (!(quantile > 0 && quantile <= 1)) throw Error("beam study: quantile must be in (0, 1]");
  if (max_points < 1) throw Error("beam study: max_points must be positive");
  if (!(min_jump_m >= 0) || !(min_jump_relative >= 0)) throw Error("beam study: min_jump_m and min_jump_relative must be >= 0");
  if (!(pulse_width_ns > 0)) throw Error("beam study: pulse_width_ns must be positive");
  if (!(max_edge_misfit > 0)) throw Error("beam study: max_edge_misfit must be positive");
  if (large_bin_points < 1 || !(target_ratio_error > 0)) throw Error("beam study: large_bin_points must be >= 1 and target_ratio_error > 0");
  if (!(min_weighted_fraction > 0 && min_weighted_fraction <= 1)) throw Error("beam study: min_weighted_fraction must be in (0, 1]");
}

namespace {

// Directions of an object's true-surface points on a coarse azimuth/elevation grid, for the
// nearest-neighbour start of the bisection.
struct DirectionGrid {
  double cell = 0.2 * M_PI / 180.0;
  std::unordered_map<long long, std::vector<Eigen::Vector3d>> cells;
  static double az(const Eigen::Vector3d& u) { return std::atan2(u.y(), u.x()); }
  static double el(const Eigen::Vector3d& u) { return std::asin(std::clamp(u.z(), -1.0, 1.0)); }
  long long key(int i, int j) const { return (static_cast<long long>(i) << 32) ^ static_cast<unsigned>(j); }
  void add(const Eigen::Vector3d& u) {
    cells[key(static_cast<int>(std::floor(az(u) / cell)), static_cast<int>(std::floor(el(u) / cell)))].push_back(u);
  }
  bool nearest(const Eigen::Vector3d& u, Eigen::Vector3d* best) const {
    const int i0 = static_cast<int>(std::floor(az(u) / cell)), j0 = static_cast<int>(std::floor(el(u) / cell));
    double best_dot = -2;
    for (int di = -2; di <= 2; ++di)
      for (int dj = -2; dj <= 2; ++dj) {
        const auto it = cells.find(key(i0 + di, j0 + dj));
        if (it == cells.end()) continue;
        for (const auto& v : it->second)
          if (v.dot(u) > best_dot) {
            best_dot = v.dot(u);
            *best = v;
          }
      }
    return best_dot > -2;
  }
};

double quantileOf(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// Angle of the (ray-perpendicular) outward direction from the footprint's vertical axis, folded to [0, 90] deg.
double angleFromVerticalDeg(const Eigen::Vector3d& ray, const Eigen::Vector3d& outward, const BeamModel& beam) {
  const Eigen::Vector3d r = ray.normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - r.z() * r;
  if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitX() - r.x() * r;
  up.normalize();
  const Eigen::Vector3d side = r.cross(up);
  const double o = beam.orientation_deg * M_PI / 180.0;
  const Eigen::Vector3d v = std::cos(o) * up + std::sin(o) * side;
  const Eigen::Vector3d w = r.cross(v);
  const double a = std::atan2(std::abs(outward.dot(w)), std::abs(outward.dot(v)));
  return a * 180.0 / M_PI;
}

// The perpendicular angular distance from direction u_out (off the foreground) to the foreground's
// edge, and the edge's outward normal: the distance t(theta) back onto the foreground along kDirs
// directions theta in the tangent plane (bisection, up to 4 x `first`, the distance to one known
// edge point `a`). For a straight edge 1/t = cos(theta - n) / d, so a least-squares sinusoid through
// the found 1/t gives d and n. Near corners and on small curved silhouettes (a pole's top) the law
// holds only roughly: `misfit` (RMS of 1/t about the fit, relative to 1/d) tells such points apart,
// and the caller counts them as corners rather than binning them.
bool edgeDistance(const std::function<bool(const Eigen::Vector3d&)>& on_fg, const Eigen::Vector3d& u_out,
                  const Eigen::Vector3d& a, double first, double* angle, Eigen::Vector3d* outward, double* misfit) {
  const Eigen::Vector3d e1 = (a - a.dot(u_out) * u_out).normalized(), e2 = u_out.cross(e1);
  constexpr int kDirs = 16;
  std::vector<std::pair<Eigen::Vector2d, double>> rows;  // (cos, sin), 1 / t
  for (int j = 0; j < kDirs; ++j) {
    const double th = 2.0 * M_PI * j / kDirs, reach = 4.0 * first;
    const Eigen::Vector3d dir = std::cos(th) * e1 + std::sin(th) * e2;
    const auto along = [&](double t) { return Eigen::Vector3d((u_out + std::tan(t) * dir).normalized()); };
    // The first return onto the foreground along this direction. A thin part (a lamp's arm, a pole's
    // top seen from below, thinner than 3 x the offset) lies wholly inside [0, reach], so the far
    // end alone would miss it: march in steps of reach / kSteps when the far end is off it.
    double lo = 0.0, hi = reach;  // lo: off the foreground, hi: on it
    if (!on_fg(along(reach))) {
      constexpr int kSteps = 24;
      hi = 0.0;
      for (int k = 1; k < kSteps && hi == 0.0; ++k) {
        const double t = reach * k / kSteps;
        if (on_fg(along(t))) hi = t;
        else lo = t;
      }
      if (hi == 0.0) continue;
    }
    for (int it = 0; it < 24; ++it) {
      const double mid = 0.5 * (lo + hi);
      (on_fg(along(mid)) ? hi : lo) = mid;
    }
    rows.emplace_back(Eigen::Vector2d(std::cos(th), std::sin(th)), 2.0 / (lo + hi));
  }
  Eigen::Matrix2d AtA = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Atb = Eigen::Vector2d::Zero();
  for (const auto& [c, inv_t] : rows) {
    AtA += c * c.transpose();
    Atb += c * inv_t;
  }
  if (rows.size() < 3 || std::abs(AtA.determinant()) < 1e-9) return false;
  const Eigen::Vector2d ab = AtA.ldlt().solve(Atb);
  if (!(ab.norm() > 0)) return false;
  // How far the found distances are from one straight edge's law (RMS of 1/t, relative to 1/d).
  double ss = 0.0;
  for (const auto& [c, inv_t] : rows) ss += std::pow(c.dot(ab) - inv_t, 2);
  *misfit = std::sqrt(ss / static_cast<double>(rows.size())) / ab.norm();
  *angle = std::min(first, 1.0 / ab.norm());
  *outward = -(ab.x() * e1 + ab.y() * e2).normalized();  // away from the foreground
  return true;
}

}  // namespace

namespace {

/// The simulator's ground-truth fields a beam study reads.
struct StudyFields {
  const PointField *label, *object, *x0, *y0, *z0;
  Eigen::Vector3d truePoint(size_t i) const { return {x0->values[i], y0->values[i], z0->values[i]}; }
  std::uint32_t objectOf(size_t i) const { return static_cast<std::uint32_t>(object->values[i]); }
};

StudyFields studyFields(const PointCloud& cloud) {
  StudyFields f{cloud.field("label"), cloud.field("object"), cloud.field("x0"), cloud.field("y0"), cloud.field("z0")};
  if (!f.label || !f.object || !f.x0 || !f.y0 || !f.z0)
    throw Error("beam study: the cloud lacks the simulator's fields (label, object, x0 y0 z0)");
  return f;
}

/// Casts the central rays of the study from the LiDAR's pose.
class CentralRays {
 public:
  CentralRays(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, double fg_tolerance_m)
      : caster_(caster), origin_(T_world_lidar.translation()), R_(T_world_lidar.linear()), fg_tolerance_m_(fg_tolerance_m) {}
  sim::Hit cast(const Eigen::Vector3d& u) const {
    sim::Ray ray;
    ray.origin = origin_.cast<float>();
    ray.direction = (R_ * u).normalized().cast<float>();
    sim::Hit hit;
    caster_.intersect(&ray, &hit, 1);
    return hit;
  }
  // Does the central ray along LiDAR-frame direction u hit the foreground: object o, or another part
  // at about the same range (a lamp's arm on its post), which is one echo with it?
  bool hitsObject(const Eigen::Vector3d& u, std::uint32_t o, double range) const {
    const sim::Hit hit = cast(u);
    return hit.hit && (hit.object_id == o || std::abs(hit.distance - range) < fg_tolerance_m_);
  }

 private:
  const sim::RayCaster& caster_;
  Eigen::Vector3d origin_;
  Eigen::Matrix3d R_;
  double fg_tolerance_m_;
};

enum class SampleOutcome { kSample, kSkipped, kCorner };

/// One inflation point's measured distance to the true edge and the beam model's prediction there.
SampleOutcome measureSample(const StudyFields& f, size_t i, const std::map<std::uint32_t, DirectionGrid>& truth,
                            const CentralRays& rays, const sim::RayCaster& caster, const Isometry3d& T_world_lidar,
                            const BeamModel& beam, const FootprintSamplingOptions& footprint,
                            const calib::BeamCorrectionOptions& prediction, const BeamStudyOptions& options,
                            const PulseDensity* density, BeamSample* sample) {
  const auto o = f.objectOf(i);
  const Eigen::Vector3d p = f.truePoint(i);
  const double range = p.norm();
  const Eigen::Vector3d u_out = p / range;
  const auto grid = truth.find(o);
  Eigen::Vector3d u_in;
  if (grid == truth.end() || !grid->second.nearest(u_out, &u_in)) return SampleOutcome::kSkipped;
  if (!rays.hitsObject(u_in, o, range)) return SampleOutcome::kSkipped;
  if (const sim::Hit h = rays.cast(u_out);
      h.hit && (h.object_id == o || h.distance < range + std::max(options.min_jump_m, options.min_jump_relative * range)))
    return SampleOutcome::kSkipped;
  // Bisect along the great circle between the inside and the outside direction: a first crossing
  // of the edge, not necessarily the nearest (the nearest true-surface point may lie diagonally).
  Eigen::Vector3d a = u_in, b = u_out;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d m = (a + b).normalized();
    (rays.hitsObject(m, o, range) ? a : b) = m;
  }
  const double first = std::acos(std::clamp(a.dot(u_out), -1.0, 1.0));
  if (!(first > 0)) return SampleOutcome::kSkipped;
  double angle = 0.0;
  Eigen::Vector3d outward;
  const auto on_fg = [&](const Eigen::Vector3d& u) { return rays.hitsObject(u, o, range); };
  double misfit = 0.0;
  if (!edgeDistance(on_fg, u_out, a, first, &angle, &outward, &misfit)) return SampleOutcome::kSkipped;
  if (misfit > options.max_edge_misfit) return SampleOutcome::kCorner;
  a = (u_out - std::tan(angle) * outward).normalized();  // the nearest edge point
  // The two surfaces at the edge, from the geometry, as the pulse where the predicted inflation ends
  // sees them (beam_surfaces.hpp).
  EdgePrediction predicted;
  if (!predictAtEdge(caster, T_world_lidar, a, outward, u_out, o, beam, footprint, prediction, &predicted))
    return SampleOutcome::kSkipped;
  BeamSample& s = *sample;
  s.point = p;
  s.object = o;
  s.range_m = range;
  s.measured_m = angle * range;
  s.angle_from_vertical_deg = angleFromVerticalDeg(u_out, outward, beam);
  s.predicted_m = predicted.inflation_m;
  s.surfaces = predicted.surfaces;
  if (density) s.pulse_density_per_deg2 = density->density(u_out, outward) * (M_PI / 180.0) * (M_PI / 180.0);
  return SampleOutcome::kSample;
}

struct BinSamples {
  std::vector<double> measured, predicted, weight;
};

/// One (orientation, range) bin's weighted mean inflation, measured and predicted.
BeamBin summarizeBin(std::pair<int, int> key, BinSamples& v, double abin, const BeamStudyOptions& options) {
  // Weighted when the density is known for nearly every point (the few without one, at the
  // pattern's sparse rim, are left out of the weighted estimate and its prediction alike);
  // otherwise every point weighs the same. A bin of mixed weights would compare unlike estimates.
  const auto known = static_cast<std::size_t>(std::count_if(v.weight.begin(), v.weight.end(), [](double w) { return w > 0; }));
  const bool weighted = known > 0 && static_cast<double>(known) >= options.min_weighted_fraction * v.weight.size();
  if (!weighted) std::fill(v.weight.begin(), v.weight.end(), 1.0);
  BeamBin b;
  b.angle_lo_deg = key.first * abin;
  b.angle_hi_deg = (key.first + 1) * abin;
  b.range_lo_m = key.second * options.range_bin_m;
  b.range_hi_m = (key.second + 1) * options.range_bin_m;
  b.points = static_cast<int>(v.measured.size());
  b.weighted = weighted;
  b.unweighted_points = weighted ? static_cast<int>(v.measured.size() - known) : 0;
  double sum_w = 0, sum_measured = 0, sum_predicted = 0;
  for (std::size_t j = 0; j < v.measured.size(); ++j) {
    sum_w += v.weight[j];
    sum_measured += v.weight[j] * v.measured[j];
    sum_predicted += v.weight[j] * v.predicted[j];
  }
  const double mean = sum_measured / sum_w;
  // The weighted mean's standard error (with n / (n - 1): equal weights give 2 sd / sqrt(n) exactly).
  double ss = 0;
  for (std::size_t j = 0; j < v.measured.size(); ++j) ss += std::pow(v.weight[j] * (v.measured[j] - mean), 2);
  const double n_used = static_cast<double>(b.points - b.unweighted_points);
  b.measured_m = 2.0 * mean;
  b.measured_se_m = n_used > 1 ? 2.0 * std::sqrt(ss * n_used / (n_used - 1.0)) / sum_w : 0.0;
  b.predicted_m = sum_predicted / sum_w;
  b.measured_quantile_m = quantileOf(v.measured, options.quantile);
  b.predicted_quantile_m = quantileOf(v.predicted, options.quantile);
  return b;
}

/// Bins the samples by range and orientation; bins with enough points are compared.
void binSamples(const BeamStudyOptions& options, BeamStudyResult* result) {
  std::map<std::pair<int, int>, BinSamples> bins;
  const double abin = 90.0 / options.orientation_bins;
  for (const auto& s : result->samples) {
    const int ri = static_cast<int>(std::floor(s.range_m / options.range_bin_m));
    const int ai = std::min(options.orientation_bins - 1, static_cast<int>(s.angle_from_vertical_deg / abin));
    BinSamples& b = bins[{ai, ri}];
    b.measured.push_back(s.measured_m);
    b.predicted.push_back(s.predicted_m);
    b.weight.push_back(s.pulse_density_per_deg2 > 0 ? 1.0 / s.pulse_density_per_deg2 : 0.0);
  }
  for (auto& [key, v] : bins) {
    if (static_cast<int>(v.measured.size()) < options.min_points_per_bin) continue;
    const BeamBin b = summarizeBin(key, v, abin, options);
    result->worst_ratio_error = std::max(result->worst_ratio_error, std::abs(b.ratio() - 1.0));
    if (b.points >= options.large_bin_points) {
      ++result->large_bins;
      if (std::abs(b.ratio() - 1.0) <= options.target_ratio_error) ++result->large_bins_on_target;
      result->worst_large_ratio_error = std::max(result->worst_large_ratio_error, std::abs(b.ratio() - 1.0));
    }
    result->bins.push_back(b);
  }
}

}  // namespace

BeamStudyResult measureInflation(const PointCloud& cloud, const sim::RayCaster& caster, const Isometry3d& T_world_lidar,
                                 const BeamModel& beam, const calib::BeamCorrectionOptions& prediction,
                                 const BeamStudyOptions& options, const PulseDensity* density) {
  options.check();
  const StudyFields f = studyFields(cloud);

  // The true surface's directions per object, and the inflation points to measure.
  BeamStudyResult result;
  std::map<std::uint32_t, DirectionGrid> truth;
  std::vector<size_t> inflation;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int l = static_cast<int>(f.label->values[i]);
    const Eigen::Vector3d p = f.truePoint(i);
    if (!p.allFinite() || p.norm() < 1e-6) continue;
    if (l == 0) truth[f.objectOf(i)].add(p.normalized());
    if (l == 1) inflation.push_back(i);
  }
  result.inflation_points = static_cast<int>(inflation.size());
  const size_t stride = std::max<size_t>(1, inflation.size() / static_cast<size_t>(options.max_points));

  FootprintSamplingOptions footprint;
  footprint.retro_gain = prediction.retro_max_reflectivity;
  sim::EchoOptions echo;
  echo.pulse_width_ns = options.pulse_width_ns;
  footprint.range_sigma_m = echo.rangeSigmaM();
  const CentralRays rays(caster, T_world_lidar, footprint.fg_tolerance_m);
  for (size_t k = 0; k < inflation.size(); k += stride) {
    BeamSample s;
    switch (measureSample(f, inflation[k], truth, rays, caster, T_world_lidar, beam, footprint, prediction, options,
                          density, &s)) {
      case SampleOutcome::kSample: result.samples.push_back(s); break;
      case SampleOutcome::kCorner: ++result.corner_points; break;
      case SampleOutcome::kSkipped: break;
    }
  }
  result.measured_points = static_cast<int>(result.samples.size());
  binSamples(options, &result);
  return result;
}

std::string beamBinsMarkdown(const BeamStudyResult& r) {
  std::ostringstream os;
  os << "| outward angle from vertical axis | range [m] | points | measured [mm] | predicted [mm] | predicted/measured "
        "(± 1 s.e.) | measured q [mm] | predicted q [mm] | weighted by pulse density |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& b : r.bins) {
    std::snprintf(buf, sizeof(buf), "| %.0f-%.0f deg | %.0f-%.0f | %d | %.1f | %.1f | %.2f ± %.2f | %.1f | %.1f | %s |\n",
                  b.angle_lo_deg, b.angle_hi_deg, b.range_lo_m, b.range_hi_m, b.points, 1000 * b.measured_m,
                  1000 * b.predicted_m, b.ratio(), b.ratioSe(), 1000 * b.measured_quantile_m, 1000 * b.predicted_quantile_m,
                  b.weighted ? (b.unweighted_points > 0 ? ("yes (" + std::to_string(b.unweighted_points) + " left out)").c_str() : "yes")
                             : "no");
    os << buf;
  }
  return os.str();
}

std::string beamSamplesCsv(const BeamStudyResult& r, const std::vector<std::string>& object_names) {
  std::ostringstream os;
  os << "object,name,x,y,z,range_m,angle_from_vertical_deg,measured_m,predicted_m,fg_reflectivity,bg_range_m,"
        "bg_reflectivity,bg_absent,pulse_density_per_deg2\n";
  char buf[320];
  for (const auto& s : r.samples) {
    std::string name = s.object < object_names.size() ? object_names[s.object] : "";
    std::replace(name.begin(), name.end(), ',', '_');  // one CSV field, unquoted
    std::snprintf(buf, sizeof(buf), "%u,%s,%.5f,%.5f,%.5f,%.4f,%.2f,%.6f,%.6f,%.4f,%.4f,%.4f,%d,%.1f\n", s.object, name.c_str(),
                  s.point.x(), s.point.y(), s.point.z(), s.range_m, s.angle_from_vertical_deg, s.measured_m, s.predicted_m,
                  s.surfaces.fg_reflectivity, s.surfaces.bg_range, s.surfaces.bg_reflectivity, s.surfaces.bg_absent ? 1 : 0,
                  s.pulse_density_per_deg2);
    os << buf;
  }
  return os.str();
}

std::string beamBinsCsv(const BeamStudyResult& r) {
  std::ostringstream os;
  os << "angle_lo_deg,angle_hi_deg,range_lo_m,range_hi_m,points,weighted,measured_m,measured_se_m,predicted_m,ratio,ratio_se,"
        "measured_quantile_m,predicted_quantile_m\n";
  char buf[320];
  for (const auto& b : r.bins) {
    std::snprintf(buf, sizeof(buf), "%.6g,%.6g,%.6g,%.6g,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", b.angle_lo_deg, b.angle_hi_deg,
                  b.range_lo_m, b.range_hi_m, b.points, b.weighted ? 1 : 0, b.measured_m, b.measured_se_m, b.predicted_m, b.ratio(),
                  b.ratioSe(), b.measured_quantile_m, b.predicted_quantile_m);
    os << buf;
  }
  return os.str();
}

}  // namespace mfcalib::validate

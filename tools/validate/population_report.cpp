// The population report (see population_report.hpp).
#include "validate/population_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace mfcalib::validate {

using nlohmann::json;

bool withinSigma(const TrialRecord& r, double k) {
  for (size_t a = 0; a < 6; ++a)
    if (std::abs(r.delta[a]) > k * r.sigma[a]) return false;
  return true;
}

namespace {

PopulationGroup summarize(const std::string& name, const std::vector<const TrialRecord*>& recs, const PopulationPlan& p) {
  PopulationGroup g;
  g.name = name;
  std::set<std::uint64_t> seeds;
  std::vector<double> rot, trans;
  for (const TrialRecord* r : recs) {
    seeds.insert(r->spec.member_seed);
    ++g.runs;
    g.ran += r->ran;
    if (!r->calibrator_converged) continue;
    ++g.accepted;
    g.converged += r->converged;
    g.false_accepts += !r->converged;
    const ErrorBounds t = accuracyTarget(p, r->spec.lidar_model);
    g.within_target += r->rotation_deg <= t.rotation_deg && r->translation_cm <= t.translation_cm;
    g.covered += withinSigma(*r, 2.0);
    rot.push_back(r->rotation_deg);
    trans.push_back(r->translation_cm);
  }
  g.members = static_cast<int>(seeds.size());
  g.converged_ci = rateInterval(g.converged, g.runs);
  g.target_ci = rateInterval(g.within_target, g.runs);
  g.coverage_ci = rateInterval(g.covered, g.accepted);
  g.rotation_median = quantile(rot, 0.5);
  g.rotation_p95 = quantile(rot, 0.95);
  g.translation_median = quantile(trans, 0.5);
  g.translation_p95 = quantile(trans, 0.95);
  if (!rot.empty()) {
    g.rotation_max_deg = *std::max_element(rot.begin(), rot.end());
    g.translation_max_cm = *std::max_element(trans.begin(), trans.end());
  }
  return g;
}

template <class Key>
std::vector<PopulationGroup> groupBy(const std::vector<const TrialRecord*>& recs, const PopulationPlan& p, Key key) {
  std::map<std::string, std::vector<const TrialRecord*>> by;
  for (const TrialRecord* r : recs) by[key(*r)].push_back(r);
  std::vector<PopulationGroup> out;
  for (const auto& [name, v] : by) out.push_back(summarize(name, v, p));
  return out;
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string percent(int k, int n, const Interval& ci) {
  if (n == 0) return "-";
  return fmt(100.0 * k / n, 0) + " % [" + fmt(100.0 * ci.lo, 0) + ", " + fmt(100.0 * ci.hi, 0) + "]";
}

std::string quantileCell(const QuantileEstimate& q, int n, int digits) {
  if (n == 0) return "-";
  return fmt(q.value, digits) + (q.bounded ? " [" + fmt(q.lo, digits) + ", " + fmt(q.hi, digits) + "]" : " [n/a]");
}

std::string groupRow(const PopulationGroup& g) {
  std::ostringstream os;
  os << "| " << g.name << " | " << g.members << " | " << g.runs << " | " << percent(g.converged, g.runs, g.converged_ci)
     << " | " << percent(g.within_target, g.runs, g.target_ci) << " | " << quantileCell(g.rotation_median, g.accepted, 3)
     << " | " << quantileCell(g.rotation_p95, g.accepted, 3) << " | " << (g.accepted ? fmt(g.rotation_max_deg, 3) : "-")
     << " | " << quantileCell(g.translation_median, g.accepted, 2) << " | "
     << quantileCell(g.translation_p95, g.accepted, 2) << " | " << (g.accepted ? fmt(g.translation_max_cm, 2) : "-")
     << " | " << (g.false_accepts ? "**" + std::to_string(g.false_accepts) + "**" : "0") << " |\n";
  return os.str();
}

std::string groupTable(const std::string& what, const std::vector<PopulationGroup>& groups, const PopulationGroup& all) {
  std::ostringstream os;
  os << "| " << what << " | members | runs | converged [95 % CI] | within target [95 % CI] | rot median (deg) | rot 95 % | "
     << "rot max | trans median (cm) | trans 95 % | trans max | false accepts |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) os << groupRow(g);
  if (groups.size() > 1) os << groupRow(all);
  return os.str();
}

json quantileJson(const QuantileEstimate& q) {
  json j = {{"value", q.value}, {"bounded", q.bounded}};
  if (q.bounded) j["ci95"] = {q.lo, q.hi};
  return j;
}

json groupJson(const PopulationGroup& g) {
  return {{"name", g.name},
          {"members", g.members},
          {"runs", g.runs},
          {"ran", g.ran},
          {"accepted", g.accepted},
          {"converged", g.converged},
          {"converged_ci95", {g.converged_ci.lo, g.converged_ci.hi}},
          {"within_target", g.within_target},
          {"within_target_ci95", {g.target_ci.lo, g.target_ci.hi}},
          {"false_accepts", g.false_accepts},
          {"rotation_deg", {{"median", quantileJson(g.rotation_median)}, {"p95", quantileJson(g.rotation_p95)}, {"max", g.rotation_max_deg}}},
          {"translation_cm",
           {{"median", quantileJson(g.translation_median)}, {"p95", quantileJson(g.translation_p95)}, {"max", g.translation_max_cm}}},
          {"covered_2sigma", g.covered},
          {"coverage_ci95", {g.coverage_ci.lo, g.coverage_ci.hi}}};
}

std::string csvRow(const std::string& by, const PopulationGroup& g) {
  std::ostringstream os;
  os.precision(9);
  auto q = [&](const QuantileEstimate& e) {
    os << ',' << e.value << ',';
    if (e.bounded) os << e.lo << ',' << e.hi;
    else os << ',';
  };
  os << by << ',' << g.name << ',' << g.members << ',' << g.runs << ',' << g.ran << ',' << g.accepted << ',' << g.converged
     << ',' << g.converged_ci.lo << ',' << g.converged_ci.hi << ',' << g.within_target << ',' << g.target_ci.lo << ','
     << g.target_ci.hi << ',' << g.false_accepts;
  q(g.rotation_median);
  q(g.rotation_p95);
  os << ',' << g.rotation_max_deg;
  q(g.translation_median);
  q(g.translation_p95);
  os << ',' << g.translation_max_cm << ',' << g.covered << ',' << g.coverage_ci.lo << ',' << g.coverage_ci.hi << '\n';
  return os.str();
}

}  // namespace

std::string planReproduceFlags(const ValidationPlan& plan) {
  std::ostringstream os;
  os << " --trials " << plan.trials << " --perturb-deg " << plan.perturb_deg << " --perturb-cm " << plan.perturb_cm
     << " --seed " << plan.seed;
  if (plan.configs != std::vector<std::string>{"all"}) {
    os << " --configs ";
    for (size_t i = 0; i < plan.configs.size(); ++i) os << (i ? "," : "") << plan.configs[i];
  }
  os << plan.population.sim_flags;
  return os.str();
}

PopulationSummary summarizePopulation(const std::vector<TrialRecord>& records, const ValidationPlan& plan) {
  const std::string reproduce_flags = planReproduceFlags(plan);
  PopulationSummary s;
  const PopulationPlan& p = plan.population;
  s.members = p.members;
  s.starts_per_member = plan.trials;
  s.seed_set = p.seedSet();
  s.seed_source = p.seedSource();
  s.perturb_deg = plan.perturb_deg;
  s.perturb_cm = plan.perturb_cm;
  s.livox_bound = {p.livox_max_rotation_deg, p.livox_max_translation_cm};
  s.spinning_bound = {p.spinning_max_rotation_deg, p.spinning_max_translation_cm};
  s.livox_target = {p.livox_target_rotation_deg, p.livox_target_translation_cm};
  s.spinning_target = {p.spinning_target_rotation_deg, p.spinning_target_translation_cm};
  std::vector<const TrialRecord*> recs;
  for (const auto& r : records)
    if (r.spec.study == kPopulationStudy) recs.push_back(&r);
  s.all = summarize("all", recs, p);
  s.by_kind = groupBy(recs, p, [](const TrialRecord& r) { return r.spec.kind; });
  s.by_model = groupBy(recs, p, [](const TrialRecord& r) { return r.spec.lidar_model; });
  for (const TrialRecord* r : recs)
    if (r->calibrator_converged && !r->converged)
      s.false_accepts.push_back({*r, reproduceCommand(p, r->spec.member_seed, reproduce_flags)});
  return s;
}

std::string populationMarkdown(const PopulationSummary& s) {
  std::ostringstream os;
  const auto b = [](const ErrorBounds& e) { return fmt(e.rotation_deg, 2) + " deg / " + fmt(e.translation_cm, 1) + " cm"; };
  os << "## Population (" << s.seed_set << " seeds)\n\n"
     << s.members << " members, " << s.seed_source << " (" << s.seed_set << " set), " << s.starts_per_member
     << " starts each at " << s.perturb_deg << " deg / " << s.perturb_cm << " cm. A run is **converged** when the "
     << "calibrator accepts it within the LiDAR's false-accept bound (Livox " << b(s.livox_bound)
     << ", spinning " << b(s.spinning_bound) << "); **within target** when within " << b(s.livox_target)
     << " (Livox) or " << b(s.spinning_target) << " (spinning); a "
     << "**false accept** is accepted beyond the bound. Error quantiles are over the accepted runs, with "
     << "distribution-free 95 % intervals ([n/a]: too few runs for one); rates have exact (Clopper-Pearson) 95 % "
     << "intervals. The intervals treat runs as independent; starts of one member mostly end on one pose, so with "
     << "several starts per member they are narrower than the number of members justifies.\n\n";
  os << "### Per kind\n\n" << groupTable("kind", s.by_kind, s.all) << "\n";
  os << "### Per LiDAR model\n\n" << groupTable("model", s.by_model, s.all) << "\n";
  os << "### Coverage of the reported 1-sigma\n\nAccepted runs whose error is within 2 reported sigma on every axis "
     << "(the calibrator must reach 90 %; an exact Gaussian 1-sigma puts about 75 % within 2 sigma on all six axes at once).\n\n";
  os << "| kind | accepted | within 2 sigma [95 % CI] |\n|---|---|---|\n";
  std::vector<PopulationGroup> rows = s.by_kind;
  if (rows.size() > 1) rows.push_back(s.all);
  for (const auto& g : rows) os << "| " << g.name << " | " << g.accepted << " | " << percent(g.covered, g.accepted, g.coverage_ci) << " |\n";
  os << "\n### False accepts\n\n";
  if (s.false_accepts.empty()) os << "None.\n";
  for (const auto& f : s.false_accepts) {
    const auto& r = f.record;
    os << "- member " << r.spec.member_seed << " (" << r.spec.kind << ", " << r.spec.lidar_model << ", "
       << r.spec.integration_s << " s), start " << r.spec.trial << ": accepted " << fmt(r.rotation_deg, 3) << " deg / "
       << fmt(r.translation_cm, 2) << " cm off (reported translation 1-sigma " << fmt(r.sigma[3], 2) << " / "
       << fmt(r.sigma[4], 2) << " / " << fmt(r.sigma[5], 2) << " cm). Reproduce: `" << f.command << "`\n";
  }
  return os.str();
}

std::string populationJson(const PopulationSummary& s) {
  json fa = json::array();
  for (const auto& f : s.false_accepts)
    fa.push_back({{"member_seed", f.record.spec.member_seed},
                  {"kind", f.record.spec.kind},
                  {"lidar_model", f.record.spec.lidar_model},
                  {"integration_s", f.record.spec.integration_s},
                  {"trial", f.record.spec.trial},
                  {"rotation_deg", f.record.rotation_deg},
                  {"translation_cm", f.record.translation_cm},
                  {"sigma", f.record.sigma},
                  {"command", f.command}});
  json kinds = json::array(), models = json::array();
  for (const auto& g : s.by_kind) kinds.push_back(groupJson(g));
  for (const auto& g : s.by_model) models.push_back(groupJson(g));
  const json j = {{"members", s.members},
                  {"starts_per_member", s.starts_per_member},
                  {"seed_set", s.seed_set},
                  {"seed_source", s.seed_source},
                  {"perturb_deg", s.perturb_deg},
                  {"perturb_cm", s.perturb_cm},
                  {"all", groupJson(s.all)},
                  {"by_kind", kinds},
                  {"by_model", models},
                  {"false_accepts", fa}};
  return j.dump(2) + "\n";
}

std::string populationCsv(const PopulationSummary& s) {
  std::string out =
      "by,name,members,runs,ran,accepted,converged,converged_lo,converged_hi,within_target,target_lo,target_hi,"
      "false_accepts,rot_median_deg,rot_median_lo,rot_median_hi,rot_p95_deg,rot_p95_lo,rot_p95_hi,rot_max_deg,"
      "trans_median_cm,trans_median_lo,trans_median_hi,trans_p95_cm,trans_p95_lo,trans_p95_hi,trans_max_cm,"
      "covered_2sigma,coverage_lo,coverage_hi\n";
  out += csvRow("all", s.all);
  for (const auto& g : s.by_kind) out += csvRow("kind", g);
  for (const auto& g : s.by_model) out += csvRow("model", g);
  return out;
}

}  // namespace mfcalib::validate

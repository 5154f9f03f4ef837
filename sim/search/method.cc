#include "sim/search/method.h"

#include <algorithm>
#include <charconv>
#include <system_error>
#include <utility>

#include "voxel/base/demand.h"

namespace jointsynth {

std::vector<Dof> FreeDofs(const MotionSpec& motion) {
  std::vector<Dof> free;
  for (int d = 0; d < kNumDofs; ++d)
    if (Dof(d) != motion.step && Dof(d) != Dof::kY &&
        std::find(motion.held.begin(), motion.held.end(), Dof(d)) == motion.held.end())
      free.push_back(Dof(d));
  return free;
}

namespace {

// The choices of the criteria that solve the V0 constraint along vertical (Hamilton's and the
// contact area).
void ResolveVolumeCriterion(const SceneSpec& spec, ResolvedMethod& m) {
  const ContactVolumeSpec& v = spec.contact_volume;
  const bool smooth_volume = v.model == VolumeModel::kSmooth;
  // Newton needs the smooth overlap's slope, a volume tolerance to stop at, and D's far end inside (0, 1).
  const bool newton = smooth_volume && v.volume_tolerance > 0 && v.noncontact_fraction > 0 && v.noncontact_fraction < 1;
  m.press = newton ? PressSolve::kV0Newton : PressSolve::kV0Stepping;
  m.volume = smooth_volume ? VolumeMeasure::kSmooth : VolumeMeasure::kThesisKernel;
  m.area = spec.contact_area.model == AreaModel::kSmooth ? AreaMeasure::kSmooth : AreaMeasure::kThesisVoxelSets;
  m.energy = EnergyModel::kNone;
  m.objective = spec.motion.criterion == Criterion::kHamilton ? Objective::kAreaOverDepth : Objective::kArea;
  // The thesis method ignores the restraint (MotionSpec::restraint_mm), so that it stays the thesis's.
  m.restraint_mm = spec.method == Method::kRobust && spec.motion.restraint_mm > 0 ? spec.motion.restraint_mm : 0.0;
}

}  // namespace

ResolvedMethod ResolveMethod(const SceneSpec& spec, SearchKind kind) {
  ResolvedMethod m;
  const bool congruence = spec.motion.criterion == Criterion::kCongruence;
  const bool fr = kind == SearchKind::kFletcherReeves;
  if (!fr) m.step_search = StepSearch::kExhaustive;
  else if (congruence) m.step_search = StepSearch::kOutwardSweep;
  else if (spec.optimizer.tracking) m.step_search = StepSearch::kTracking;
  else m.step_search = StepSearch::kWarmStart;
  m.linear_prediction = fr && spec.optimizer.tracking;
  m.lead_in = m.step_search == StepSearch::kTracking;
  if (congruence) {
    m.press = PressSolve::kLoad;
    m.volume = VolumeMeasure::kNone;
    m.area = AreaMeasure::kLayer;
    m.energy = EnergyModel::kWinklerLayer;
    m.objective = Objective::kLayerEnergy;
    m.restraint_mm = 0;  // the scene reader refuses restraint_mm with this criterion; the spring restrains
  } else {
    ResolveVolumeCriterion(spec, m);
  }
  m.free = FreeDofs(spec.motion);
  m.held = spec.motion.held;
  return m;
}

std::string_view StepSearchName(StepSearch s) {
  switch (s) {
    case StepSearch::kWarmStart: return "warm_started_fletcher_reeves";
    case StepSearch::kTracking: return "tracking";
    case StepSearch::kOutwardSweep: return "outward_sweep";
    case StepSearch::kExhaustive: return "exhaustive";
  }
  return "?";
}

std::string_view PressSolveName(PressSolve p) {
  switch (p) {
    case PressSolve::kV0Stepping: return "v0_stepping";
    case PressSolve::kV0Newton: return "v0_newton";
    case PressSolve::kLoad: return "load";
  }
  return "?";
}

std::string_view VolumeMeasureName(VolumeMeasure v) {
  switch (v) {
    case VolumeMeasure::kThesisKernel: return "thesis_kernel";
    case VolumeMeasure::kSmooth: return "smooth";
    case VolumeMeasure::kNone: return "none";
  }
  return "?";
}

std::string_view AreaMeasureName(AreaMeasure a) {
  switch (a) {
    case AreaMeasure::kThesisVoxelSets: return "thesis_voxel_sets";
    case AreaMeasure::kSmooth: return "smooth";
    case AreaMeasure::kLayer: return "layer";
  }
  return "?";
}

std::string_view EnergyModelName(EnergyModel e) {
  switch (e) {
    case EnergyModel::kNone: return "none";
    case EnergyModel::kWinklerLayer: return "winkler_layer";
  }
  return "?";
}

std::string_view ObjectiveName(Objective o) {
  switch (o) {
    case Objective::kAreaOverDepth: return "area_over_depth";
    case Objective::kArea: return "area";
    case Objective::kLayerEnergy: return "layer_energy";
  }
  return "?";
}

namespace {

// The choices as (key, JSON value) pairs in ResolvedMethod's order: strings, booleans, the shortest
// decimal that reads back to restraint_mm, DOF names in arrays.
std::vector<std::pair<std::string, std::string>> MethodFields(const ResolvedMethod& m) {
  const auto quoted = [](std::string_view name) {
    std::string q(1, '"');
    q.append(name).push_back('"');
    return q;
  };
  const auto boolean = [](bool b) { return std::string(b ? "true" : "false"); };
  const auto names = [&](const std::vector<Dof>& dofs) {
    std::string a = "[";
    for (size_t i = 0; i < dofs.size(); ++i) a.append(i ? "," : "").append(quoted(DofName(dofs[i])));
    a.push_back(']');
    return a;
  };
  char restraint[32];
  const auto [end, ec] = std::to_chars(restraint, restraint + sizeof restraint, m.restraint_mm);
  JOINTSYNTH_DEMAND(ec == std::errc());
  return {{"step_search", quoted(StepSearchName(m.step_search))},
          {"linear_prediction", boolean(m.linear_prediction)},
          {"lead_in", boolean(m.lead_in)},
          {"press_solve", quoted(PressSolveName(m.press))},
          {"volume", quoted(VolumeMeasureName(m.volume))},
          {"area", quoted(AreaMeasureName(m.area))},
          {"energy", quoted(EnergyModelName(m.energy))},
          {"objective", quoted(ObjectiveName(m.objective))},
          {"restraint_mm", std::string(restraint, end)},
          {"free", names(m.free)},
          {"held", names(m.held)}};
}

}  // namespace

std::string MethodJson(const ResolvedMethod& method) {
  std::string out = "{";
  for (const auto& [key, value] : MethodFields(method)) {
    if (out.size() > 1) out.push_back(',');
    out.append(1, '"').append(key).append("\":").append(value);
  }
  out.push_back('}');
  return out;
}

std::string MethodTomlComment(const ResolvedMethod& method) {
  std::string out = "# resolved method (what this scene runs; comments, not keys):\n";
  for (const auto& [key, value] : MethodFields(method)) out.append("#   ").append(key).append(" = ").append(value).append("\n");
  return out;
}

}  // namespace jointsynth

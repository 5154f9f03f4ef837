#include "sim/run/stability.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "bridge/render/plot.h"
#include "sim/run/run_files.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"

namespace jointsynth {

namespace {

// "+0.5" or "-0.5" (appended, not `"+" + string`: GCC 12 warns falsely on that at -O3).
std::string Signed(double v) {
  std::string out = v >= 0 ? "+" : "";
  out += FormatDouble(v);
  return out;
}

}  // namespace

std::vector<StabilityVariant> StabilityVariants(const SceneSpec& spec) {
  std::vector<StabilityVariant> out;
  const auto add = [&](std::string name, const std::function<void(SceneSpec&)>& change) {
    StabilityVariant v{std::move(name), spec};
    change(v.spec);
    out.push_back(std::move(v));
  };
  if (ResolveMethod(spec).energy == EnergyModel::kWinklerLayer) {
    // The layer ± 0.5 mm: the uniform layer's thickness, or what is added to the scanned gap.
    const bool uniform = spec.congruence.layer == CongruenceSpec::Layer::kUniform;
    for (const double dh : {0.5, -0.5}) {
      if (uniform && spec.congruence.cartilage_mm + dh < 0.1) continue;
      if (uniform)
        add("cartilage_mm" + Signed(dh), [dh](SceneSpec& s) { s.congruence.cartilage_mm += dh; });
      else
        add("thickness_offset_mm" + Signed(dh), [dh](SceneSpec& s) { s.congruence.thickness_offset_mm += dh; });
    }
    add("load_mm3*2", [](SceneSpec& s) { s.load.load_mm3 *= 2; });
    add("load_mm3/2", [](SceneSpec& s) { s.load.load_mm3 /= 2; });
  } else {
    add("v0_mm3*2", [](SceneSpec& s) { s.contact_volume.v0_mm3 *= 2; });
    add("v0_mm3/2", [](SceneSpec& s) { s.contact_volume.v0_mm3 /= 2; });
  }
  for (const Dof dof : FreeDofs(spec.motion)) {
    const double shift = IsAngular(dof) ? DofFromFileUnit(dof, kStabilityShiftDeg) : kStabilityShiftMm;
    const std::string unit = IsAngular(dof) ? "deg" : "mm";
    const double file_shift = IsAngular(dof) ? kStabilityShiftDeg : kStabilityShiftMm;
    for (const double sign : {1.0, -1.0})
      add("initial." + std::string(DofName(dof)) + Signed(sign * file_shift) + unit,
          [=](SceneSpec& s) { s.motion.initial[static_cast<int>(dof)] += sign * shift; });
  }
  return out;
}

double PathBand_deg(const std::vector<StepRecord>& base, const std::vector<StepRecord>& variant) {
  JOINTSYNTH_DEMAND(base.size() == variant.size());
  double band = 0;
  for (size_t k = 0; k < base.size(); ++k) {
    const PoseMeasures& a = base[k].measures;
    const PoseMeasures& b = variant[k].measures;
    if (a.feasible != b.feasible) band = std::max(band, kUnpredictedBandDeg);
    if (!a.feasible || !b.feasible) continue;
    for (int d = 3; d < kNumDofs; ++d) band = std::max(band, std::abs(b.pose[d] - a.pose[d]) * 180.0 / M_PI);
  }
  return band;
}

Expected<StabilityResult> RunStability(const Scene& base, const std::vector<StepRecord>& base_steps,
                                       const StabilityOptions& options) {
  const std::vector<StabilityVariant> variants = StabilityVariants(base.spec);
  StabilityResult result;
  PathSearchOptions search = options.search;
  search.on_step = nullptr;
  search.max_new_steps = -1;
  const auto stop = [&] { return search.stop_requested && search.stop_requested(); };
  for (size_t i = 0; i < variants.size(); ++i) {
    const StabilityVariant& v = variants[i];
    if (stop()) {
      result.stopped = true;
      return result;
    }
    Expected<Scene> scene = BuildScene(v.spec);
    if (!scene.ok()) {
      Error e = scene.error();
      e.message = "stability variant " + v.name + ": " + e.message;
      return e;
    }
    const ContactModel model(*scene, search.threads);
    StabilityVariantResult r;
    r.name = v.name;
    r.steps = RunPathSearch(model, search);
    if (stop()) {  // the variant's path may be cut short
      result.stopped = true;
      return result;
    }
    r.band_deg = PathBand_deg(base_steps, r.steps);
    for (const StepRecord& s : r.steps) r.infeasible_steps += !s.measures.feasible;
    result.band_deg = std::max(result.band_deg, r.band_deg);
    result.variants.push_back(std::move(r));
    if (options.on_variant) options.on_variant(i + 1, variants.size(), v.name);
  }
  return result;
}

namespace {

void AppendPathRows(std::string& out, const std::string& name, const MotionSpec& motion,
                    const std::vector<StepRecord>& steps) {
  for (const StepRecord& s : steps) {
    out.append(name).append(",").append(FormatDouble(motion.StepValueInFileUnit(s.step_value)));
    for (int d = 0; d < kNumDofs; ++d) {
      out += ',';
      if (s.measures.feasible) out += FormatDouble(DofToFileUnit(Dof(d), s.measures.pose[d]));
    }
    out += '\n';
  }
}

}  // namespace

Expected<std::vector<std::filesystem::path>> WriteStabilityFiles(const std::filesystem::path& dir, const Scene& scene,
                                                                 const std::vector<StepRecord>& base_steps,
                                                                 const StabilityResult& result) {
  const MotionSpec& motion = scene.spec.motion;
  nlohmann::ordered_json j;
  j["band_deg"] = result.band_deg;
  j["stable"] = result.stable();
  j["threshold_deg"] = kStableBandDeg;
  j["rule"] = "each variant reruns the path with one input changed; band = max |delta| of roll, pitch, yaw from the "
              "base path over the steps (a step feasible in one path only: 180)";
  nlohmann::ordered_json variants = nlohmann::ordered_json::array();
  for (const StabilityVariantResult& v : result.variants)
    variants.push_back({{"name", v.name}, {"band_deg", v.band_deg}, {"infeasible_steps", v.infeasible_steps}});
  j["variants"] = std::move(variants);
  std::string csv = "variant,step";
  for (const char* c : kPoseColumns) csv += std::string(",") + c;
  csv += "\n";
  AppendPathRows(csv, "base", motion, base_steps);
  for (const StabilityVariantResult& v : result.variants) AppendPathRows(csv, v.name, motion, v.steps);
  std::vector<std::filesystem::path> written;
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"stability.json", j.dump(2) + "\n"},
                                   {"stability.csv", csv}}) {
    if (Expected<bool> ok = WriteFileAtomic(dir / name, text); !ok.ok()) return ok.error();
    written.push_back(dir / name);
  }
  // roll, pitch, yaw against the step: the base path, then each variant.
  const std::string step_label = std::string(DofName(motion.step)) + " (" + std::string(DofUnit(motion.step)) + ")";
  std::vector<PlotPanel> panels;
  for (int d = 3; d < kNumDofs; ++d) {
    PlotPanel panel{std::string(DofName(Dof(d))), step_label, std::string(DofName(Dof(d))) + " (deg)", {}};
    const auto series = [&](const std::string& label, const std::vector<StepRecord>& steps) {
      PlotSeries s{label, {}, {}};
      for (const StepRecord& r : steps) {
        s.x.push_back(motion.StepValueInFileUnit(r.step_value));
        s.y.push_back(r.measures.feasible ? DofToFileUnit(Dof(d), r.measures.pose[d])
                                          : std::numeric_limits<double>::quiet_NaN());
      }
      return s;
    };
    panel.series.push_back(series("base", base_steps));
    for (const StabilityVariantResult& v : result.variants) panel.series.push_back(series(v.name, v.steps));
    panels.push_back(std::move(panel));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir / "plots", ec);
  if (ec) return Error{(dir / "plots").string(), 0, "", "cannot create the folder: " + ec.message()};
  PlotOptions options;
  options.title = "stability: the path under each variant (band " + FormatShort(result.band_deg, 3) + " deg)";
  options.columns = 3;
  options.height_px = 500;
  Expected<std::filesystem::path> plot = WritePlot(dir / "plots" / "stability.svg", panels, options);
  if (!plot.ok()) return plot.error();
  written.push_back(*plot);
  return written;
}

}  // namespace jointsynth

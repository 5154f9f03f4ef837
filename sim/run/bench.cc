#include "sim/run/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "sim/scene/scene.h"

namespace jointsynth {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string Format(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

}  // namespace

Expected<std::vector<BenchCase>> RunBench(const std::filesystem::path& scene_file, const BenchOptions& options) {
  std::vector<BenchCase> cases;
  for (const BenchConfig& config : options.configs) {
    if (options.on_config) options.on_config(config, cases.size(), options.configs.size());
    BenchCase c;
    c.config = config;
    auto t0 = Clock::now();
    Expected<Scene> scene = LoadScene(scene_file, options.load);
    if (!scene.ok()) return scene.error();
    c.load_s = Since(t0);
    t0 = Clock::now();
    const ContactModel model(*scene, config.threads);
    c.model_s = Since(t0);
    switch (scene->spec.motion.criterion) {  // as the scene file names it
      case Criterion::kHamilton: c.criterion = "hamilton"; break;
      case Criterion::kContactArea: c.criterion = "contact_area"; break;
      case Criterion::kCongruence: c.criterion = "congruence"; break;
    }

    // One V0-solved (or load-solved) evaluation at the initial pose, on the configuration's workers;
    // each repeat cold (no earlier pass to read candidates from).
    {
      EvaluatorPool pool(model, config.threads, EvaluatorOptions{.cull = config.cull});
      std::vector<double> ms;
      for (int r = 0; r < std::max(1, options.evaluation_repeats); ++r) {
        pool.ForgetEarlierPasses();
        const auto t = Clock::now();
        const std::vector<PoseMeasures> m = pool.Evaluate({scene->spec.motion.initial});
        ms.push_back(1e3 * Since(t));
        c.evaluation_overlaps = m[0].overlap_evaluations;
        c.evaluation_layer_passes = m[0].layer_passes;
      }
      std::sort(ms.begin(), ms.end());
      c.evaluation_ms = ms[ms.size() / 2];
    }

    PathSearchOptions search;
    search.threads = config.threads;
    search.evaluator.cull = config.cull;
    search.max_new_steps = options.steps;
    t0 = Clock::now();
    c.records = RunPathSearch(model, search);
    c.steps_s = Since(t0);
    c.steps = static_cast<int>(c.records.size());
    for (const StepRecord& s : c.records) {
      c.evaluations += s.evaluations;
      c.overlap_evaluations += s.overlap_evaluations;
      c.layer_passes += s.layer_passes;
      c.full_layer_passes += s.full_layer_passes;
    }
    if (!cases.empty()) {
      const std::vector<StepRecord>& first = cases.front().records;
      c.identical_to_first = first.size() == c.records.size();
      for (size_t i = 0; c.identical_to_first && i < first.size(); ++i)
        c.identical_to_first = first[i].measures.feasible == c.records[i].measures.feasible &&
                               first[i].measures.pose == c.records[i].measures.pose &&
                               first[i].measures.f == c.records[i].measures.f;
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string FormatBenchTable(const std::vector<BenchCase>& cases, const std::string& scene_name) {
  std::string out = "jointsynth bench " + scene_name + " (wall clock; includes whatever else runs on the machine)\n\n";
  out += "| |";
  for (const BenchCase& c : cases)
    out.append(" ").append(c.config.label).append(" (").append(std::to_string(c.config.threads)).append(" thr) |");
  if (cases.size() >= 2) out += " last / first |";
  out += "\n|---|";
  for (size_t i = 0; i < cases.size() + (cases.size() >= 2); ++i) out += "---|";
  out += "\n";
  const auto row = [&](const std::string& name, auto value, const char* format) {
    // Appends only: GCC 12's -Wrestrict misfires on `"literal" + std::string` at -O3.
    out.append("| ").append(name).append(" |");
    for (const BenchCase& c : cases) out.append(" ").append(Format(format, static_cast<double>(value(c)))).append(" |");
    if (cases.size() >= 2) {
      const double a = static_cast<double>(value(cases.front())), b = static_cast<double>(value(cases.back()));
      out.append(" ").append(a > 0 ? Format("%.2f×", b / a) : std::string("–")).append(" |");
    }
    out += "\n";
  };
  // The congruence criterion's scene loads its distance field and surface samples with the bodies,
  // and solves each pose for the load in layer passes rather than for V0 in overlap evaluations.
  const bool congruence = !cases.empty() && cases.front().criterion == "congruence";
  row(congruence ? "load: scene + voxelise + distance field and samples, s" : "load: scene + voxelise, s",
      [](const BenchCase& c) { return c.load_s; }, "%.2f");
  row(congruence ? "contact model (load options), s" : "contact model (blur, surfaces), s", [](const BenchCase& c) { return c.model_s; }, "%.2f");
  row("one evaluation at the initial pose, ms", [](const BenchCase& c) { return c.evaluation_ms; }, "%.1f");
  if (congruence) {
    row("  its layer passes", [](const BenchCase& c) { return c.evaluation_layer_passes; }, "%.0f");
  } else {
    row("  its overlap evaluations", [](const BenchCase& c) { return c.evaluation_overlaps; }, "%.0f");
  }
  row("steps", [](const BenchCase& c) { return c.steps; }, "%.0f");
  row("steps, s", [](const BenchCase& c) { return c.steps_s; }, "%.2f");
  if (congruence) {
    row("load-solved evaluations", [](const BenchCase& c) { return c.evaluations; }, "%.0f");
    row("layer passes", [](const BenchCase& c) { return c.layer_passes; }, "%.0f");
    row("  of them full", [](const BenchCase& c) { return c.full_layer_passes; }, "%.0f");
  } else {
    row("V0-solved evaluations", [](const BenchCase& c) { return c.evaluations; }, "%.0f");
    row("overlap evaluations", [](const BenchCase& c) { return c.overlap_evaluations; }, "%.0f");
  }
  row("ms per evaluation (steps)", [](const BenchCase& c) { return c.evaluations ? 1e3 * c.steps_s / c.evaluations : 0.0; }, "%.1f");
  row("total: load + model + steps, s", [](const BenchCase& c) { return c.load_s + c.model_s + c.steps_s; }, "%.2f");
  out += "\npaths bitwise identical to the first column: ";
  bool all = true;
  for (const BenchCase& c : cases) all = all && c.identical_to_first;
  out += all ? "yes\n" : "NO\n";
  out += "(the thesis: about one minute per contact evaluation, a day per simulation)\n";
  return out;
}

std::string BenchJson(const std::vector<BenchCase>& cases, const std::string& scene_name) {
  nlohmann::ordered_json j;
  j["scene"] = scene_name;
  bool all = true;
  for (const BenchCase& c : cases) all = all && c.identical_to_first;
  j["identical"] = all;
  j["criterion"] = cases.empty() ? std::string() : cases.front().criterion;
  nlohmann::ordered_json configs = nlohmann::ordered_json::array();
  for (const BenchCase& c : cases) {
    nlohmann::ordered_json o;
    o["label"] = c.config.label;
    o["threads"] = c.config.threads;
    o["cull"] = c.config.cull;
    o["load_s"] = c.load_s;
    o["model_s"] = c.model_s;
    o["evaluation_ms"] = c.evaluation_ms;
    o["evaluation_overlaps"] = c.evaluation_overlaps;
    o["evaluation_layer_passes"] = c.evaluation_layer_passes;
    o["steps"] = c.steps;
    o["steps_s"] = c.steps_s;
    o["evaluations"] = c.evaluations;
    o["overlap_evaluations"] = c.overlap_evaluations;
    o["layer_passes"] = c.layer_passes;
    o["full_layer_passes"] = c.full_layer_passes;
    o["ms_per_evaluation"] = c.evaluations ? nlohmann::ordered_json(1e3 * c.steps_s / c.evaluations) : nullptr;
    o["total_s"] = c.load_s + c.model_s + c.steps_s;
    o["identical_to_first"] = c.identical_to_first;
    configs.push_back(std::move(o));
  }
  j["configs"] = std::move(configs);
  return j.dump() + "\n";
}

}  // namespace jointsynth

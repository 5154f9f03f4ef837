#include "sim/validation/validation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "sim/run/run_files.h"

namespace jointsynth {
namespace {

constexpr int kMinPlateaus = 4;
constexpr int kMinJumps = 3;

std::vector<double> Column(const std::vector<StepRecord>& steps, Dof dof) {
  std::vector<double> out;
  for (const StepRecord& s : steps) out.push_back(DofToFileUnit(dof, s.measures.pose[static_cast<int>(dof)]));
  return out;
}

double TotalVariation(const std::vector<double>& v) {
  double tv = 0;
  for (size_t i = 1; i < v.size(); ++i) tv += std::abs(v[i] - v[i - 1]);
  return tv;
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

bool AllFeasible(const std::vector<StepRecord>& steps) {
  return std::all_of(steps.begin(), steps.end(), [](const StepRecord& s) { return s.measures.feasible; });
}

void CommonChecks(ValidationCase& c, bool tracking_required) {
  const auto& fr = c.fletcher_reeves;
  const auto& ex = c.exhaustive;
  c.checks.push_back({"every frame is feasible (both searches)", AllFeasible(fr) && AllFeasible(ex), true, ""});
  double worst = 1e9;
  int worst_frame = -1;
  for (size_t k = 0; k < std::min<size_t>(10, fr.size()); ++k) {
    if (!fr[k].measures.feasible || !ex[k].measures.feasible || ex[k].measures.f <= 0) continue;
    const double ratio = fr[k].measures.f / ex[k].measures.f;
    if (ratio < worst) {
      worst = ratio;
      worst_frame = static_cast<int>(k);
    }
  }
  c.checks.push_back({"FR tracks the exhaustive f over the first ten frames", worst >= 1 - kTrackingTolerance,
                      tracking_required,
                      Fmt("worst f_FR/f_exhaustive = %.3f at frame %.0f; threshold %.2f", worst, worst_frame,
                          1 - kTrackingTolerance) +
                          (tracking_required ? "" : " (informational: the exhaustive grid holds the exactly "
                                                    "lattice-aligned pose, DESIGN §16)")});
  const double tv_fr = TotalVariation(Column(fr, Dof::kYaw)), tv_ex = TotalVariation(Column(ex, Dof::kYaw));
  c.checks.push_back({"FR's path is smoother than the exhaustive path (total variation of yaw)", tv_fr <= tv_ex, true,
                      Fmt("FR %.1f deg, exhaustive %.1f deg", tv_fr, tv_ex)});
}

void CubeChecks(ValidationCase& c) {
  const std::vector<double> yaw = Column(c.fletcher_reeves, Dof::kYaw);
  int plateaus = 0, jumps = 0;
  for (size_t i = 1; i < yaw.size(); ++i) {
    const double d = std::abs(yaw[i] - yaw[i - 1]);
    plateaus += d < 1.0;
    jumps += d >= 3.0;
  }
  const size_t n = yaw.size();
  double first = 0, last = 0;
  for (size_t i = 0; i < 4 && i < n; ++i) {
    first += yaw[i] / 4;
    last += yaw[n - 1 - i] / 4;
  }
  c.checks.push_back({"the cube's yaw moves in a staircase", plateaus >= kMinPlateaus && jumps >= kMinJumps, true,
                      std::to_string(plateaus) + " plateaus (|dyaw| < 1 deg; need " + std::to_string(kMinPlateaus) +
                          "), " + std::to_string(jumps) + " jumps (>= 3 deg; need " + std::to_string(kMinJumps) + ")"});
  c.checks.push_back({"the cube's yaw descends", last <= first - 8.0, true,
                      Fmt("mean yaw of the first four frames %.1f deg, of the last four %.1f deg", first, last)});
  const double depth = MaxAbs(Column(c.fletcher_reeves, Dof::kZ));
  const double roll = MaxAbs(Column(c.fletcher_reeves, Dof::kRoll));
  const double pitch = MaxAbs(Column(c.fletcher_reeves, Dof::kPitch));
  c.checks.push_back({"depth, roll and pitch stay small", depth <= 1.0 && roll <= 10 && pitch <= 10, true,
                      Fmt("max |depth| %.2f mm, |roll| %.1f deg, |pitch| %.1f deg", depth, roll, pitch)});
}

void TrackChecks(ValidationCase& c) {
  for (const auto* path : {&c.fletcher_reeves, &c.exhaustive}) {
    const std::vector<double> yaw = Column(*path, Dof::kYaw);
    const size_t peak = static_cast<size_t>(std::max_element(yaw.begin(), yaw.end()) - yaw.begin());
    const bool ok = yaw[peak] >= 8.0 && peak > 0 && peak + 1 < yaw.size() && yaw.back() <= yaw[peak] - 8.0;
    c.checks.push_back({std::string("the ellipsoid's yaw rises, then falls (") +
                            (path == &c.fletcher_reeves ? "FR" : "exhaustive") + ")",
                        ok, true,
                        Fmt("peak %.1f deg at frame %.0f, last frame %.1f deg", yaw[peak], static_cast<double>(peak),
                            yaw.back())});
  }
  const double roll = MaxAbs(Column(c.fletcher_reeves, Dof::kRoll));
  const double pitch = MaxAbs(Column(c.fletcher_reeves, Dof::kPitch));
  c.checks.push_back({"roll and pitch stay small", roll <= 10 && pitch <= 10, true,
                      Fmt("max |roll| %.1f deg, |pitch| %.1f deg", roll, pitch)});
}

}  // namespace

bool ValidationCase::passed() const {
  return std::all_of(checks.begin(), checks.end(),
                     [](const ValidationCheck& c) { return c.passed || !c.required; });
}

Expected<std::vector<ValidationCase>> RunSyntheticValidation(const ValidationOptions& options) {
  std::vector<ValidationCase> cases;
  bool stopped = false;  // once asked to stop, stay stopped
  const auto stop = [&] { return stopped = stopped || (options.stop_requested && options.stop_requested()); };
  for (const char* name : {"cube_over_sphere", "ellipsoid_in_track"}) {
    Expected<Scene> scene = LoadScene(options.scenes_dir / (std::string(name) + ".toml"));
    if (!scene.ok()) return scene.error();
    const ContactModel model(*scene, options.threads);
    ValidationCase c;
    c.name = name;
    for (SearchKind kind : {SearchKind::kFletcherReeves, SearchKind::kExhaustive}) {
      PathSearchOptions search;
      search.kind = kind;
      search.threads = options.threads;
      search.stop_requested = stop;
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<StepRecord> steps = RunPathSearch(model, search);
      if (stopped) return cases;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool fr = kind == SearchKind::kFletcherReeves;
      if (!options.out_dir.empty()) {
        RunInfo info;
        info.command = fr ? "simulate" : "exhaustive";
        info.kind = kind;
        info.version = JOINTSYNTH_VERSION;
        info.threads = options.threads;
        info.total_seconds = seconds;
        Expected<bool> ok =
            WriteRunFolder(options.out_dir / name / (fr ? "fletcher_reeves" : "exhaustive"), *scene, steps, info);
        if (!ok.ok()) return ok.error();
      }
      (fr ? c.fletcher_reeves : c.exhaustive) = std::move(steps);
      (fr ? c.fr_seconds : c.exhaustive_seconds) = seconds;
    }
    CommonChecks(c, c.name == "cube_over_sphere");
    if (c.name == "cube_over_sphere")
      CubeChecks(c);
    else
      TrackChecks(c);
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string FormatValidationCase(const ValidationCase& c, Dof step) {
  std::string out = "== " + c.name + " (Fletcher-Reeves " + Fmt("%.2f s", c.fr_seconds) + ", exhaustive " +
                    Fmt("%.2f s", c.exhaustive_seconds) + ")\n";
  out += " frame  step " + std::string(DofUnit(step)) +
         "   FR: depth    roll   pitch     yaw          f  |  EX: depth    roll   pitch     yaw          f   FR/EX\n";
  for (size_t k = 0; k < c.fletcher_reeves.size() && k < c.exhaustive.size(); ++k) {
    const StepRecord& a = c.fletcher_reeves[k];
    const StepRecord& b = c.exhaustive[k];
    char line[512];
    const auto pose = [](const StepRecord& s, int d) { return DofToFileUnit(Dof(d), s.measures.pose[d]); };
    std::snprintf(line, sizeof line,
                  "%6zu %8.2f   %8.2f %7.2f %7.2f %7.2f %10.3f  |  %8.2f %7.2f %7.2f %7.2f %10.3f   %5.2f\n", k,
                  DofToFileUnit(step, a.step_value), pose(a, 2), pose(a, 3), pose(a, 4), pose(a, 5), a.measures.f,
                  pose(b, 2), pose(b, 3), pose(b, 4), pose(b, 5), b.measures.f,
                  b.measures.f > 0 ? a.measures.f / b.measures.f : 0.0);
    out += line;
  }
  for (const ValidationCheck& check : c.checks)
    out += std::string(check.passed ? "  PASS  " : check.required ? "  FAIL  " : "  INFO  ") + check.name +
           (check.detail.empty() ? "" : ": " + check.detail) + "\n";
  return out;
}

}  // namespace jointsynth

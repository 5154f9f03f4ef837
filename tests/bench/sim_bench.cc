// Where a path step's time goes, on the synthetic scenes (docs/method.md#synthetic-cases, docs/method.md#speed): one V0-solved evaluation
// (ContactEvaluator::Evaluate), the contact area alone (Area_mm2), the kernel overlap alone
// (Overlap_mm3), one central-difference gradient (2n V0-solved evaluations through an EvaluatorPool)
// and one whole Fletcher–Reeves step of the path (RunPathSearch, first step), each with method
// thesis (as in the scene files) and robust (docs/method.md#robust-method defaults applied to the same scene).
// Single thread (the pool runs inline), FCL culling on, as `simulate --threads 1` runs.
//
// Arguments: scene (0 cube_over_sphere, 1 ellipsoid_in_track), method (0 thesis, 1 robust).
// The pose for Area/Overlap/gradient is the first step's initial pose with y solved for V0; the
// Evaluate benchmark starts the V0 search at the scene's initial y, as the first step does.
//
//   build-*/tests/bench/sim_bench --benchmark_min_time=0.5
//
// Real bones: with JOINTSYNTH_DATA set (the data folder), BM_Real* time the same pieces on
// scenes/bench/jma_norm01_roll16.toml (Norm_01, robust) at 1 and 2 threads, as `simulate --threads T`
// runs a lone evaluation: the pool's team on the evaluator's bricks and bins. Without it they are
// not registered.
//
//   JOINTSYNTH_DATA=../shared/data build/tests/bench/sim_bench --benchmark_filter=Real
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "bridge/collision/broad_phase.h"
#include "sim/scene/pose.h"
#include "sim/search/contact_evaluator.h"
#include "sim/search/path_search.h"
#include "sim/scene/scene.h"
#include "voxel/contact/winkler_layer.h"

namespace jointsynth {
namespace {

struct Case {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<ContactModel> model;  // refers to *scene
  PoseVector start;                     // first step, initial y
  PoseVector solved;                    // start with y solved for V0
};

const char* const kSceneFiles[] = {"cube_over_sphere.toml", "ellipsoid_in_track.toml"};

Scene LoadOrAbort(const std::string& file) {
  Expected<Scene> loaded = LoadScene(file);
  if (!loaded.ok()) {
    std::fprintf(stderr, "sim_bench: %s\n", loaded.error().ToString().c_str());
    std::abort();
  }
  return std::move(loaded).value();
}

// The contact model of c.scene (built on `threads` workers), the first step's pose and that pose
// with y solved for V0.
void FinishCase(const std::string& file, int threads, Case& c) {
  c.model = std::make_unique<ContactModel>(*c.scene, threads);
  const MotionSpec& motion = c.scene->spec.motion;
  c.start = motion.initial;
  c.start[static_cast<int>(motion.step)] = motion.from;
  ContactEvaluator evaluator(*c.model);
  const PoseMeasures m = evaluator.Evaluate(c.start);
  if (!m.feasible) {
    std::fprintf(stderr, "sim_bench: %s: the first step's initial pose is infeasible: %s\n", file.c_str(),
                 m.reason.c_str());
    std::abort();
  }
  c.solved = m.pose;
}

Case& GetCase(int scene_index, int method_index) {
  static std::map<std::pair<int, int>, Case> cases;
  auto it = cases.find({scene_index, method_index});
  if (it != cases.end()) return it->second;
  const std::string file = std::string(JOINTSYNTH_SOURCE_DIR) + "/scenes/" + kSceneFiles[scene_index];
  Scene loaded = LoadOrAbort(file);
  Case c;
  if (method_index == 0) {
    c.scene = std::make_unique<Scene>(std::move(loaded));
  } else {
    SceneSpec spec = loaded.spec;
    spec.method = Method::kRobust;
    spec.ApplyMethodDefaults();
    Expected<Scene> built = BuildScene(std::move(spec));
    if (!built.ok()) {
      std::fprintf(stderr, "sim_bench: %s\n", built.error().ToString().c_str());
      std::abort();
    }
    c.scene = std::make_unique<Scene>(std::move(built).value());
  }
  FinishCase(file, 1, c);
  return cases.emplace(std::make_pair(scene_index, method_index), std::move(c)).first->second;
}

void Label(benchmark::State& state) {
  state.SetLabel(std::string(state.range(0) == 0 ? "cube_over_sphere" : "ellipsoid_in_track") +
                 (state.range(1) == 0 ? " thesis" : " robust"));
}

void BM_Evaluate(benchmark::State& state) {
  Case& c = GetCase(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  ContactEvaluator evaluator(*c.model);
  int overlaps = 0;
  for (auto _ : state) {
    const PoseMeasures m = evaluator.Evaluate(c.start);
    overlaps = m.overlap_evaluations;
    benchmark::DoNotOptimize(m.f);
  }
  state.counters["overlaps"] = overlaps;
  Label(state);
}

void BM_Area(benchmark::State& state) {
  Case& c = GetCase(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  ContactEvaluator evaluator(*c.model);
  double area = 0;
  for (auto _ : state) {
    area = evaluator.Area_mm2(c.solved);
    benchmark::DoNotOptimize(area);
  }
  state.counters["area_mm2"] = area;
  Label(state);
}

void BM_Overlap(benchmark::State& state) {
  Case& c = GetCase(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  ContactEvaluator evaluator(*c.model);
  double volume = 0;
  for (auto _ : state) {
    volume = evaluator.Overlap_mm3(c.solved);
    benchmark::DoNotOptimize(volume);
  }
  state.counters["volume_mm3"] = volume;
  Label(state);
}

// ±s_i along each free DOF around the solved pose: 2n V0-solved evaluations in one batch.
void BM_Gradient(benchmark::State& state) {
  Case& c = GetCase(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const SceneSpec& spec = c.scene->spec;
  std::vector<PoseVector> poses;
  for (Dof d : FreeDofs(spec.motion)) {
    const double s = spec.optimizer.GradientStep(d);
    for (double sign : {+1.0, -1.0}) {
      PoseVector p = c.solved;
      p[static_cast<int>(d)] += sign * s;
      poses.push_back(p);
    }
  }
  EvaluatorPool pool(*c.model, 1);
  for (auto _ : state) {
    const std::vector<PoseMeasures> m = pool.Evaluate(poses);
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["evaluations"] = static_cast<double>(poses.size());
  Label(state);
}

// The path's first step: Fletcher–Reeves (thesis) or tracking + polish (robust) from the initial pose.
void BM_PathStep(benchmark::State& state) {
  Case& c = GetCase(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PathSearchOptions options;
  options.threads = 1;
  options.max_new_steps = 1;
  int evaluations = 0, iterations = 0;
  for (auto _ : state) {
    const std::vector<StepRecord> steps = RunPathSearch(*c.model, options);
    evaluations = steps.front().evaluations;
    iterations = steps.front().iterations;
    benchmark::DoNotOptimize(steps.data());
  }
  state.counters["evaluations"] = evaluations;
  state.counters["iterations"] = iterations;
  Label(state);
}

void Args(benchmark::internal::Benchmark* b) {
  for (int scene = 0; scene < 2; ++scene)
    for (int method = 0; method < 2; ++method) b->Args({scene, method});
  b->Unit(benchmark::kMillisecond);
}

// The real-bone case: the first step's pose at the scanned y, and with y solved for V0.
Case& GetRealCase() {
  static Case c = [] {
    const std::string file = std::string(JOINTSYNTH_SOURCE_DIR) + "/scenes/bench/jma_norm01_roll16.toml";
    Case r;
    r.scene = std::make_unique<Scene>(LoadOrAbort(file));
    FinishCase(file, 2, r);
    return r;
  }();
  return c;
}

// One V0-solved evaluation (a batch of one pose: every worker on its bricks), from the first step's
// pose at the scanned y (kFirstStep) or from the scene's initial pose (kInitial, as `jointsynth bench`
// times it: the bodies apart there, so the search presses from V = 0).
enum RealStart { kFirstStep, kInitial };
template <RealStart kStart>
void BM_RealEvaluate(benchmark::State& state) {
  Case& c = GetRealCase();
  EvaluatorPool pool(*c.model, static_cast<int>(state.range(0)));
  const PoseVector start = kStart == kFirstStep ? c.start : c.scene->spec.motion.initial;
  int overlaps = 0;
  for (auto _ : state) {
    const std::vector<PoseMeasures> m = pool.Evaluate({start});
    overlaps = m[0].overlap_evaluations;
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["overlaps"] = overlaps;
}

// The pieces of that evaluation at the solved pose, on the pool's team.
template <bool kArea>
void BM_RealPiece(benchmark::State& state) {
  Case& c = GetRealCase();
  const int threads = static_cast<int>(state.range(0));
  ContactEvaluator evaluator(*c.model);
  std::unique_ptr<WorkerTeam> team = threads > 1 ? std::make_unique<WorkerTeam>(threads) : nullptr;
  evaluator.set_team(team.get());
  double value = 0;
  for (auto _ : state) {
    value = kArea ? evaluator.Area_mm2(c.solved) : evaluator.Overlap_mm3(c.solved);
    benchmark::DoNotOptimize(value);
  }
  state.counters[kArea ? "area_mm2" : "volume_mm3"] = value;
}

// The congruence criterion on Norm_01 (scenes/real/jma_norm01.toml, the scene joint-scene writes by
// default): the scanned pose (where the path's outward sweep starts) with the load solved.
Case& GetRealCongruenceCase() {
  static Case c = [] {
    const std::string file = std::string(JOINTSYNTH_SOURCE_DIR) + "/scenes/real/jma_norm01.toml";
    Case r;
    r.scene = std::make_unique<Scene>(LoadOrAbort(file));
    r.model = std::make_unique<ContactModel>(*r.scene, 2);
    r.start = r.scene->spec.motion.initial;
    const PoseMeasures m = ContactEvaluator(*r.model).Evaluate(r.start);
    if (!m.feasible) {
      std::fprintf(stderr, "sim_bench: %s: the scanned pose is infeasible: %s\n", file.c_str(), m.reason.c_str());
      std::abort();
    }
    r.solved = m.pose;
    return r;
  }();
  return c;
}

// One load-solved evaluation (as `jointsynth bench` counts them) at a line search's trial point: the
// balanced pose turned by 0.2 deg of roll and of pitch, so that the load solve starts off balance.
// kCold forgets the evaluator's earlier passes before each evaluation, so that it starts with a full
// layer pass; kNear alternates it with a pose 0.002 deg away, whose passes read the candidates of the
// one before (a line search's last trials).
enum class Trial { kCold, kNear };
template <Trial kTrial>
void BM_RealCongruenceEvaluate(benchmark::State& state) {
  Case& c = GetRealCongruenceCase();
  EvaluatorPool pool(*c.model, static_cast<int>(state.range(0)));
  const double deg = std::numbers::pi / 180;
  PoseVector trials[2] = {c.solved, c.solved};
  trials[0][3] += 0.2 * deg;
  trials[0][4] += 0.2 * deg;
  trials[1][3] += 0.202 * deg;
  trials[1][4] += 0.202 * deg;
  int64_t evaluations = 0, passes = 0, full = 0;
  for (auto _ : state) {
    if (kTrial == Trial::kCold) pool.ForgetEarlierPasses();
    const std::vector<PoseMeasures> m = pool.Evaluate({trials[kTrial == Trial::kCold ? 0 : evaluations % 2]});
    ++evaluations;
    passes += m[0].layer_passes;
    full += m[0].full_layer_passes;
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["layer_passes"] = benchmark::Counter(static_cast<double>(passes) / std::max<int64_t>(1, evaluations));
  state.counters["full_passes"] = benchmark::Counter(static_cast<double>(full) / std::max<int64_t>(1, evaluations));
}

// One layer pass at the balance (voxel/contact/winkler_layer.h, second derivatives and the load
// solve's samples included), over the moving bricks the broad phase keeps.
void BM_RealWinklerPass(benchmark::State& state) {
  Case& c = GetRealCongruenceCase();
  const Scene& scene = *c.scene;
  const CongruenceBodies& bodies = *scene.congruence;
  const int threads = static_cast<int>(state.range(0));
  std::unique_ptr<WorkerTeam> team = threads > 1 ? std::make_unique<WorkerTeam>(threads) : nullptr;
  BroadPhase broad_phase(scene.fixed, scene.moving, CullOptions{.enabled = true, .reach_vox = c.model->reach_vox});
  const Eigen::Isometry3d X_WM = PoseToWorldMotion(c.solved, scene.origin_W_mm, scene.R_WN) * scene.moving.grid().X_WG();
  const Eigen::Isometry3d X_FW = scene.fixed.grid().X_WG().inverse();
  const CullResult& cull = broad_phase.Update(X_WM);
  std::vector<LayerSampleAlong> along;
  WinklerQuery q;
  q.X_FM = X_FW * X_WM;
  q.origin_F_mm = X_FW * (scene.origin_W_mm + scene.R_WN * c.solved.head<3>());
  q.load_direction_F = X_FW.linear() * bodies.load_direction_W;
  q.moving_brick_mask = &cull.moving_brick_mask;
  q.along_reach_mm = 1.0;
  q.along = &along;
  q.team = team.get();
  WinklerResult r;
  for (auto _ : state) {
    r = EvaluateWinklerLayer(*bodies.fixed_field_F, bodies.moving_samples_M, c.model->load_options.layer, q);
    benchmark::DoNotOptimize(r.energy_mm4);
  }
  state.counters["samples"] = static_cast<double>(bodies.moving_samples_M.size());
  state.counters["visited"] = static_cast<double>(r.samples_visited);
  state.counters["near_layer"] = static_cast<double>(along.size());
  state.counters["in_contact"] = static_cast<double>(r.samples_in_contact);
}

BENCHMARK(BM_Evaluate)->Apply(Args);
BENCHMARK(BM_Area)->Apply(Args);
BENCHMARK(BM_Overlap)->Apply(Args);
BENCHMARK(BM_Gradient)->Apply(Args);
BENCHMARK(BM_PathStep)->Apply(Args);

}  // namespace
}  // namespace jointsynth

int main(int argc, char** argv) {
  if (std::getenv("JOINTSYNTH_DATA")) {
    using namespace jointsynth;
    const auto add = [](const char* name, void (*bench)(benchmark::State&), int threads) {
      benchmark::RegisterBenchmark(name, bench)->Arg(threads)->Unit(benchmark::kMillisecond);
    };
    for (int threads : {1, 2}) {
      add("BM_RealEvaluate", BM_RealEvaluate<kFirstStep>, threads);
      add("BM_RealEvaluateFromInitial", BM_RealEvaluate<kInitial>, threads);
      add("BM_RealOverlap", BM_RealPiece<false>, threads);
      add("BM_RealArea", BM_RealPiece<true>, threads);
      add("BM_RealCongruenceEvaluate", BM_RealCongruenceEvaluate<Trial::kCold>, threads);
      add("BM_RealCongruenceEvaluateNear", BM_RealCongruenceEvaluate<Trial::kNear>, threads);
      add("BM_RealWinklerPass", BM_RealWinklerPass, threads);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

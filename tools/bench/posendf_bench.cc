// SPDX-License-Identifier: MIT
// Pose-NDF speed: value + input gradient per pose, single and batched, for the released
// architecture (random weights) and smaller ones, per instruction set; and the prior's share of a
// full fit. One thread. Run: build/tools/bench/posendf_bench [--benchmark_filter=...]
//   counters: us_per_pose (value + gradient), poses_per_s.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>

#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/pose_presets.h"
#include "bodyfit/prior/pose_ndf.h"
#include "bodyfit/prior/pose_ndf_cost_function.h"
#include "bodyfit/prior/pose_ndf_io.h"
#include "bodyfit/prior/pose_ndf_prior.h"
#include "bodyfit/prior/pose_projection.h"

namespace bodyfit {
namespace {

PoseNdfArchitecture Architecture(int which) {
  PoseNdfArchitecture a = PoseNdfArchitecture::Official();
  if (which == 1) a.distance_layers = {256, 256, 256, 128, 1};  // 0.20 M parameters
  if (which == 2) a.distance_layers = {128, 128, 64, 1};        // 0.045 M parameters
  return a;
}

// 0..2: random weights (PoseNdf::Random); 3: the shipped network (assets/prior/posendf_default.bpn,
// 0.13 M parameters, what `--prior posendf` fits with).
const PoseNdf& Net(int which) {
  static const PoseNdf nets[4] = {PoseNdf::Random(Architecture(0), 1), PoseNdf::Random(Architecture(1), 1),
                                  PoseNdf::Random(Architecture(2), 1),
                                  ReadPoseNdf(BODYFIT_ASSETS_DIR "/prior/posendf_default.bpn")};
  return nets[which];
}

const char* kArchNames[4] = {"official_1.37M", "small_0.20M", "tiny_0.045M", "shipped_0.13M"};
const PoseNdfIsa kIsas[3] = {PoseNdfIsa::kGeneric, PoseNdfIsa::kAvx2, PoseNdfIsa::kAvx512};

const PoseNdfPrecision kPrecisions[4] = {PoseNdfPrecision::kFloat, PoseNdfPrecision::kDouble,
                                         PoseNdfPrecision::kHalfWeights, PoseNdfPrecision::kInt8Weights};
const char* kPrecisionNames[4] = {" float", " double", " half-weights", " int8-weights"};

// Args: architecture, isa index, batch size, precision (0 float, 1 double, 2 half weights,
// 3 int8 weights).
void BM_ValueAndGradient(benchmark::State& state) {
  const PoseNdf& net = Net(static_cast<int>(state.range(0)));
  const PoseNdfIsa isa = kIsas[state.range(1)];
  const int n = static_cast<int>(state.range(2));
  const PoseNdfEvalOptions options{kPrecisions[state.range(3)], isa};
  state.SetLabel(std::string(kArchNames[state.range(0)]) + " " + PoseNdfIsaName(isa) + kPrecisionNames[state.range(3)]);
  const std::vector<double> q = RandomNdfInputs(net.architecture(), n, 7, 0.0);
  std::vector<double> f(n), g(static_cast<size_t>(n) * net.input_size());
  for (auto _ : state) {
    if (n == 1) {
      f[0] = net.Evaluate(q.data(), g.data(), options);
    } else {
      net.EvaluateBatch(n, q.data(), f.data(), g.data(), options);
    }
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["us_per_pose"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void Args(benchmark::internal::Benchmark* b) {
  for (int arch : {0, 1, 2})
    for (int isa : {0, 1, 2})
      for (int n : {1, 16, 64, 256, 512}) b->Args({arch, isa, n, 0});
  b->Args({0, 2, 1, 1});
  b->Args({0, 2, 512, 1});
  for (int arch : {0, 1})
    for (int precision : {2, 3}) {
      b->Args({arch, 1, 1, precision});
      b->Args({arch, 2, 1, precision});
    }
  for (int precision : {0, 2, 3}) b->Args({3, 2, 1, precision});
}
BENCHMARK(BM_ValueAndGradient)->Apply(Args)->Unit(benchmark::kMicrosecond)->MinTime(0.3);

// The Pose-NDF term as Ceres calls it (residual + 1 x 69 Jacobian), released architecture.
void BM_CostFunction(benchmark::State& state) {
  auto net = std::make_shared<const PoseNdf>(PoseNdf::Random(Architecture(0), 1));
  PoseNdfCostFunction cost(net, 100.0);
  double pose[kBodyPoseSize];
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 0.3);
  for (double& v : pose) v = normal(rng);
  const double* params[] = {pose};
  double r, J[kBodyPoseSize];
  double* jac[] = {J};
  for (auto _ : state) {
    cost.Evaluate(params, &r, jac);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_CostFunction)->Unit(benchmark::kMicrosecond);

// Wraps a cost function and adds the time spent in it to a counter.
class TimedCostFunction : public ceres::CostFunction {
 public:
  TimedCostFunction(ceres::CostFunction* inner, std::atomic<int64_t>* ns, std::atomic<int64_t>* calls)
      : inner_(inner), ns_(ns), calls_(calls) {
    set_num_residuals(inner->num_residuals());
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
  }
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = inner_->Evaluate(p, r, j);
    *ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
    ++*calls_;
    return ok;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::atomic<int64_t>* ns_;
  std::atomic<int64_t>* calls_;
};

class TimedPoseNdfPrior : public PosePrior {
 public:
  explicit TimedPoseNdfPrior(std::shared_ptr<const PoseNdf> net) : net_(std::move(net)) {}
  // As PoseNdfPrior with its default options (weight_scale 16), without the hand term.
  std::string name() const override { return "posendf-timed"; }
  void AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                         std::vector<ceres::ResidualBlockId>* ids) const override {
    ids->push_back(problem->AddResidualBlock(
        new TimedCostFunction(new PoseNdfCostFunction(net_, PoseNdfPriorOptions::DistanceForm().weight_scale * weight), &ns, &calls),
        nullptr, body_pose));
  }
  mutable std::atomic<int64_t> ns{0}, calls{0};

 private:
  std::shared_ptr<const PoseNdf> net_;
};

// A full fit (synthetic person, default stages, flip test off) with the L2 prior (args 0, 0) or
// a Pose-NDF prior (args 1, architecture); reports the prior's share of the fit time.
void BM_Fit(benchmark::State& state) {
  static const BodyModel model = LoadBodyModel(BODYFIT_ASSETS_DIR "/body_model/bodyfit_neutral.bfm");
  BodyParams truth;
  PresetPose("walking", &truth);
  const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(0, 0.3, 0)) *
                                                      AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
  truth.global_orient = {w.x(), w.y(), w.z()};
  truth.transl = {0.1, -0.1, 4.0};
  FitInput input;
  input.camera = PinholeCamera::FromImageSize(1000, 1000);
  input.camera.fx = input.camera.fy = 1200;
  std::mt19937_64 rng(5);
  input.keypoints = SyntheticKeypoints(model, MakeBody25ModelPoints(model), truth, input.camera, {}, &rng);
  FitOptions options;
  options.flip = FlipMode::kNever;
  std::shared_ptr<TimedPoseNdfPrior> prior;
  if (state.range(0) == 1) {
    prior = std::make_shared<TimedPoseNdfPrior>(
        std::make_shared<const PoseNdf>(PoseNdf::Random(Architecture(static_cast<int>(state.range(1))), 1)));
    options.pose_prior = prior;
  }
  double fit_seconds = 0;
  int fits = 0;
  for (auto _ : state) {
    const FitResult r = FitBody(model, input, options);
    benchmark::DoNotOptimize(r.final_energy);
    fit_seconds += r.seconds;
    ++fits;
  }
  state.SetLabel(state.range(0) ? std::string("posendf ") + kArchNames[state.range(1)] + " (random weights)" : "l2");
  if (prior) {
    state.counters["prior_ms_per_fit"] = 1e-6 * static_cast<double>(prior->ns) / fits;
    state.counters["prior_evals_per_fit"] = static_cast<double>(prior->calls) / fits;
    state.counters["prior_share"] = 1e-9 * static_cast<double>(prior->ns) / fit_seconds;
  }
}
BENCHMARK(BM_Fit)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Args({1, 2})->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace bodyfit

BENCHMARK_MAIN();

// SPDX-License-Identifier: MIT
#include "bodyfit/fit/fitter.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "bodyfit/fit/body_evaluator.h"
#include "bodyfit/fit/camera_init.h"
#include "bodyfit/fit/cost_functions/anchor.h"
#include "bodyfit/fit/cost_functions/bending_prior.h"
#include "bodyfit/fit/cost_functions/pose_l2_prior.h"
#include "bodyfit/fit/cost_functions/reprojection_error.h"
#include "bodyfit/fit/cost_functions/shape_prior.h"
#include "bodyfit/fit/depth_hypotheses.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/joint_visibility.h"
#include "bodyfit/fit/losses.h"
#include "bodyfit/model/lbs.h"

namespace bodyfit {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool IsTorsoPoint(int i) {
  return i == body25::kRShoulder || i == body25::kLShoulder || i == body25::kRHip || i == body25::kLHip ||
         i == body25::kNeck || i == body25::kMidHip;
}

// The --init anchor's weight per body joint: init_weight where the keypoints see the joint's
// rotation (visibility 1), rising linearly to init_unseen_weight where they do not (0).
std::array<double, kNumBodyJoints> InitAnchorWeights(const Eigen::Matrix<double, 25, 3>& keypoints,
                                                     const FitOptions& options) {
  const std::array<double, kNumBodyJoints> seen = BodyJointVisibility(keypoints, options.min_confidence);
  std::array<double, kNumBodyJoints> w{};
  for (int j = 0; j < kNumBodyJoints; ++j)
    w[j] = options.init_weight + (options.init_unseen_weight - options.init_weight) * (1.0 - seen[j]);
  return w;
}

// Residual-block groups, for the per-term energy report.
struct TermBlocks {
  std::map<std::string, std::vector<ceres::ResidualBlockId>> groups;
};

// One annealed stage over the parameter arrays in `p`.
class StageRunner {
 public:
  StageRunner(const BodyModel& model, const Body25ModelPoints& points, const FitInput& input,
              const FitOptions& options, const PosePrior& prior, double pixel_scale, double depth0)
      : model_(model),
        points_(points),
        input_(input),
        options_(options),
        prior_(prior),
        pixel_scale_(pixel_scale),
        depth0_(depth0),
        init_anchor_weights_(InitAnchorWeights(input.keypoints, options)) {}

  // LM iterations of every stage run so far.
  int iterations() const { return iterations_; }

  // The stage's problem over the parameter arrays of *p (which must outlive it).
  struct StageProblem {
    StageProblem(const BodyModel& model, const Body25ModelPoints& points, bool analytic)
        : evaluator(model, points, analytic) {
      ceres::Problem::Options problem_options;
      problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      problem = std::make_unique<ceres::Problem>(problem_options);
    }
    Body25Evaluator evaluator;
    std::unique_ptr<ceres::Problem> problem;
    TermBlocks terms;
    std::unique_ptr<GemanMcClureLoss> gm;  // the stage's robust kernel, shared by its data terms
    std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  };

  std::unique_ptr<StageProblem> Build(const FitStage& stage, BodyParams* p) {
    auto sp = std::make_unique<StageProblem>(model_, points_, options_.analytic_jacobian);
    ceres::Problem& problem = *sp->problem;
    TermBlocks& terms = sp->terms;
    std::vector<std::unique_ptr<ceres::LossFunction>>& losses = sp->losses;
    p->betas.resize(kNumBetas, 0.0);
    double* go = p->global_orient.data();
    double* pose = p->body_pose.data();
    double* betas = p->betas.data();
    double* transl = p->transl.data();
    problem.AddParameterBlock(go, kGlobalOrientSize);
    problem.AddParameterBlock(pose, kBodyPoseSize);
    problem.AddParameterBlock(betas, kNumBetas);
    problem.AddParameterBlock(transl, kTranslSize);
    // The kernel scale: init_sigma when refining an estimate, else the stage's own or the fit's.
    sp->gm = std::make_unique<GemanMcClureLoss>(input_.init != nullptr ? options_.init_sigma
                                                : stage.sigma > 0         ? stage.sigma
                                                                          : options_.sigma);
    for (int i = 0; i < kBody25NumPoints; ++i) {
      const double conf = input_.keypoints(i, 2);
      const double w = stage.data_weight * conf * points_[i].weight;
      if (conf < options_.min_confidence || w <= 0.0) continue;
      if (stage.torso_only && !IsTorsoPoint(i)) continue;
      losses.push_back(std::make_unique<ceres::ScaledLoss>(sp->gm.get(), w, ceres::DO_NOT_TAKE_OWNERSHIP));
      terms.groups["data"].push_back(problem.AddResidualBlock(
          new ReprojectionCostFunction(&sp->evaluator, input_.camera, i, input_.keypoints(i, 0),
                                       input_.keypoints(i, 1), pixel_scale_),
          losses.back().get(), go, pose, betas, transl));
    }
    if (stage.optimize_pose && stage.pose_prior_weight > 0)
      prior_.AddResidualBlocks(&problem, pose, stage.pose_prior_weight, &terms.groups["pose_prior"]);
    if (stage.optimize_pose && stage.bending_weight > 0)
      terms.groups["bending"].push_back(
          problem.AddResidualBlock(BendingPriorCostFunctor::Create(stage.bending_weight), nullptr, pose));
    // An ankle whose foot points are all unseen (17-point inputs) only has the pose prior to hold
    // it, and drifts to tiptoe: keep it near the neutral pose.
    if (stage.optimize_pose && options_.unseen_ankle_weight > 0)
      for (const auto& [ankle, toe, small_toe, heel] :
           {std::array<int, 4>{kLeftAnkle, body25::kLBigToe, body25::kLSmallToe, body25::kLHeel},
            std::array<int, 4>{kRightAnkle, body25::kRBigToe, body25::kRSmallToe, body25::kRHeel}}) {
        bool seen = false;
        for (int k : {toe, small_toe, heel}) seen = seen || input_.keypoints(k, 2) >= options_.min_confidence;
        if (!seen)
          terms.groups["unseen_ankle"].push_back(problem.AddResidualBlock(
              JointL2PriorCostFunctor::Create(options_.unseen_ankle_weight, ankle), nullptr, pose));
      }
    if (stage.optimize_shape && stage.shape_weight > 0)
      terms.groups["shape"].push_back(
          problem.AddResidualBlock(ShapePriorCostFunctor::Create(stage.shape_weight), nullptr, betas));
    if (stage.depth_anchor_weight > 0)
      terms.groups["depth_anchor"].push_back(problem.AddResidualBlock(
          DepthAnchorCostFunctor::Create(stage.depth_anchor_weight, depth0_), nullptr, transl));
    if (input_.init != nullptr && (options_.init_weight > 0 || options_.init_unseen_weight > 0)) {
      const BodyParams& x0 = *input_.init;
      std::vector<double> b0(kNumBetas, 0.0);
      for (int b = 0; b < kNumBetas && b < static_cast<int>(x0.betas.size()); ++b) b0[b] = x0.betas[b];
      if (stage.optimize_pose)
        terms.groups["init_anchor"].push_back(problem.AddResidualBlock(
            JointRotationAnchorCostFunctor::Create(init_anchor_weights_, x0.body_pose.data()),
            nullptr, pose));
      const double shape_weight = options_.init_shape_weight >= 0 ? options_.init_shape_weight : options_.init_weight;
      if (stage.optimize_shape && shape_weight > 0)
        terms.groups["init_anchor"].push_back(problem.AddResidualBlock(
            BlockAnchorCostFunctor<kNumBetas>::Create(shape_weight, b0.data()), nullptr, betas));
    }
    if (options_.extra_terms)
      options_.extra_terms->AddResidualBlocks(&problem, stage, go, pose, betas, transl,
                                              &terms.groups[options_.extra_terms->name()]);
    if (!stage.optimize_orient) problem.SetParameterBlockConstant(go);
    if (!stage.optimize_pose) problem.SetParameterBlockConstant(pose);
    if (!stage.optimize_shape) problem.SetParameterBlockConstant(betas);
    if (!stage.optimize_transl) problem.SetParameterBlockConstant(transl);
    return sp;
  }

  // The energy of `stage` at each candidate (no optimisation); +inf where it cannot be evaluated.
  std::vector<double> Energies(const FitStage& stage, const std::vector<BodyParams>& candidates) {
    BodyParams scratch = candidates.empty() ? BodyParams() : candidates[0];
    const std::unique_ptr<StageProblem> sp = Build(stage, &scratch);
    std::vector<double> energies;
    for (const BodyParams& c : candidates) {
      scratch.global_orient = c.global_orient;
      scratch.body_pose = c.body_pose;
      std::copy(c.betas.begin(), c.betas.begin() + std::min<size_t>(c.betas.size(), kNumBetas), scratch.betas.begin());
      scratch.transl = c.transl;
      double cost = 0.0;
      const bool ok = sp->problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
      energies.push_back(ok && std::isfinite(cost) ? 2.0 * cost : std::numeric_limits<double>::infinity());
    }
    return energies;
  }

  // Runs `stage` from `p` (in place). Returns the report; fills `energies` with per-term energies.
  StageReport Run(const FitStage& stage, BodyParams* p, double seconds_left, std::map<std::string, double>* energies) {
    StageReport report;
    report.name = stage.name;
    const Clock::time_point t0 = Clock::now();
    const std::unique_ptr<StageProblem> sp = Build(stage, p);
    ceres::Problem& problem = *sp->problem;
    const TermBlocks& terms = sp->terms;
    if (terms.groups.count("data") == 0) {
      report.termination = "no data points";
      return report;
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = options_.dense_qr ? ceres::DENSE_QR : ceres::DENSE_NORMAL_CHOLESKY;
    solver_options.max_num_iterations = stage.max_iterations;
    solver_options.max_solver_time_in_seconds = std::max(1e-3, seconds_left);
    solver_options.function_tolerance = options_.function_tolerance;
    solver_options.gradient_tolerance = 1e-10;
    solver_options.parameter_tolerance = 1e-8;
    solver_options.num_threads = 1;  // the evaluator cache is per problem and not thread-safe
    solver_options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    report.initial_energy = 2.0 * summary.initial_cost;
    report.final_energy = 2.0 * summary.final_cost;
    report.iterations = static_cast<int>(summary.iterations.size()) - 1;
    iterations_ += std::max(0, report.iterations);
    report.termination = ceres::TerminationTypeToString(summary.termination_type);
    if (summary.termination_type == ceres::FAILURE || !std::isfinite(report.final_energy) ||
        report.final_energy < 0.0) {
      report.failed = true;
      report.message = summary.message;
    }
    report.seconds = SecondsSince(t0);
    if (energies != nullptr) {
      energies->clear();
      for (const auto& [name, ids] : terms.groups) {
        if (ids.empty()) continue;
        ceres::Problem::EvaluateOptions eval;
        eval.residual_blocks = ids;
        double cost = 0.0;
        problem.Evaluate(eval, &cost, nullptr, nullptr, nullptr);
        (*energies)[name] = 2.0 * cost;
      }
    }
    return report;
  }

 private:
  const BodyModel& model_;
  const Body25ModelPoints& points_;
  const FitInput& input_;
  const FitOptions& options_;
  const PosePrior& prior_;
  double pixel_scale_;
  double depth0_;
  std::array<double, kNumBodyJoints> init_anchor_weights_;  // per body joint, from the keypoints
  int iterations_ = 0;
};

struct Attempt {
  BodyParams params;
  FitAttempt report;
  std::map<std::string, double> energies;
  std::string failure;  // the first failed stage and Ceres' reason
};

// The larger side of the box of the confident keypoints (px).
double KeypointExtentPx(const Eigen::Matrix<double, 25, 3>& kp, double min_confidence) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (int i = 0; i < 25; ++i)
    if (kp(i, 2) >= min_confidence && kp(i, 2) > 0) {
      lo = lo.cwiseMin(kp.row(i).head<2>().transpose());
      hi = hi.cwiseMax(kp.row(i).head<2>().transpose());
    }
  return hi.x() >= lo.x() ? (hi - lo).maxCoeff() : 0.0;
}

// The energy that picks the winner among attempts: the final energy with the pose-prior term
// scaled by `prior_scale` (SelectionPriorScale; 1 = the final energy), plus the ranking prior's
// energy (FitOptions::selection_prior) when there is one.
double SelectionEnergy(const Attempt& a, const FitOptions& options, double prior_scale) {
  const auto it = a.energies.find("pose_prior");
  const double prior = it == a.energies.end() ? 0.0 : it->second;
  double e = a.report.final_energy + (prior_scale - 1.0) * prior;
  if (options.selection_prior && options.selection_prior_weight > 0) {
    std::array<double, kBodyPoseSize> pose = a.params.body_pose;
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    std::vector<ceres::ResidualBlockId> ids;
    options.selection_prior->AddResidualBlocks(&problem, pose.data(), options.selection_prior_weight, &ids);
    double cost = 0.0;
    if (!ids.empty() && problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr))
      e += 2.0 * cost;
  }
  return e;
}

// Attempt a beats b: a working optimisation beats a failed one, then the lower selection energy.
bool Better(const Attempt& a, const Attempt& b, const FitOptions& options, double prior_scale) {
  if (a.report.failed != b.report.failed) return !a.report.failed;
  return SelectionEnergy(a, options, prior_scale) < SelectionEnergy(b, options, prior_scale);
}

// Runs stages [from, to) on `a` (in place), appending their reports; the last stage of the list
// also fills the per-term energies.
void RunStages(StageRunner* runner, const std::vector<FitStage>& stages, size_t from, size_t to, Attempt* a,
               Clock::time_point t0, double max_seconds) {
  for (size_t s = from; s < to; ++s) {
    const bool last = s + 1 == stages.size();
    a->report.stages.push_back(
        runner->Run(stages[s], &a->params, max_seconds - SecondsSince(t0), last ? &a->energies : nullptr));
  }
}

void Finish(Attempt* a) {
  a->report.final_energy = a->report.stages.back().final_energy;
  for (const StageReport& r : a->report.stages)
    if (r.failed) {
      a->report.failed = true;
      if (a->failure.empty()) a->failure = r.name + ": " + r.message;
    }
}

Attempt RunAttempt(StageRunner* runner, const std::vector<FitStage>& stages, const BodyParams& start,
                   const std::string& orientation, Clock::time_point t0, double max_seconds) {
  Attempt a;
  a.params = start;
  a.report.orientation = orientation;
  RunStages(runner, stages, 0, stages.size(), &a, t0, max_seconds);
  Finish(&a);
  return a;
}

// Largest distance (m) between corresponding joints of two bodies.
double JointDistance(const BodyModel& model, const BodyParams& a, const RowMatrixX3d& b_joints) {
  return (PoseBody(model, a, false).joints - b_joints).rowwise().norm().maxCoeff();
}

// Whether `params` lies in one of `basins` (every joint within same_basin_m of that body's);
// otherwise records its joints there. same_basin_m 0: never (records nothing).
bool InSeenBasin(const BodyModel& model, const BodyParams& params, double same_basin_m,
                 std::vector<RowMatrixX3d>* basins) {
  if (same_basin_m <= 0) return false;
  const RowMatrixX3d joints = PoseBody(model, params, false).joints;
  for (const RowMatrixX3d& b : *basins)
    if ((b - joints).rowwise().norm().maxCoeff() < same_basin_m) return true;
  basins->push_back(joints);
  return false;
}

// One start with limb-depth hypotheses (FitOptions::hypotheses): the stages up to the branch point
// once; then every single-part hypothesis (DepthHypothesis: one limb's mirrors, the lean) that
// moves some joint by more than 3 cm runs a few iterations of the next stage; the parts whose
// mirror lowered the energy are combined into one more candidate; the `refine` lowest run the
// remaining stages. Returns the refined attempts; appends the screened hypotheses to *reports.
std::vector<Attempt> RunWithHypotheses(const BodyModel& model, StageRunner* runner, const std::vector<FitStage>& stages,
                                       const Attempt& prefix, const DepthHypothesisOptions& options,
                                       const JointRays& rays, Clock::time_point t0, double max_seconds,
                                       std::vector<RowMatrixX3d>* refined_basins,
                                       std::vector<HypothesisReport>* reports) {
  const size_t branch = static_cast<size_t>(options.after_stages);
  const std::string& orientation = prefix.report.orientation;
  const std::string& start_name = prefix.report.start;
  const FitStage& next = stages[branch];
  FitStage short_stage = next;
  short_stage.max_iterations = std::min(options.screen_iterations, next.max_iterations);

  struct Candidate {
    DepthHypothesis hypothesis;
    Attempt attempt;
    double score = 0.0;
    double screen_energy = std::numeric_limits<double>::infinity();
    double final_energy = std::nan("");
  };
  std::vector<Candidate> screened;
  // Each candidate's score (the next stage's energy where it starts), then a few iterations.
  auto screen = [&](const DepthHypothesis& h, const BodyParams& params, double score) {
    Candidate c;
    c.hypothesis = h;
    c.attempt = prefix;
    c.attempt.params = params;
    if (!h.identity()) c.attempt.report.start = start_name + " / " + h.Name();
    c.score = score;
    const StageReport r = runner->Run(short_stage, &c.attempt.params, max_seconds - SecondsSince(t0), nullptr);
    c.attempt.report.stages.push_back(r);
    if (!r.failed) c.screen_energy = r.final_energy;
    screened.push_back(std::move(c));
  };
  const JointRays* observed = options.snap_to_keypoints ? &rays : nullptr;
  const std::vector<DepthHypothesis> singles = SingleDepthHypotheses(options.torso_lean);
  const RowMatrixX3d prefix_joints = PoseBody(model, prefix.params, false).joints;
  std::vector<DepthHypothesis> hypotheses = {singles[0]};
  std::vector<BodyParams> candidates = {prefix.params};
  for (size_t i = 1; i < singles.size() && static_cast<int>(candidates.size()) < options.screen; ++i) {
    BodyParams p = ApplyDepthHypothesis(model, prefix.params, singles[i], nullptr, observed);
    if (JointDistance(model, p, prefix_joints) < 0.03) continue;  // the bone lies across the ray
    hypotheses.push_back(singles[i]);
    candidates.push_back(std::move(p));
  }
  const std::vector<double> scores = runner->Energies(next, candidates);
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (i > 0 && SecondsSince(t0) >= max_seconds) break;
    screen(hypotheses[i], candidates[i], scores[i]);
  }
  // The combination of every part whose best mirror beat the fitted configuration.
  DepthHypothesis combined;
  double gain[5] = {0, 0, 0, 0, 0};
  for (size_t k = 1; k < screened.size(); ++k) {
    const DepthHypothesis& h = screened[k].hypothesis;
    const double g = screened[0].screen_energy - screened[k].screen_energy;
    const int part = h.lean_flipped ? 4 : static_cast<int>(std::find_if(h.limb_flips.begin(), h.limb_flips.end(),
                                                                         [](unsigned f) { return f != 0; }) -
                                                            h.limb_flips.begin());
    if (!(g > gain[part])) continue;
    gain[part] = g;
    if (part == 4)
      combined.lean_flipped = true;
    else
      combined.limb_flips[part] = h.limb_flips[part];
  }
  int parts = 0;
  for (double g : gain) parts += g > 0;
  if (parts >= 2 && SecondsSince(t0) < max_seconds) {
    const BodyParams p = ApplyDepthHypothesis(model, prefix.params, combined, nullptr, observed);
    screen(combined, p, runner->Energies(next, {p})[0]);
  }

  std::vector<size_t> rank(screened.size());
  for (size_t i = 0; i < rank.size(); ++i) rank[i] = i;
  std::stable_sort(rank.begin(), rank.end(),
                   [&](size_t x, size_t y) { return screened[x].screen_energy < screened[y].screen_energy; });
  FitStage rest_of_next = next;
  rest_of_next.max_iterations = std::max(0, next.max_iterations - short_stage.max_iterations);
  std::vector<FitStage> tail = {rest_of_next};
  tail.insert(tail.end(), stages.begin() + branch + 1, stages.end());
  std::vector<Attempt> refined;
  for (size_t r = 0; r < rank.size() && static_cast<int>(r) < options.refine; ++r) {
    if (r > 0 && SecondsSince(t0) >= max_seconds) break;
    Candidate& c = screened[rank[r]];
    // A candidate refined before started here: same basin.
    if (InSeenBasin(model, c.attempt.params, options.same_basin_m, refined_basins)) continue;
    Attempt a = c.attempt;
    RunStages(runner, tail, 0, tail.size(), &a, t0, max_seconds);
    // RunStages fills the energies only when it runs the list's last stage: that is tail's.
    Finish(&a);
    c.final_energy = a.report.final_energy;
    refined.push_back(std::move(a));
  }
  for (const Candidate& c : screened) {
    HypothesisReport h;
    h.orientation = orientation;
    h.start = start_name;
    h.name = c.hypothesis.Name();
    h.score = c.score;
    h.screen_energy = c.screen_energy;
    h.final_energy = c.final_energy;
    reports->push_back(h);
  }
  return refined;
}

double MeanError(const BodyModel& model, const Body25ModelPoints& points, const FitInput& input,
                 const FitOptions& options, const BodyParams& params, FitResult* result) {
  const PosedBody body = PoseBody(model, params, false);
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < kBody25NumPoints; ++i) {
    const ModelPoint& mp = points[i];
    Eigen::Vector3d P = mp.kind == ModelPoint::Kind::kSurface ? Eigen::Vector3d(body.keypoints.row(mp.index))
                                                               : Eigen::Vector3d(body.joints.row(std::max(0, mp.index)));
    double px[2] = {0, 0};
    const bool in_front = Project(input.camera, P.data(), px);
    const bool used = in_front && mp.weight > 0 && input.keypoints(i, 2) >= options.min_confidence;
    if (result != nullptr) {
      result->projected(i, 0) = px[0];
      result->projected(i, 1) = px[1];
      result->used[i] = used;
    }
    if (!used) continue;
    sum += std::hypot(px[0] - input.keypoints(i, 0), px[1] - input.keypoints(i, 1));
    ++n;
  }
  if (result != nullptr) result->joints_in_cam = body.joints;
  return n ? sum / n : 0.0;
}

FitResult FitCleanInput(const BodyModel& model, const FitInput& input, const FitOptions& options,
                        Clock::time_point t0, FitResult result);

// The camera rays of the limb joints whose keypoints are confident (zero where not seen).
JointRays KeypointRays(const FitInput& input, double min_confidence) {
  JointRays rays;
  for (Eigen::Vector3d& r : rays) r.setZero();
  const std::pair<int, int> joint_point[] = {
      {kLeftShoulder, body25::kLShoulder}, {kRightShoulder, body25::kRShoulder}, {kLeftElbow, body25::kLElbow},
      {kRightElbow, body25::kRElbow},       {kLeftWrist, body25::kLWrist},       {kRightWrist, body25::kRWrist},
      {kLeftKnee, body25::kLKnee},          {kRightKnee, body25::kRKnee},        {kLeftAnkle, body25::kLAnkle},
      {kRightAnkle, body25::kRAnkle}};
  const PinholeCamera& c = input.camera;
  for (const auto& [joint, point] : joint_point)
    if (input.keypoints(point, 2) >= min_confidence)
      rays[joint] = Eigen::Vector3d((input.keypoints(point, 0) - c.cx) / c.fx, (input.keypoints(point, 1) - c.cy) / c.fy, 1.0);
  return rays;
}

}  // namespace

FitResult FitBody(const BodyModel& model, const FitInput& input, const FitOptions& options) {
  options.Validate();
  const Clock::time_point t0 = Clock::now();
  FitResult result;
  for (int i = 0; i < kBody25NumPoints; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(input.keypoints(i, c))) {
        result.message = "keypoints contain NaN or infinite values";
        return result;
      }

  // Points far outside the image (more than one image size beyond its borders) are detector
  // garbage: ignore them, with a warning.
  FitInput cleaned = input;
  if (input.camera.width > 0 && input.camera.height > 0) {
    const double W = input.camera.width, H = input.camera.height;
    int dropped = 0;
    for (int i = 0; i < kBody25NumPoints; ++i) {
      const double x = input.keypoints(i, 0), y = input.keypoints(i, 1);
      if (input.keypoints(i, 2) > 0 && (x < -W || x > 2 * W || y < -H || y > 2 * H)) {
        cleaned.keypoints(i, 2) = 0.0;
        ++dropped;
      }
    }
    if (dropped > 0)
      result.warnings.push_back(std::to_string(dropped) + " keypoint(s) far outside the image were ignored");
  }
  return FitCleanInput(model, cleaned, options, t0, std::move(result));
}

namespace {

// The search over starts, hypotheses and orientations (or, with input.init, the refinement of that
// estimate); `lifted`, when given, is one more start with its own orientation (the lifter's).
FitResult Search(const BodyModel& model, const FitInput& input, const FitOptions& options, Clock::time_point t0,
                 FitResult result, const BodyParams* lifted) {
  const L2PosePrior l2_prior;
  const PosePrior& prior = options.pose_prior ? *options.pose_prior : static_cast<const PosePrior&>(l2_prior);
  const Body25ModelPoints points = MakeBody25ModelPoints(model);
  BodyParams start;
  start.betas.assign(kNumBetas, 0.0);
  if (input.init != nullptr) {
    start = *input.init;
    start.betas.resize(kNumBetas, 0.0);
  }
  const CameraInit cam = InitializeCamera(model, points, input.keypoints, input.camera, start, options.min_confidence);
  if (cam.torso_points < options.min_torso_points || !cam.ok) {
    result.message = cam.ok ? "too few confident torso points (" + std::to_string(cam.torso_points) + " of 4)"
                            : cam.message;
    return result;
  }
  const int W = input.camera.width > 0 ? input.camera.width : static_cast<int>(2 * input.camera.cx + 1);
  const int H = input.camera.height > 0 ? input.camera.height : static_cast<int>(2 * input.camera.cy + 1);
  const double pixel_scale = std::max(1.0, std::max(W, H) / 1000.0);
  const double depth0 = input.init && input.init_has_translation ? start.transl[2] : cam.params.transl[2];
  result.initial_depth = depth0;

  StageRunner runner(model, points, input, options, prior, pixel_scale, depth0);
  std::vector<FitStage> used_stages = input.init ? options.RefineStages() : options.stages;
  if (input.init && !input.init_has_translation) {
    // Keep the estimate's orientation, take the depth and position from the torso, and let a
    // camera stage settle them before refining.
    start.transl = cam.params.transl;
    used_stages.insert(used_stages.begin(), options.stages.front());
  }

  BodyParams first = input.init ? start : cam.params;
  std::string first_name = "front";
  if (!input.init && cam.seen_from_back) {
    first = TurnAround(model, cam.params);
    first_name = "back";
  }
  // The start poses: the given one (rest, or the --init estimate), then the prior's typical poses
  // (same camera and orientation); the lowest final energy wins. The front/back test, when it
  // runs, turns every start around (the best turned start is not always the turned best start: a
  // body seen from behind may fit best from rest).
  struct Start {
    std::string name;
    std::vector<double> pose;
    bool own_orientation = false;  // the lifter's: its global orientation replaces the torso's
    std::array<double, 3> orientation{};
  };
  std::vector<Start> starts = {
      {input.init ? "init" : "rest", std::vector<double>(first.body_pose.begin(), first.body_pose.end())}};
  if (!input.init && options.prior_starts > 0) {
    const std::vector<std::vector<double>> poses = prior.StartPoses();
    for (int k = 0; k < options.prior_starts && k < static_cast<int>(poses.size()); ++k)
      if (poses[k].size() == kBodyPoseSize) starts.push_back(Start{"prior pose " + std::to_string(k), poses[k]});
  }
  if (lifted) {
    Start s{"lifter", std::vector<double>(lifted->body_pose.begin(), lifted->body_pose.end())};
    s.own_orientation = true;
    s.orientation = lifted->global_orient;
    starts.push_back(std::move(s));
  }
  std::vector<Attempt> attempts;
  const JointRays rays = KeypointRays(input, options.min_confidence);
  // Limb-depth hypotheses branch off after the early stages (with --init only when the branch
  // point falls inside its shorter stage list).
  const bool with_hypotheses = options.hypotheses.enabled &&
                               static_cast<size_t>(options.hypotheses.after_stages) < used_stages.size();
  // With hypotheses every start runs the stages up to the branch point; the `branch_starts`
  // lowest (selection energy there) branch into hypotheses, the others stop.
  auto run_starts = [&](const BodyParams& base, const std::string& orientation) {
    std::vector<Attempt> prefixes;
    for (size_t i = 0; i < starts.size(); ++i) {
      if (i > 0 && SecondsSince(t0) >= options.max_seconds) break;  // the given start always runs
      BodyParams s = base;
      std::copy(starts[i].pose.begin(), starts[i].pose.end(), s.body_pose.begin());
      if (starts[i].own_orientation) {
        s.global_orient = starts[i].orientation;
        if (orientation != first_name) s = TurnAround(model, s);
      }
      if (!with_hypotheses) {
        attempts.push_back(RunAttempt(&runner, used_stages, s, orientation, t0, options.max_seconds));
        attempts.back().report.start = starts[i].name;
        continue;
      }
      Attempt prefix;
      prefix.params = s;
      prefix.report.orientation = orientation;
      prefix.report.start = starts[i].name;
      RunStages(&runner, used_stages, 0, options.hypotheses.after_stages, &prefix, t0, options.max_seconds);
      Finish(&prefix);
      prefixes.push_back(std::move(prefix));
    }
    std::stable_sort(prefixes.begin(), prefixes.end(), [&](const Attempt& a, const Attempt& b) {
      if (a.report.failed != b.report.failed) return !a.report.failed;
      return a.report.final_energy < b.report.final_energy;
    });
    // Starts that reached one configuration at the branch point branch once (the lowest).
    std::vector<RowMatrixX3d> branched, refined_basins;
    for (size_t k = 0; k < prefixes.size() && static_cast<int>(k) < options.hypotheses.branch_starts; ++k) {
      if (k > 0 && SecondsSince(t0) >= options.max_seconds) break;
      if (k > 0 && options.hypotheses.branch_energy_ratio > 0 &&
          !(prefixes[k].report.final_energy <= options.hypotheses.branch_energy_ratio * prefixes[0].report.final_energy))
        break;  // sorted: every later start is as far above the lowest
      if (InSeenBasin(model, prefixes[k].params, options.hypotheses.same_basin_m, &branched)) continue;
      for (Attempt& a : RunWithHypotheses(model, &runner, used_stages, prefixes[k], options.hypotheses, rays, t0,
                                          options.max_seconds, &refined_basins, &result.hypotheses))
        attempts.push_back(std::move(a));
    }
  };
  run_starts(first, first_name);
  // The pose prior's share in picking the winner grows with the noise the points show: the
  // median of the attempts' mean 2D errors (scaled px), over FitOptions::selection_noise_px,
  // squared, between 1 and selection_prior_scale (a fixed selection_prior_scale when the noise
  // reference is 0).
  auto selection_scale = [&]() {
    if (options.selection_noise_px <= 0) return options.selection_prior_scale;
    std::vector<double> errors;
    for (const Attempt& a : attempts)
      if (!a.report.failed) errors.push_back(MeanError(model, points, input, options, a.params, nullptr));
    if (errors.empty()) return 1.0;
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    const double noise = errors[errors.size() / 2];
    const double r = noise / pixel_scale / options.selection_noise_px;
    return std::clamp(r * r, 1.0, std::max(1.0, options.selection_prior_scale));
  };
  // The winner of attempts [from, to): each selection energy computed once.
  auto best_of = [&](size_t from, size_t to, double scale) {
    size_t b = from;
    double b_energy = SelectionEnergy(attempts[b], options, scale);
    for (size_t a = from + 1; a < to; ++a) {
      const double energy = SelectionEnergy(attempts[a], options, scale);
      const bool better = attempts[a].report.failed != attempts[b].report.failed ? !attempts[a].report.failed
                                                                                 : energy < b_energy;
      if (better) {
        b = a;
        b_energy = energy;
      }
    }
    return b;
  };
  const size_t best_first = best_of(0, attempts.size(), selection_scale());
  const double err = MeanError(model, points, input, options, attempts[best_first].params, nullptr);
  bool try_flip = options.flip == FlipMode::kAlways;
  std::string why;
  if (options.flip == FlipMode::kAuto && !input.init) {
    if (cam.shoulder_ratio > 0 && cam.shoulder_ratio < options.flip_shoulder_ratio) {
      try_flip = true;
      why = "torso edge-on";
    } else if (err > options.flip_error_fraction * cam.person_height_px) {
      try_flip = true;
      why = "poor fit";
    }
  }
  size_t best = best_first;
  if (try_flip) {
    const size_t turned_from = attempts.size();
    run_starts(TurnAround(model, first), first_name == "front" ? "back" : "front");
    const double scale = selection_scale();
    const size_t best_turned = best_of(turned_from, attempts.size(), scale);
    const bool turned_won = Better(attempts[best_turned], attempts[best_first], options, scale);
    best = turned_won ? best_turned : best_first;
    const size_t loser = turned_won ? best_first : best_turned;
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer), "%s won (%s): energy %.4g vs %.4g", attempts[best].report.orientation.c_str(),
                  why.empty() ? "forced" : why.c_str(), attempts[best].report.final_energy,
                  attempts[loser].report.final_energy);
    result.flip_decision = buffer;
  } else {
    result.flip_decision = first_name + " (flip test not needed)";
  }
  for (const Attempt& a : attempts) {
    result.attempts.push_back(a.report);
    result.attempts.back().params = a.params;
  }
  if (attempts[best].report.failed) {
    result.message = "the optimiser failed (" + attempts[best].failure + ")";
    result.seconds = SecondsSince(t0);
    result.iterations = runner.iterations();
    return result;
  }
  result.params = attempts[best].params;
  result.stages = attempts[best].report.stages;
  result.energies = attempts[best].energies;
  result.final_energy = attempts[best].report.final_energy;
  result.mean_error_px = MeanError(model, points, input, options, result.params, &result);
  result.seconds = SecondsSince(t0);
  result.iterations = runner.iterations();
  if (result.seconds >= options.max_seconds) result.warnings.push_back("fit stopped at the time limit");
  result.ok = true;
  return result;
}

// `o` with every prior term of a refinement scaled by `scale`: the stages' pose prior, bending and
// shape prior, the seen joints' and the shape's anchor (not the unseen joints' anchor).
FitOptions WithPriorsScaled(FitOptions o, double scale) {
  o.init_weight *= scale;
  o.init_shape_weight *= scale;
  for (FitStage& s : o.stages) {
    s.pose_prior_weight *= scale;
    s.bending_weight *= scale;
    s.shape_weight *= scale;
  }
  return o;
}

// The keypoint lifter's estimate (FitOptions::lifter), refined (kInit) or one more start of the
// search (kStart); the search alone without a lifter, with --init or when the keypoints make no
// lifter input.
FitResult FitCleanInput(const BodyModel& model, const FitInput& input, const FitOptions& options,
                        Clock::time_point t0, FitResult result) {
  BodyParams estimate;
  if (input.init || !options.lifter ||
      !options.lifter->Predict(input.keypoints, input.camera, options.min_confidence, &estimate))
    return Search(model, input, options, t0, std::move(result), nullptr);
  if (options.lifter_use == LifterUse::kStart) return Search(model, input, options, t0, std::move(result), &estimate);
  FitInput refine = input;
  refine.init = &estimate;
  refine.init_has_translation = false;
  FitOptions o = options;
  o.init_weight = options.lifter_init_weight;
  o.init_unseen_weight = options.lifter_unseen_weight;
  o.init_sigma = options.lifter_sigma;
  o.init_shape_weight = options.lifter_shape_weight;
  FitResult refined = Search(model, refine, o, t0, result, nullptr);
  const double extent = KeypointExtentPx(input.keypoints, options.min_confidence);
  if (refined.ok && !(refined.mean_error_px > options.lifter_fallback_fraction * extent)) {
    refined.flip_decision = "lifter estimate refined";
    if (options.lifter_accurate_ratio > 0) {
      // Accurate points: the priors' weights suit a detector's noise, and hold accurate points
      // off. The same refinement with every prior weaker tells them apart: with noisy points both
      // fits leave about the noise, with accurate ones the first leaves the priors' pull, several
      // times the second's error. (A detector's outliers can do that too, and are not fitted
      // closely with the priors weaker: the second fit must also be close.)
      const double scale = options.lifter_accurate_prior_scale;
      FitResult weak = Search(model, refine, WithPriorsScaled(o, scale), t0, result, nullptr);
      const int iterations = refined.iterations + weak.iterations;
      const double held = refined.mean_error_px, free = weak.mean_error_px;
      if (weak.ok && held > options.lifter_accurate_ratio * free && free < options.lifter_accurate_fraction * extent) {
        char why[160];
        std::snprintf(why, sizeof(why),
                      "lifter estimate refined; accurate points (2D error %.2f px, %.2f px with the priors x %g): the latter",
                      held, free, scale);
        weak.flip_decision = why;
        refined = std::move(weak);
      }
      refined.iterations = iterations;
    }
    for (FitAttempt& a : refined.attempts) a.start = "lifter";
    return refined;
  }
  // A poor fit (or none): the search, with the lifter's estimate as one more start; the better fit
  // to the points wins.
  FitResult searched = Search(model, input, options, t0, std::move(result), &estimate);
  char why[160];
  std::snprintf(why, sizeof(why), "lifter estimate refined to %.1f px (over %.2f x %.0f px): searched, ",
                refined.mean_error_px, options.lifter_fallback_fraction, extent);
  const bool keep = refined.ok && !(searched.ok && searched.mean_error_px < refined.mean_error_px);
  FitResult& r = keep ? refined : searched;
  r.flip_decision = why + std::string(keep ? "refined kept" : "search won: " + searched.flip_decision);
  r.iterations = refined.iterations + searched.iterations;
  return std::move(r);
}

}  // namespace
}  // namespace bodyfit

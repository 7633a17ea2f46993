// SPDX-License-Identifier: MIT
// Training Pose-NDF (Tiwari et al., ECCV 2022) on bodyfit's pose sets: training data (noisy poses
// with their distance to the clean-pose manifold), the network's forward + backward pass for the
// weights (same architecture and parameter layout as bodyfit::PoseNdf, so a trained state saves
// with WritePoseNdf), the loss, Adam, checkpoints. Offline tool code; the application never links it.
//
// Poses here: 21 joint quaternions (w, x, y, z) of SMPL joints 1..21, float, "canonical" = each
// quaternion unit and flipped to w >= 0 (what PoseNdf does to its input).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bodyfit/prior/pose_ndf.h"

namespace bodyfit::train {

constexpr int kJoints = 21;
constexpr int kPoseValues = 4 * kJoints;

// Flips each quaternion to w >= 0 and normalises it (in place, one pose).
void CanonicalizePose(float* pose);

// Distance between two poses, paper Eq. 2 (the definition used for training):
//   d(a, b) = sqrt( sum_i w_i / 2 * arccos(|a_i . b_i|)^2 ),
// arccos(|a_i . b_i|) = half the rotation angle between joint i's rotations, evaluated stably as
// 2 atan2(|a - s b|, |a + s b|) / 2 with s = sign(a . b). `weights`: 21 joint weights or null (all 1).
double PoseDistance(const float* a, const float* b, const double* weights = nullptr);
// The official release's distance: mean over joints of 1 - |a_i . b_i|.
double OfficialPoseDistance(const float* a, const float* b);

// Distance of each query to its nearest manifold pose. Candidates: the k manifold poses with the
// largest sum_i a_i . b_i (one float matrix product; equal to sum_i |a_i . b_i| whenever every
// per-joint dot is >= 0, which canonical w >= 0 quaternions of nearby poses satisfy), then the
// exact PoseDistance on those k. Brute force over the whole manifold (no index), in blocks.
// `nearest` (optional) receives the index of the nearest manifold pose.
std::vector<float> NearestManifoldDistances(const std::vector<float>& manifold, const std::vector<float>& queries, int k,
                                            const double* weights = nullptr, std::vector<int>* nearest = nullptr);
// Exact reference: min over all manifold poses of PoseDistance (O(N M), tests).
std::vector<float> BruteForceDistances(const std::vector<float>& manifold, const std::vector<float>& queries,
                                       const double* weights = nullptr);

struct NoiseOptions {
  // Per sample, sigma drawn uniformly from this list; every joint gets an axis-angle perturbation
  // with components ~ N(0, sigma^2) rad (q <- q * exp(n)).
  std::vector<double> sigmas = {0.01, 0.03, 0.06, 0.1, 0.18, 0.3, 0.5, 0.8};
  double uniform_fraction = 0.05;  // this share of the samples: uniformly random rotations per joint
};
// n noisy poses from random members of `clean`; `sigma` (optional) receives each sample's sigma
// (-1 for uniform ones). Canonical output.
std::vector<float> MakeNoisyPoses(const std::vector<float>& clean, int n, const NoiseOptions& options, uint64_t seed,
                                  std::vector<float>* sigma = nullptr);
// One pose perturbed with sigma (rad) per axis-angle component (canonical output).
void PerturbPose(const float* clean, double sigma, std::mt19937_64* rng, float* out);

// Hard examples ("mining"): poses where the network says "plausible" but the data disagrees. A fit
// drives f down from wherever it starts and finds such false zeros (measured: fits with the first
// trained prior ended at f = 0.004 while their true distance to the training poses was 1.27;
// fitted with the GMM: 0.19, the test poses themselves: 0.18). Mining runs the same descent,
// Pose-NDF projection, from fit-like starts (a third uniformly random rotations, a third train
// poses and a third the rest pose, each perturbed with sigma ~ U[min_sigma, max_sigma] rad),
// stopping after a random number of steps in [1, max_steps] so the whole descent path is covered,
// and labels the result with its true distance to `manifold` (NearestManifoldDistances).
struct MiningOptions {
  int samples = 40000;
  int max_steps = 40;
  double min_sigma = 0.3, max_sigma = 1.0;
  int k = 8;  // nearest-neighbour candidates (NearestManifoldDistances)
  uint64_t seed = 1;
};
struct MinedPoses {
  std::vector<float> poses;    // samples x kPoseValues, canonical
  std::vector<float> targets;  // true distance to the manifold
  std::vector<float> f;        // the network's value at the pose
};
MinedPoses MineHardPoses(const PoseNdf& net, const std::vector<float>& manifold, const std::vector<float>& clean,
                         const MiningOptions& options);

struct LossOptions {
  double clean_weight = 1.0;  // weight of mean f on clean poses
};

struct LossValue {
  double total = 0, distance_l1 = 0, clean_mean = 0;
};

// The network's trainable state: architecture, float parameters (PoseNdfTensorLayout order),
// Adam moments, step and epoch counters.
class Trainer {
 public:
  Trainer(PoseNdfArchitecture architecture, uint64_t seed);

  const PoseNdfArchitecture& architecture() const { return architecture_; }
  const std::vector<float>& parameters() const { return params_; }
  std::vector<float>& mutable_parameters() { return params_; }
  int64_t step() const { return step_; }
  int epoch() const { return epoch_; }
  void set_epoch(int e) { epoch_ = e; }

  // f for n canonical poses.
  void Forward(int n, const float* poses, float* f);
  // L = mean |f(noisy) - target| + clean_weight * mean f(clean), and dL/dparams (added to
  // `grad`, which is resized and zeroed first when its size is wrong... callers pass a zeroed one).
  LossValue LossAndGradient(int n, const float* noisy, const float* target, int nc, const float* clean,
                            const LossOptions& options, std::vector<float>* grad);
  LossValue Loss(int n, const float* noisy, const float* target, int nc, const float* clean, const LossOptions& options);
  // Adam (beta1 0.9, beta2 0.999, eps 1e-8).
  void AdamStep(const std::vector<float>& grad, double learning_rate);

  // Checkpoint: architecture JSON, parameters, Adam moments, step, epoch (binary, atomic write).
  void SaveCheckpoint(const std::string& path) const;
  static Trainer LoadCheckpoint(const std::string& path);

  PoseNdf ToNetwork(const std::string& provenance_json) const;

 private:
  // Forward keeping activations, and backward from df (n values) into grad.
  void ForwardBatch(int n, const float* poses);
  void BackwardBatch(int n, const float* df, float* grad);

  PoseNdfArchitecture architecture_;
  std::vector<float> params_, m_, v_;
  int64_t step_ = 0;
  int epoch_ = 0;
  std::vector<PoseNdfTensor> layout_;
  // Activation caches (column = pose).
  struct Cache;
  std::shared_ptr<Cache> cache_;
};

// Area under the ROC curve for "positive has a smaller score than negative" (f clean < f noisy):
// P(pos < neg) + 0.5 P(tie).
double AucLess(std::vector<float> positive, std::vector<float> negative);

}  // namespace bodyfit::train

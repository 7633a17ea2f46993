// SPDX-License-Identifier: MIT
// The Pose-NDF network (Tiwari et al., "Pose-NDF: Modeling Human Pose Manifolds with Neural Distance
// Fields", ECCV 2022): an unsigned distance f(q) >= 0 over body-joint rotations, with its exact
// gradient by a hand-written backward pass, for one pose or a batch.
//
// Input: one quaternion (w, x, y, z) per network joint, in network joint order (architecture().joints
// says which SMPL joint each one is; joints 1..21 for the released model). Inside f every quaternion
// is first flipped to w >= 0 and normalised, as in the release, so f(q) = f(-q) = f(2q) per joint and
// the gradient is with respect to the raw input (it is orthogonal to each joint's quaternion).
//
// Network (paper Sec. 3.2, release branch `version2`):
//   structural encoder, joint i = 0..J-1 in order: x_i = [q_i (4), feature of parents[i] (k) if any],
//     feature_i = act_e(L_{i,m}(... act_e(L_{i,1}(x_i)))), layer sizes encoder_layers (last = k);
//   distance net on the concatenation [feature_0 .. feature_{J-1}] (J*k values):
//     h = act_h(L_1(.)) ... , f = act_o(L_n(.)), layer sizes distance_layers (last = 1).
// L(x) = W x + b with W stored [out, in] row-major, as torch.nn.Linear.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace bodyfit {

enum class ActivationType { kIdentity, kRelu, kLeakyRelu, kSoftplus };

// One element-wise activation, with torch's definitions:
//   softplus:   y = x where beta x > threshold, else log1p(exp(beta x)) / beta  (torch.nn.Softplus)
//   leaky_relu: y = x for x > 0, else negative_slope x                          (torch.nn.LeakyReLU)
//   relu:       y = max(x, 0);   identity: y = x.
struct Activation {
  ActivationType type = ActivationType::kSoftplus;
  double beta = 100.0;           // softplus only; > 0
  double threshold = 20.0;       // softplus only
  double negative_slope = 0.01;  // leaky_relu only

  static Activation Softplus(double beta = 100.0, double threshold = 20.0);
  static Activation LeakyRelu(double negative_slope = 0.01);
  static Activation Relu();
  static Activation Identity();
  // "softplus(beta=100, threshold=20)", "leaky_relu(0.01)", "relu", "identity".
  std::string ToString() const;
  bool operator==(const Activation& o) const;
};

// Names used in the weight file: "softplus", "leaky_relu", "relu", "identity".
std::string ActivationTypeName(ActivationType type);
// Throws Error for an unknown name.
ActivationType ActivationTypeFromName(const std::string& name);

struct PoseNdfArchitecture {
  // SMPL joint id (1..23, see model/skeleton.h) of each network joint, in network order.
  std::vector<int> joints;
  // Per network joint: -1 (no parent) or the index of an earlier network joint whose feature is
  // appended to this joint's input. Part of the weights, not of the code (see OfficialParents()).
  std::vector<int> parents;
  // Output sizes of each joint's encoder layers; the last one is the feature size k.
  std::vector<int> encoder_layers = {10, 6};
  Activation encoder_activation;
  // Output sizes of the distance layers; the last one must be 1.
  std::vector<int> distance_layers = {256, 512, 1024, 512, 256, 64, 1};
  Activation hidden_activation;  // after every distance layer but the last
  Activation output_activation;  // after the last distance layer

  // The released model: joints 1..21, OfficialParents(), softplus(beta 100) everywhere,
  // 1,365,565 parameters.
  static PoseNdfArchitecture Official();
  // The release's parent table over the 21-joint list: the true tree shifted by one (a bug of the
  // release that its weights depend on): [-1,-1,-1,1,2,3,4,5,6,7,8,9,9,9,12,13,14,16,17,18,19].
  static std::vector<int> OfficialParents();
  // The true SMPL tree over joints 1..21 (parent joint id - 1, pelvis children have none):
  // [-1,-1,-1,0,1,2,3,4,5,6,7,8,8,8,11,12,13,15,16,17,18]. Used by bodyfit's own weights.
  static std::vector<int> TrueTreeParents();

  int num_joints() const { return static_cast<int>(joints.size()); }
  int input_size() const { return 4 * num_joints(); }           // 84 for the release
  int feature_size() const { return encoder_layers.back(); }    // k
  int64_t num_parameters() const;
  // Throws Error("Pose-NDF architecture: ...") naming the first inconsistency.
  void Validate() const;
  bool operator==(const PoseNdfArchitecture& o) const;
};

// One weight or bias tensor of the parameter vector, in the canonical order:
//   for joint i, for encoder layer l: "encoder.<i>.<l>.weight" [out, in], "encoder.<i>.<l>.bias" [out];
//   then for distance layer l: "distance.<l>.weight" [out, in], "distance.<l>.bias" [out].
struct PoseNdfTensor {
  std::string name;
  std::vector<int> shape;
  int64_t offset = 0;  // first element in the parameter vector
  int64_t size() const;
};
std::vector<PoseNdfTensor> PoseNdfTensorLayout(const PoseNdfArchitecture& architecture);

// Arithmetic of f and its gradient. kFloat (the default) is the fast path for batches;
// kDouble evaluates the same float32 weights in double (tests, reference values). The two
// low-precision modes evaluate, in float, the network whose distance-net weights are rounded, so
// that f and df/dq are the value and the exact gradient of that one network, for one pose or n:
// they read fewer bytes on the one-pose path (one pose of the official size is bound by reading
// its weights twice, forward and backward), and a batch runs pose by pose on that path (slower
// per pose than kFloat's matrix products: ask for kFloat for batches).
//   kHalfWeights: weights rounded to IEEE binary16 (half the bytes; each weight moves by at most
//     2^-12 of itself). f moves by about 1e-4 relative.
//   kInt8Weights: the weights of each input of a layer (a row of W^T) as int8 times one float
//     scale, max |row| / 127 (a quarter of the bytes, 1.4 MB for the official size; each weight
//     moves by at most max |row| / 254). README "The pose prior: Pose-NDF" has the measured error.
// Both need F16C and FMA (the AVX2 and AVX-512 kernels); on the generic kernel (a CPU without
// them, or PoseNdfIsa::kGeneric) they run kFloat, as does kHalfWeights for a network with a
// weight beyond binary16's range.
enum class PoseNdfPrecision { kFloat, kDouble, kHalfWeights, kInt8Weights };
// Instruction set of the float and double kernels. kAuto picks the best one this CPU has; a forced
// one that the CPU or the build lacks falls back to kGeneric (see PoseNdfIsaName()).
enum class PoseNdfIsa { kAuto, kGeneric, kAvx2, kAvx512 };
// "generic", "avx2" or "avx512": what `isa` resolves to on this machine.
std::string PoseNdfIsaName(PoseNdfIsa isa = PoseNdfIsa::kAuto);

struct PoseNdfEvalOptions {
  PoseNdfPrecision precision = PoseNdfPrecision::kFloat;
  PoseNdfIsa isa = PoseNdfIsa::kAuto;
};

// Scratch memory of an evaluation. Optional: without one, each thread uses its own thread_local
// workspace. Not shareable between threads at the same time; it grows and never shrinks.
class PoseNdfWorkspace {
 public:
  PoseNdfWorkspace() = default;

 private:
  friend class PoseNdf;
  std::vector<float> f_;
  std::vector<double> d_;
};

// An immutable network: architecture + float32 weights + provenance. Evaluation is const and
// thread-safe (no shared mutable state); share one instance between concurrent fits.
class PoseNdf {
 public:
  // `parameters` holds every tensor of PoseNdfTensorLayout(architecture), in that order.
  // Throws Error when the architecture is invalid, the count is wrong or a value is not finite.
  PoseNdf(PoseNdfArchitecture architecture, std::vector<float> parameters, std::string provenance_json = "{}");

  // A network with torch.nn.Linear's default initialisation, U(-1/sqrt(in), 1/sqrt(in)) for
  // weights and biases, from a seeded generator (tests and benchmarks; f is meaningless).
  static PoseNdf Random(const PoseNdfArchitecture& architecture, uint64_t seed);

  const PoseNdfArchitecture& architecture() const { return architecture_; }
  const std::vector<float>& parameters() const { return parameters_; }
  // Provenance object of the weight file as JSON text (data, license, training_command, metrics...).
  const std::string& provenance_json() const { return provenance_json_; }
  int input_size() const { return architecture_.input_size(); }

  // f(q) for one pose. `quats`: input_size() values, (w, x, y, z) per network joint; each
  // quaternion must be finite and non-zero (else Error). `grad`: null or input_size() values,
  // receives df/dq.
  double Evaluate(const double* quats, double* grad, const PoseNdfEvalOptions& options = {},
                  PoseNdfWorkspace* workspace = nullptr) const;
  // n poses at once (matrix-matrix products): `quats` n x input_size() row-major (pose after pose),
  // `f` n values, `grad` null or n x input_size(). Same results as n calls of Evaluate up to
  // float rounding.
  void EvaluateBatch(int n, const double* quats, double* f, double* grad, const PoseNdfEvalOptions& options = {},
                     PoseNdfWorkspace* workspace = nullptr) const;

 private:
  PoseNdfArchitecture architecture_;
  std::vector<float> parameters_;
  std::vector<double> parameters_double_;  // the same values, for PoseNdfPrecision::kDouble
  std::string provenance_json_;
  struct Layers;
  std::shared_ptr<const Layers> layers_;   // offsets of every layer in the parameter vector
};

}  // namespace bodyfit

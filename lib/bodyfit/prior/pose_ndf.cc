// SPDX-License-Identifier: MIT
#include "bodyfit/prior/pose_ndf.h"

#include <sys/mman.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>

#include "bodyfit/core/error.h"
#include "bodyfit/model/skeleton.h"
#include "bodyfit/prior/pose_ndf_kernels.h"

namespace bodyfit {

// ---------------------------------------------------------------------------------------------
// Activation

Activation Activation::Softplus(double beta, double threshold) {
  Activation a;
  a.type = ActivationType::kSoftplus;
  a.beta = beta;
  a.threshold = threshold;
  return a;
}

Activation Activation::LeakyRelu(double negative_slope) {
  Activation a;
  a.type = ActivationType::kLeakyRelu;
  a.negative_slope = negative_slope;
  return a;
}

Activation Activation::Relu() {
  Activation a;
  a.type = ActivationType::kRelu;
  return a;
}

Activation Activation::Identity() {
  Activation a;
  a.type = ActivationType::kIdentity;
  return a;
}

std::string Activation::ToString() const {
  std::ostringstream s;
  s << ActivationTypeName(type);
  if (type == ActivationType::kSoftplus) s << "(beta=" << beta << ", threshold=" << threshold << ")";
  if (type == ActivationType::kLeakyRelu) s << "(" << negative_slope << ")";
  return s.str();
}

bool Activation::operator==(const Activation& o) const {
  if (type != o.type) return false;
  if (type == ActivationType::kSoftplus) return beta == o.beta && threshold == o.threshold;
  if (type == ActivationType::kLeakyRelu) return negative_slope == o.negative_slope;
  return true;
}

std::string ActivationTypeName(ActivationType type) {
  switch (type) {
    case ActivationType::kIdentity:
      return "identity";
    case ActivationType::kRelu:
      return "relu";
    case ActivationType::kLeakyRelu:
      return "leaky_relu";
    case ActivationType::kSoftplus:
      return "softplus";
  }
  return "?";
}

ActivationType ActivationTypeFromName(const std::string& name) {
  for (ActivationType t :
       {ActivationType::kIdentity, ActivationType::kRelu, ActivationType::kLeakyRelu, ActivationType::kSoftplus})
    if (ActivationTypeName(t) == name) return t;
  BODYFIT_CHECK(false) << "unknown activation '" << name << "' (softplus, leaky_relu, relu, identity)";
  return ActivationType::kIdentity;
}

// ---------------------------------------------------------------------------------------------
// Architecture

std::vector<int> PoseNdfArchitecture::OfficialParents() {
  return {-1, -1, -1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
}

std::vector<int> PoseNdfArchitecture::TrueTreeParents() {
  // Network joint i is SMPL joint i + 1; its parent is SMPL joint kJointParents[i + 1], i.e.
  // network joint kJointParents[i + 1] - 1 (-1 for the pelvis).
  std::vector<int> parents(21);
  for (int i = 0; i < 21; ++i) parents[i] = kJointParents[i + 1] - 1;
  return parents;
}

PoseNdfArchitecture PoseNdfArchitecture::Official() {
  PoseNdfArchitecture a;
  for (int j = 1; j <= 21; ++j) a.joints.push_back(j);
  a.parents = OfficialParents();
  a.encoder_layers = {10, 6};
  a.encoder_activation = a.hidden_activation = a.output_activation = Activation::Softplus(100.0, 20.0);
  a.distance_layers = {256, 512, 1024, 512, 256, 64, 1};
  return a;
}

int64_t PoseNdfArchitecture::num_parameters() const {
  int64_t n = 0;
  for (const PoseNdfTensor& t : PoseNdfTensorLayout(*this)) n += t.size();
  return n;
}

namespace {

void ValidateActivation(const Activation& a, const char* what) {
  BODYFIT_CHECK(std::isfinite(a.beta) && std::isfinite(a.threshold) && std::isfinite(a.negative_slope))
      << "Pose-NDF architecture: " << what << " activation has a non-finite parameter";
  if (a.type == ActivationType::kSoftplus) {
    BODYFIT_CHECK(a.beta > 0) << "Pose-NDF architecture: " << what << " softplus beta must be > 0, got " << a.beta;
  }
}

}  // namespace

void PoseNdfArchitecture::Validate() const {
  constexpr int kMaxWidth = 1 << 16;
  BODYFIT_CHECK(!joints.empty()) << "Pose-NDF architecture: no joints";
  BODYFIT_CHECK(joints.size() <= static_cast<size_t>(kNumBodyJoints))
      << "Pose-NDF architecture: " << joints.size() << " joints, at most " << kNumBodyJoints;
  for (size_t i = 0; i < joints.size(); ++i) {
    BODYFIT_CHECK(joints[i] >= 1 && joints[i] <= kNumBodyJoints)
        << "Pose-NDF architecture: joint " << i << " is SMPL joint " << joints[i] << ", must be in 1.." << kNumBodyJoints;
    for (size_t k = 0; k < i; ++k)
      BODYFIT_CHECK(joints[k] != joints[i]) << "Pose-NDF architecture: SMPL joint " << joints[i] << " appears twice";
  }
  BODYFIT_CHECK(parents.size() == joints.size())
      << "Pose-NDF architecture: " << parents.size() << " parents for " << joints.size() << " joints";
  for (size_t i = 0; i < parents.size(); ++i)
    BODYFIT_CHECK(parents[i] >= -1 && parents[i] < static_cast<int>(i))
        << "Pose-NDF architecture: parent of joint " << i << " is " << parents[i]
        << "; it must be -1 or an earlier joint (0.." << static_cast<int>(i) - 1 << ")";
  BODYFIT_CHECK(!encoder_layers.empty()) << "Pose-NDF architecture: no encoder layers";
  for (int s : encoder_layers)
    BODYFIT_CHECK(s >= 1 && s <= kMaxWidth) << "Pose-NDF architecture: encoder layer size " << s << " out of range";
  BODYFIT_CHECK(!distance_layers.empty()) << "Pose-NDF architecture: no distance layers";
  for (int s : distance_layers)
    BODYFIT_CHECK(s >= 1 && s <= kMaxWidth) << "Pose-NDF architecture: distance layer size " << s << " out of range";
  BODYFIT_CHECK(distance_layers.back() == 1)
      << "Pose-NDF architecture: the last distance layer must have 1 output, has " << distance_layers.back();
  BODYFIT_CHECK(static_cast<int64_t>(num_joints()) * feature_size() <= kMaxWidth)
      << "Pose-NDF architecture: encoder output too large";
  ValidateActivation(encoder_activation, "encoder");
  ValidateActivation(hidden_activation, "hidden");
  ValidateActivation(output_activation, "output");
  int64_t n = 0;
  for (const PoseNdfTensor& t : PoseNdfTensorLayout(*this)) n += t.size();
  BODYFIT_CHECK(n <= (int64_t{1} << 28)) << "Pose-NDF architecture: " << n << " parameters is too many";
}

bool PoseNdfArchitecture::operator==(const PoseNdfArchitecture& o) const {
  return joints == o.joints && parents == o.parents && encoder_layers == o.encoder_layers &&
         encoder_activation == o.encoder_activation && distance_layers == o.distance_layers &&
         hidden_activation == o.hidden_activation && output_activation == o.output_activation;
}

int64_t PoseNdfTensor::size() const {
  int64_t n = 1;
  for (int s : shape) n *= s;
  return n;
}

std::vector<PoseNdfTensor> PoseNdfTensorLayout(const PoseNdfArchitecture& a) {
  std::vector<PoseNdfTensor> tensors;
  int64_t offset = 0;
  auto add = [&](std::string name, std::vector<int> shape) {
    PoseNdfTensor t{std::move(name), std::move(shape), offset};
    offset += t.size();
    tensors.push_back(std::move(t));
  };
  const int k = a.encoder_layers.empty() ? 0 : a.encoder_layers.back();
  for (int i = 0; i < a.num_joints(); ++i) {
    int in = 4 + (i < static_cast<int>(a.parents.size()) && a.parents[i] >= 0 ? k : 0);
    for (size_t l = 0; l < a.encoder_layers.size(); ++l) {
      const std::string prefix = "encoder." + std::to_string(i) + "." + std::to_string(l) + ".";
      add(prefix + "weight", {a.encoder_layers[l], in});
      add(prefix + "bias", {a.encoder_layers[l]});
      in = a.encoder_layers[l];
    }
  }
  int in = a.num_joints() * k;
  for (size_t l = 0; l < a.distance_layers.size(); ++l) {
    const std::string prefix = "distance." + std::to_string(l) + ".";
    add(prefix + "weight", {a.distance_layers[l], in});
    add(prefix + "bias", {a.distance_layers[l]});
    in = a.distance_layers[l];
  }
  return tensors;
}

// ---------------------------------------------------------------------------------------------
// Kernel dispatch


namespace {

using FloatKernel = void (*)(const internal::NdfNet&, const float*, const internal::NdfOnePoseWeights*, int,
                            const float*, float*, float*, float*);
using DoubleKernel = void (*)(const internal::NdfNet&, const double*, int, const double*, double*, double*, double*);

PoseNdfIsa BestIsa() {
#if defined(BODYFIT_NDF_HAVE_X86_KERNELS)
  static const PoseNdfIsa best = [] {
    __builtin_cpu_init();
#if defined(__clang__) && __clang_major__ < 16
    // Older Clang has no ISA-level names; these features imply the rest of each level on every
    // CPU that has them.
    const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                    __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
    const bool v4 = v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                    __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
    // The levels the kernel files are compiled for (they include the OS's AVX state support).
    const bool v3 = __builtin_cpu_supports("x86-64-v3");
    const bool v4 = __builtin_cpu_supports("x86-64-v4");
#endif
    if (v4) return PoseNdfIsa::kAvx512;
    if (v3) return PoseNdfIsa::kAvx2;
    return PoseNdfIsa::kGeneric;
  }();
  return best;
#else
  return PoseNdfIsa::kGeneric;
#endif
}

PoseNdfIsa Resolve(PoseNdfIsa isa) {
  const PoseNdfIsa best = BestIsa();
  if (isa == PoseNdfIsa::kAuto) return best;
  if (isa == PoseNdfIsa::kAvx512 && best != PoseNdfIsa::kAvx512) return PoseNdfIsa::kGeneric;
  if (isa == PoseNdfIsa::kAvx2 && best == PoseNdfIsa::kGeneric) return PoseNdfIsa::kGeneric;
  return isa;
}

FloatKernel FloatKernelFor(PoseNdfIsa isa) {
  switch (Resolve(isa)) {
#if defined(BODYFIT_NDF_HAVE_X86_KERNELS)
    case PoseNdfIsa::kAvx512:
      return internal::ndf_avx512::EvaluateFloat;
    case PoseNdfIsa::kAvx2:
      return internal::ndf_avx2::EvaluateFloat;
#endif
    default:
      return internal::ndf_generic::EvaluateFloat;
  }
}

DoubleKernel DoubleKernelFor(PoseNdfIsa isa) {
  switch (Resolve(isa)) {
#if defined(BODYFIT_NDF_HAVE_X86_KERNELS)
    case PoseNdfIsa::kAvx512:
      return internal::ndf_avx512::EvaluateDouble;
    case PoseNdfIsa::kAvx2:
      return internal::ndf_avx2::EvaluateDouble;
#endif
    default:
      return internal::ndf_generic::EvaluateDouble;
  }
}

// Poses per kernel call in EvaluateBatch: bounds the workspace (about 26 KB per pose for the
// released architecture) while keeping the matrix products large.
constexpr int kMaxChunk = 512;

template <typename T>
T* Reserve(std::vector<T>* v, int64_t n) {
  if (static_cast<int64_t>(v->size()) < n) v->resize(n);
  return v->data();
}

}  // namespace

std::string PoseNdfIsaName(PoseNdfIsa isa) {
  switch (Resolve(isa)) {
    case PoseNdfIsa::kAvx512:
      return "avx512";
    case PoseNdfIsa::kAvx2:
      return "avx2";
    default:
      return "generic";
  }
}

// ---------------------------------------------------------------------------------------------
// PoseNdf

namespace {

// An array on 2 MB-aligned memory that the kernel is asked to back with huge pages (transparent
// huge pages in "madvise" mode, Debian's default): the one-pose path streams the whole array per
// call, and the hardware prefetchers stop at every 4 KB page boundary otherwise. Plain pages if
// refused.
template <typename T>
class HugePageArray {
 public:
  explicit HugePageArray(size_t n) {
    constexpr size_t kHuge = size_t{2} << 20;
    const size_t bytes = std::max<size_t>(1, (n * sizeof(T) + kHuge - 1) / kHuge) * kHuge;
    data_ = static_cast<T*>(std::aligned_alloc(kHuge, bytes));
    if (data_ == nullptr) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
    madvise(data_, bytes, MADV_HUGEPAGE);  // advice only: failure leaves 4 KB pages
#endif
  }
  ~HugePageArray() { std::free(data_); }
  HugePageArray(const HugePageArray&) = delete;
  HugePageArray& operator=(const HugePageArray&) = delete;
  T* data() const { return data_; }

 private:
  T* data_ = nullptr;
};

}  // namespace

struct PoseNdf::Layers {
  std::vector<int> parents;
  std::vector<internal::NdfLayer> encoder;
  std::vector<internal::NdfLayer> distance;
  internal::NdfNet net;  // points into this struct (shared by copies of a PoseNdf)
  // The distance layers' weights transposed (NdfLayer::weight_in_major), for one float pose, the
  // same as binary16 bits (PoseNdfPrecision::kHalfWeights; null if a weight is out of its range),
  // and as int8 with one scale per row (kInt8Weights; NdfLayer::input_in_major).
  std::unique_ptr<HugePageArray<float>> in_major;
  std::unique_ptr<HugePageArray<uint16_t>> in_major_half;
  std::unique_ptr<HugePageArray<int8_t>> in_major_i8;
  std::vector<float> in_major_i8_scale;
};

namespace {

internal::NdfActivation ToKernel(const Activation& a) {
  internal::NdfActivation k;
  k.type = static_cast<int>(a.type);
  k.beta = a.beta;
  k.threshold = a.threshold;
  k.negative_slope = a.negative_slope;
  return k;
}

}  // namespace

PoseNdf::PoseNdf(PoseNdfArchitecture architecture, std::vector<float> parameters, std::string provenance_json)
    : architecture_(std::move(architecture)),
      parameters_(std::move(parameters)),
      provenance_json_(std::move(provenance_json)) {
  architecture_.Validate();
  const std::vector<PoseNdfTensor> tensors = PoseNdfTensorLayout(architecture_);
  const int64_t expected = tensors.back().offset + tensors.back().size();
  BODYFIT_CHECK(static_cast<int64_t>(parameters_.size()) == expected)
      << "Pose-NDF: " << parameters_.size() << " parameters, the architecture needs " << expected;
  for (const PoseNdfTensor& t : tensors)
    for (int64_t i = 0; i < t.size(); ++i)
      BODYFIT_CHECK(std::isfinite(parameters_[t.offset + i]))
          << "Pose-NDF: tensor " << t.name << " element " << i << " is " << parameters_[t.offset + i];
  parameters_double_.assign(parameters_.begin(), parameters_.end());
  auto layers = std::make_shared<Layers>();
  layers->parents = architecture_.parents;
  const int M = static_cast<int>(architecture_.encoder_layers.size());
  const int L = static_cast<int>(architecture_.distance_layers.size());
  size_t t = 0;
  auto next = [&](std::vector<internal::NdfLayer>* out) {
    internal::NdfLayer layer;
    layer.out = tensors[t].shape[0];
    layer.in = tensors[t].shape[1];
    layer.weight = tensors[t].offset;
    layer.bias = tensors[t + 1].offset;
    t += 2;
    out->push_back(layer);
  };
  for (int j = 0; j < architecture_.num_joints(); ++j)
    for (int l = 0; l < M; ++l) next(&layers->encoder);
  for (int l = 0; l < L; ++l) next(&layers->distance);
  int64_t in_major_size = 0, in_major_rows = 0;
  for (internal::NdfLayer& layer : layers->distance) {
    layer.weight_in_major = in_major_size;
    layer.input_in_major = in_major_rows;
    in_major_size += static_cast<int64_t>(layer.in) * layer.out;
    in_major_rows += layer.in;
  }
  layers->in_major = std::make_unique<HugePageArray<float>>(static_cast<size_t>(in_major_size));
  for (const internal::NdfLayer& layer : layers->distance) {
    float* wt = layers->in_major->data() + layer.weight_in_major;
    const float* w = parameters_.data() + layer.weight;
    for (int o = 0; o < layer.out; ++o)
      for (int i = 0; i < layer.in; ++i)
        wt[static_cast<int64_t>(i) * layer.out + o] = w[static_cast<int64_t>(o) * layer.in + i];
  }
  // Round to nearest even (Eigen::half); a weight beyond binary16's range (65504) keeps the float path.
  const float* wt = layers->in_major->data();
  if (std::all_of(wt, wt + in_major_size, [](float v) { return std::abs(v) <= 65504.0f; })) {
    layers->in_major_half = std::make_unique<HugePageArray<uint16_t>>(static_cast<size_t>(in_major_size));
    for (int64_t i = 0; i < in_major_size; ++i) layers->in_major_half->data()[i] = Eigen::half(wt[i]).x;
  }
  // Each row j of W^T (m weights) as scale_j * q with q = round(w / scale_j) in -127..127,
  // scale_j = max |row| / 127 (0 for a zero row).
  layers->in_major_i8 = std::make_unique<HugePageArray<int8_t>>(static_cast<size_t>(in_major_size));
  layers->in_major_i8_scale.resize(static_cast<size_t>(in_major_rows));
  for (const internal::NdfLayer& layer : layers->distance)
    for (int j = 0; j < layer.in; ++j) {
      const int64_t at = layer.weight_in_major + static_cast<int64_t>(j) * layer.out;
      float amax = 0.0f;
      for (int o = 0; o < layer.out; ++o) amax = std::max(amax, std::abs(wt[at + o]));
      const float scale = static_cast<float>(amax / 127.0);
      layers->in_major_i8_scale[layer.input_in_major + j] = scale;
      for (int o = 0; o < layer.out; ++o) {
        const double q = scale > 0 ? std::nearbyint(wt[at + o] / static_cast<double>(scale)) : 0.0;
        layers->in_major_i8->data()[at + o] = static_cast<int8_t>(std::clamp(q, -127.0, 127.0));
      }
    }
  internal::NdfNet& net = layers->net;
  net.num_joints = architecture_.num_joints();
  net.parents = layers->parents.data();
  net.num_encoder_layers = M;
  net.encoder = layers->encoder.data();
  net.num_distance_layers = L;
  net.distance = layers->distance.data();
  net.encoder_activation = ToKernel(architecture_.encoder_activation);
  net.hidden_activation = ToKernel(architecture_.hidden_activation);
  net.output_activation = ToKernel(architecture_.output_activation);
  layers_ = std::move(layers);
}

PoseNdf PoseNdf::Random(const PoseNdfArchitecture& architecture, uint64_t seed) {
  architecture.Validate();
  std::mt19937_64 rng(seed);
  std::vector<float> params;
  int fan_in = 1;
  for (const PoseNdfTensor& t : PoseNdfTensorLayout(architecture)) {
    // torch.nn.Linear: weight and bias ~ U(-1/sqrt(in), 1/sqrt(in)); "in" is the weight's shape[1]
    // (each bias follows its weight).
    if (t.shape.size() == 2) fan_in = t.shape[1];
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    std::uniform_real_distribution<double> u(-bound, bound);
    for (int64_t i = 0; i < t.size(); ++i) params.push_back(static_cast<float>(u(rng)));
  }
  return PoseNdf(architecture, std::move(params), R"({"source": "PoseNdf::Random", "seed": )" +
                                                      std::to_string(seed) + "}");
}

namespace {

void CheckInput(const double* quats, int n, int J) {
  for (int p = 0; p < n; ++p)
    for (int j = 0; j < J; ++j) {
      const double* q = quats + (static_cast<int64_t>(p) * J + j) * 4;
      const double r2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
      BODYFIT_CHECK(std::isfinite(r2) && r2 > 0)
          << "Pose-NDF input: pose " << p << " joint " << j << ": quaternion (" << q[0] << ", " << q[1] << ", "
          << q[2] << ", " << q[3] << ") is not finite or zero";
    }
}

}  // namespace

double PoseNdf::Evaluate(const double* quats, double* grad, const PoseNdfEvalOptions& options,
                         PoseNdfWorkspace* workspace) const {
  double f = 0.0;
  EvaluateBatch(1, quats, &f, grad, options, workspace);
  return f;
}

void PoseNdf::EvaluateBatch(int n, const double* quats, double* f, double* grad, const PoseNdfEvalOptions& options,
                            PoseNdfWorkspace* workspace) const {
  BODYFIT_CHECK(n >= 0) << "Pose-NDF: negative batch size";
  if (n == 0) return;
  const int J = architecture_.num_joints();
  const int D = 4 * J;
  CheckInput(quats, n, J);
  static thread_local PoseNdfWorkspace thread_workspace;
  PoseNdfWorkspace& ws = workspace != nullptr ? *workspace : thread_workspace;
  const internal::NdfNet& net = layers_->net;
  // The one-pose path: the only one for n == 1, and pose by pose in the low-precision modes (they
  // need F16C: not on the generic kernel).
  internal::NdfOnePoseWeights one_pose;
  one_pose.f32 = layers_->in_major->data();
  if (Resolve(options.isa) != PoseNdfIsa::kGeneric) {
    if (options.precision == PoseNdfPrecision::kHalfWeights && layers_->in_major_half != nullptr)
      one_pose.f16 = layers_->in_major_half->data();
    if (options.precision == PoseNdfPrecision::kInt8Weights) {
      one_pose.i8 = layers_->in_major_i8->data();
      one_pose.i8_scale = layers_->in_major_i8_scale.data();
    }
  }
  const bool pose_by_pose = one_pose.f16 != nullptr || one_pose.i8 != nullptr;
  const int chunk = pose_by_pose ? 1 : std::min(n, kMaxChunk);
  const int64_t work_size = internal::NdfWorkspaceSize(net, chunk);
  if (options.precision == PoseNdfPrecision::kDouble) {
    double* work = Reserve(&ws.d_, work_size);
    const DoubleKernel kernel = DoubleKernelFor(options.isa);
    for (int p0 = 0; p0 < n; p0 += chunk) {
      const int m = std::min(chunk, n - p0);
      kernel(net, parameters_double_.data(), m, quats + static_cast<int64_t>(p0) * D, f + p0,
             grad != nullptr ? grad + static_cast<int64_t>(p0) * D : nullptr, work);
    }
    return;
  }
  // Float: inputs and outputs go through float copies next to the kernel workspace. The flip and
  // normalisation happen here in double (so that any finite non-zero input survives the float
  // conversion); the kernel then sees unit quaternions with w >= 0 and its gradient is tangent,
  // so df/dq = (s / r) df/dq' needs only the scale c = s / r of each joint.
  const int64_t io_size = static_cast<int64_t>(chunk) * (2 * D + 1);
  float* buffer = Reserve(&ws.f_, work_size + io_size);
  float* q = buffer + work_size;
  float* g = q + static_cast<int64_t>(chunk) * D;
  float* fv = g + static_cast<int64_t>(chunk) * D;
  double* scale = Reserve(&ws.d_, static_cast<int64_t>(chunk) * J);
  const FloatKernel kernel = FloatKernelFor(options.isa);
  for (int p0 = 0; p0 < n; p0 += chunk) {
    const int m = std::min(chunk, n - p0);
    const double* src = quats + static_cast<int64_t>(p0) * D;
    for (int64_t j = 0; j < static_cast<int64_t>(m) * J; ++j) {
      const double* s = src + 4 * j;
      const double c = (s[0] < 0 ? -1.0 : 1.0) / std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
      for (int e = 0; e < 4; ++e) q[4 * j + e] = static_cast<float>(c * s[e]);
      scale[j] = c;
    }
    kernel(net, parameters_.data(), &one_pose, m, q, fv, grad != nullptr ? g : nullptr, buffer);
    for (int p = 0; p < m; ++p) f[p0 + p] = fv[p];
    if (grad != nullptr) {
      double* dst = grad + static_cast<int64_t>(p0) * D;
      for (int64_t i = 0; i < static_cast<int64_t>(m) * D; ++i) dst[i] = scale[i / 4] * g[i];
    }
  }
}

}  // namespace bodyfit

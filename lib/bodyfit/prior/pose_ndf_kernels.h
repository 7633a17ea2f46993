// SPDX-License-Identifier: MIT
// Internal: the Pose-NDF forward/backward kernels behind PoseNdf, one copy per instruction set
// (pose_ndf_kernels_{generic,avx2,avx512}.cc compile pose_ndf_kernels.inc with different flags,
// each with its own renamed copy of Eigen, so no inline function compiled for AVX can be picked
// by the linker for code that runs on a CPU without it). Plain structs and pointers only: this
// header must not include Eigen.
#pragma once

#include <cstdint>

namespace bodyfit::internal {

// A Linear layer: W [out, in] row-major at params + weight, b [out] at params + bias. Distance
// layers also have W^T ([in, out] row-major: the weights of one input contiguous) at
// in_major + weight_in_major, for the one-pose float path (see EvaluateFloat), and one scale per
// row of W^T (per input) at NdfOnePoseWeights::i8_scale + input_in_major.
struct NdfLayer {
  int in = 0;
  int out = 0;
  int64_t weight = 0;
  int64_t bias = 0;
  int64_t weight_in_major = -1;
  int64_t input_in_major = -1;
};

// The distance layers' W^T that the one-pose path reads (offsets NdfLayer::weight_in_major):
// f32 always; f16 (IEEE binary16 bits) or i8 with i8_scale (W^T[j, o] = i8_scale[j] * i8[j, o])
// instead when set (PoseNdfPrecision::kHalfWeights, kInt8Weights; AVX2 and AVX-512 kernels only).
struct NdfOnePoseWeights {
  const float* f32 = nullptr;
  const uint16_t* f16 = nullptr;
  const int8_t* i8 = nullptr;
  const float* i8_scale = nullptr;
};

// An input of a layer is skipped by the one-pose path when its activation and the activation's
// derivative are both below this (2^-32): for softplus(beta >= 1) a unit far below its bend,
// beta z < -22 (a = log1p(e^(beta z)) / beta, a' = e^(beta z) / (1 + e^(beta z))); for relu an
// exact zero. A skipped input changes each sum it feeds by less than 2^-32 times the sum of its
// terms' magnitudes, far under float's rounding (2^-24 per operation).
constexpr double kNdfSkipBelow = 2.3283064365386963e-10;

struct NdfActivation {
  int type = 0;  // static_cast of ActivationType
  double beta = 1.0;
  double threshold = 20.0;
  double negative_slope = 0.01;
};

struct NdfNet {
  int num_joints = 0;
  const int* parents = nullptr;     // num_joints
  int num_encoder_layers = 0;
  const NdfLayer* encoder = nullptr;  // num_joints * num_encoder_layers, joint-major
  int num_distance_layers = 0;
  const NdfLayer* distance = nullptr;
  NdfActivation encoder_activation;
  NdfActivation hidden_activation;
  NdfActivation output_activation;
};

// Where a kernel call keeps what, in elements of its scalar type from the 64-byte aligned start of
// its workspace. Every region is padded to a multiple of 16 elements (so 64-byte aligned), which
// lets the activations run on whole SIMD packets, padding included. `static`: each kernel file gets
// its own copy (no inline function may be shared between files compiled for different CPUs).
struct NdfWorkspaceLayout {
  int64_t qn = 0, scale = 0, feat = 0, gfeat = 0, enc_d = 0, dist_d = 0, buf0 = 0, buf1 = 0, buf2 = 0;
  int64_t feat_d = 0;  // act' of the features, gathered (one-pose path)
  int64_t active = 0;  // per distance layer, the indices of its inputs that are not skipped, then the counts
  int64_t enc_block = 0;  // per joint, all its encoder layers
  int64_t total = 0;      // elements after the aligned start
  int width = 0;          // widest layer input or output
};

static inline int64_t NdfPad(int64_t n) { return (n + 15) / 16 * 16; }

static inline NdfWorkspaceLayout NdfLayout(const NdfNet& net, int n) {
  NdfWorkspaceLayout w;
  const int J = net.num_joints;
  const int k = net.encoder[net.num_encoder_layers - 1].out;
  w.width = 4 * J > J * k ? 4 * J : J * k;
  int64_t dist = 0, inputs = 0;
  for (int l = 0; l < net.num_encoder_layers; ++l) {
    w.enc_block += NdfPad(static_cast<int64_t>(net.encoder[l].out) * n);
    if (net.encoder[l].in > w.width) w.width = net.encoder[l].in;
    if (net.encoder[l].out > w.width) w.width = net.encoder[l].out;
  }
  for (int l = 0; l < net.num_distance_layers; ++l) {
    dist += NdfPad(static_cast<int64_t>(net.distance[l].out) * n);
    inputs += net.distance[l].in;
    if (net.distance[l].in > w.width) w.width = net.distance[l].in;
    if (net.distance[l].out > w.width) w.width = net.distance[l].out;
  }
  int64_t at = 0;
  auto take = [&at](int64_t size) {
    const int64_t start = at;
    at += NdfPad(size);
    return start;
  };
  w.qn = take(4 * static_cast<int64_t>(J) * n);
  w.scale = take(static_cast<int64_t>(J) * n);
  w.feat = take(static_cast<int64_t>(J) * k * n);
  w.gfeat = take(static_cast<int64_t>(J) * k * n);
  w.enc_d = take(w.enc_block * J);
  w.dist_d = take(dist);
  w.buf0 = take(static_cast<int64_t>(w.width) * n);
  w.buf1 = take(static_cast<int64_t>(w.width) * n);
  w.buf2 = take(static_cast<int64_t>(w.width) * n);
  w.feat_d = take(static_cast<int64_t>(J) * k * n);
  w.active = take(inputs + net.num_distance_layers);  // then each layer's count
  w.total = at;
  return w;
}

// Elements of scratch memory that one call with n poses needs (the layout plus alignment slack).
static inline int64_t NdfWorkspaceSize(const NdfNet& net, int n) { return NdfLayout(net, n).total + 16; }

// f (n values) and, if grad != nullptr, df/dq (n x 4J) for n poses `quats` (n x 4J row-major,
// (w, x, y, z) per joint, any sign and norm). `work` has NdfWorkspaceSize(net, n) elements.
// EvaluateFloat with n == 1 and `one_pose` runs the distance net as sums over the inputs that are
// not skipped (kNdfSkipBelow), reading each layer's W^T once per pass for those inputs only: from
// one_pose->f32, or from f16 (half the bytes; F16C converts them) or i8 (a quarter; each row's
// scale is folded into its input in the forward pass and into its sum in the backward pass) where
// set. Otherwise (and always in double) as matrix products.
#define BODYFIT_NDF_DECLARE_KERNELS(ns)                                                                 \
  namespace ns {                                                                                        \
  void EvaluateFloat(const NdfNet& net, const float* params, const NdfOnePoseWeights* one_pose, int n,  \
                     const float* quats, float* f, float* grad, float* work);                           \
  void EvaluateDouble(const NdfNet& net, const double* params, int n, const double* quats, double* f,   \
                      double* grad, double* work);                                                      \
  }
BODYFIT_NDF_DECLARE_KERNELS(ndf_generic)
BODYFIT_NDF_DECLARE_KERNELS(ndf_avx2)
BODYFIT_NDF_DECLARE_KERNELS(ndf_avx512)
#undef BODYFIT_NDF_DECLARE_KERNELS

}  // namespace bodyfit::internal

// SPDX-License-Identifier: MIT
// Pose-NDF forward pass and hand-written backward pass (input gradient only), batched with Eigen
// matrix-matrix products; one float pose runs the distance net over its active inputs only (see
// LinearActive: a unit of softplus(beta = 100) is off on most of its range, and the official
// network's 5.5 MB of weights would otherwise be read twice per pose). Included by
// pose_ndf_kernels_<isa>.cc after it defined BODYFIT_NDF_NS (and, for the AVX copies, renamed
// Eigen's namespace). Activations are stored feature x pose (column-major, one column per pose).
//
// Forward, per layer:  z = W x + b,  a = act(z),  and act'(z) is kept for the backward pass.
// Backward (df/da_last = 1):  dz = da (.) act'(z),  dx = W^T dz,  layer by layer down to the
// encoder; each joint's input gradient splits into its quaternion (first 4 rows) and its parent's
// feature (added to the parent's feature gradient; children come after parents, so a reverse
// sweep over the joints sees every child before its parent).
// Input chain (flip to w >= 0, then normalise): q' = s q / r with s = sign(w) (+1 at w = 0), r = |q|,
//   df/dq = (s / r) (df/dq' - q' (q' . df/dq')).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#if defined(__F16C__) && defined(__FMA__)
#include <immintrin.h>
#define BODYFIT_NDF_HALF 1
#endif

#include "bodyfit/prior/pose_ndf_kernels.h"

namespace bodyfit::internal::BODYFIT_NDF_NS {
namespace {

template <typename S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S>
using MatMap = Eigen::Map<Mat<S>>;
template <typename S>
using ConstRowMajorMap = Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
template <typename S>
using ConstVecMap = Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>;

// No std:: templates and no shared inline functions in this file: an out-of-line copy compiled
// with AVX flags could be picked by the linker for baseline code (see pose_ndf_kernels_avx2.cc).

constexpr int kIdentity = 0, kRelu = 1, kLeakyRelu = 2, kSoftplus = 3;  // ActivationType

// z (rows x n, contiguous) <- act(z); d <- act'(z). `tmp` is scratch (softplus only). All three
// are 64-byte aligned with room for NdfPad(rows * n) elements: the padding is computed too, so
// that Eigen runs whole packets only (its scalar tail would call libm per element).
template <typename S>
void Activate(const NdfActivation& act, S* z_ptr, S* d_ptr, S* tmp_ptr, int rows, int n) {
  const Eigen::Index size = NdfPad(static_cast<int64_t>(rows) * n);
  using AlignedArray = Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>, Eigen::Aligned64>;
  AlignedArray z(z_ptr, size), d(d_ptr, size);
  switch (act.type) {
    case kIdentity:
      d.setOnes();
      break;
    case kRelu:
      d = (z > S(0)).template cast<S>();
      z = z.max(S(0));
      break;
    case kLeakyRelu:
      d = (z > S(0)).select(Eigen::Array<S, Eigen::Dynamic, 1>::Ones(size),
                            Eigen::Array<S, Eigen::Dynamic, 1>::Constant(size, S(act.negative_slope)));
      z = z * d;
      break;
    case kSoftplus: {
      // torch: y = x if beta x > threshold else log1p(exp(beta x)) / beta,
      //        y' = 1 if beta x > threshold else e / (e + 1), e = exp(beta x).
      // Written without a per-element branch so that Eigen vectorises it (its select() is
      // scalar): with e = exp(min(beta x, threshold)), y = max(x, log1p(e) / beta), which is the
      // same except where threshold < beta x < threshold + exp(-threshold) (a difference below
      // exp(-threshold) / beta = 2e-11 for the release), and y' = e / (e + 1), which rounds to 1
      // in float where beta x > threshold (1 - 2e-9 in double).
      const S beta = S(act.beta), thr = S(act.threshold), inv_beta = S(1) / S(act.beta);
      AlignedArray softplus(tmp_ptr, size);
      d = (beta * z).min(thr).exp();
      softplus = d.log1p() * inv_beta;
      z = z.max(softplus);
      d = d / (d + S(1));
      break;
    }
    default:
      break;
  }
}

// out (layer.out x n) <- W x + b.
template <typename S>
void Linear(const S* params, const NdfLayer& layer, const S* x, int n, S* out) {
  ConstRowMajorMap<S> W(params + layer.weight, layer.out, layer.in);
  ConstVecMap<S> b(params + layer.bias, layer.out);
  Eigen::Map<const Mat<S>> X(x, layer.in, n);
  MatMap<S> Z(out, layer.out, n);
  // Bias first, then accumulate: Eigen's "=" of a product would zero Z and add b in extra passes.
  if (n == 1) {
    Z.col(0) = b;
    Z.col(0).noalias() += W * X.col(0);
  } else {
    Z.colwise() = b;
    Z.noalias() += W * X;
  }
}

// dx (layer.in x n) <- W^T dz.
template <typename S>
void LinearBackward(const S* params, const NdfLayer& layer, const S* dz, int n, S* dx) {
  ConstRowMajorMap<S> W(params + layer.weight, layer.out, layer.in);
  Eigen::Map<const Mat<S>> DZ(dz, layer.out, n);
  MatMap<S> DX(dx, layer.in, n);
  if (n == 1) {
    DX.col(0).noalias() = W.transpose() * DZ.col(0);
  } else {
    DX.noalias() = W.transpose() * DZ;
  }
}

// One pose: the indices (stored as S, exact below 2^24) of the `size` inputs whose activation `a`
// or derivative `d` reaches kNdfSkipBelow; returns how many.
template <typename S>
int SelectActive(const S* a, const S* d, int size, S* active) {
  const S below = S(kNdfSkipBelow);
  int count = 0;
  for (int j = 0; j < size; ++j)
    if (!(d[j] < below && a[j] < below && a[j] > -below)) active[count++] = S(j);
  return count;
}

// One pose: z (layer.out) <- b + sum over the active inputs j of x_j W^T[j, :], four rows at a time
// (one pass over z for four rows, which stream from memory once each).
template <typename S>
void LinearActive(const S* params, const S* in_major, const NdfLayer& layer, const S* x, const S* active,
                  int num_active, S* out) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int m = layer.out;
  const S* wt = in_major + layer.weight_in_major;
  auto row = [&](int i) { return Eigen::Map<const Vec>(wt + static_cast<int64_t>(active[i]) * m, m); };
  auto x_at = [&](int i) { return x[static_cast<int>(active[i])]; };
  Eigen::Map<Vec> z(out, m);
  z = Eigen::Map<const Vec>(params + layer.bias, m);
  int i = 0;
  for (; i + 4 <= num_active; i += 4)
    z.noalias() += x_at(i) * row(i) + x_at(i + 1) * row(i + 1) + x_at(i + 2) * row(i + 2) + x_at(i + 3) * row(i + 3);
  for (; i < num_active; ++i) z.noalias() += x_at(i) * row(i);
}

// One pose: dx (layer.in) <- W dz restricted to the active inputs (0 for the skipped ones), in
// reverse order, so that the rows the forward pass read last come first, still in cache.
template <typename S>
void LinearActiveBackward(const S* in_major, const NdfLayer& layer, const S* dz, const S* active, int num_active,
                          S* dx) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int m = layer.out;
  const S* wt = in_major + layer.weight_in_major;
  Eigen::Map<const Vec> g(dz, m);
  for (int j = 0; j < layer.in; ++j) dx[j] = S(0);
  for (int i = num_active - 1; i >= 0; --i) {
    const int j = static_cast<int>(active[i]);
    dx[j] = Eigen::Map<const Vec>(wt + static_cast<int64_t>(j) * m, m).dot(g);
  }
}

#if defined(BODYFIT_NDF_HALF)
// The same two sums by whole SIMD packets (plus a scalar tail), with W^T as float, as binary16
// (converted by F16C) or as int8 with one scale per row (sign-extended and converted; the scale
// multiplies the row's input in the forward pass and the row's sum in the backward pass, so the
// sums are those of the network whose weights are scale * int8), accumulated in float. While four
// narrow rows are summed, the next four are prefetched: one pose has too little work per byte to
// hide the latency of L3 otherwise.
#if defined(__AVX512F__)
constexpr int kLanes = 16;
using Packet = __m512;
Packet LoadWeights(const uint16_t* p) {
  return _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
Packet LoadWeights(const int8_t* p) {
  return _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
}
Packet LoadWeights(const float* p) { return _mm512_loadu_ps(p); }
void StoreFloats(float* p, Packet v) { _mm512_storeu_ps(p, v); }
Packet Broadcast(float v) { return _mm512_set1_ps(v); }
Packet Fma(Packet a, Packet b, Packet c) { return _mm512_fmadd_ps(a, b, c); }
Packet Zero() { return _mm512_setzero_ps(); }
float Sum(Packet v) { return _mm512_reduce_add_ps(v); }
#else
constexpr int kLanes = 8;
using Packet = __m256;
Packet LoadWeights(const uint16_t* p) { return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))); }
Packet LoadWeights(const int8_t* p) {
  return _mm256_cvtepi32_ps(_mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
}
Packet LoadWeights(const float* p) { return _mm256_loadu_ps(p); }
void StoreFloats(float* p, Packet v) { _mm256_storeu_ps(p, v); }
Packet Broadcast(float v) { return _mm256_set1_ps(v); }
Packet Fma(Packet a, Packet b, Packet c) { return _mm256_fmadd_ps(a, b, c); }
Packet Zero() { return _mm256_setzero_ps(); }
float Sum(Packet v) {
  const __m128 h = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 q = _mm_add_ps(h, _mm_movehl_ps(h, h));
  return _mm_cvtss_f32(_mm_add_ss(q, _mm_movehdup_ps(q)));
}
#endif
float WeightToFloat(uint16_t h) { return _cvtsh_ss(h); }
float WeightToFloat(int8_t w) { return static_cast<float>(w); }
float WeightToFloat(float w) { return w; }
Packet LoadFloats(const float* p) { return LoadWeights(p); }

// Prefetches line `o` of a row of the next group. Narrow rows only: measured on Zen 5, it took the
// official single pose from about 111 to 100 us with half weights, and made float (4 KB rows,
// which the hardware prefetcher follows within their page) slower, 158 -> 175 us.
template <typename Wt>
void PrefetchLine(const Wt* row, int o, int m) {
  if constexpr (sizeof(Wt) < sizeof(float)) {
    if (row != nullptr && o < m) _mm_prefetch(reinterpret_cast<const char*>(row + o), _MM_HINT_T0);
  }
}

// The factor of row j: 1 except for int8 rows (`scale` then has one value per row of the layer).
template <typename Wt>
float RowScale(const float* scale, int j) {
  if constexpr (sizeof(Wt) == 1) return scale[j];
  return 1.0f;
}

template <typename Wt>
void ForwardSimd(const float* params, const Wt* in_major, const float* scale, const NdfLayer& layer, const float* x,
                 const float* active, int num_active, float* z) {
  const int m = layer.out, whole = m / kLanes * kLanes, line = 64 / static_cast<int>(sizeof(Wt));
  const Wt* wt = in_major + layer.weight_in_major;
  auto row = [&](int i) { return i < num_active ? wt + static_cast<int64_t>(active[i]) * m : nullptr; };
  auto x_at = [&](int i) {
    const int j = static_cast<int>(active[i]);
    return x[j] * RowScale<Wt>(scale, j);
  };
  for (int o = 0; o < m; ++o) z[o] = params[layer.bias + o];
  int i = 0;
  for (; i + 4 <= num_active; i += 4) {
    const Wt* r[4] = {row(i), row(i + 1), row(i + 2), row(i + 3)};
    const Wt* next[4] = {row(i + 4), row(i + 5), row(i + 6), row(i + 7)};
    const float xs[4] = {x_at(i), x_at(i + 1), x_at(i + 2), x_at(i + 3)};
    Packet a[4];
    for (int t = 0; t < 4; ++t) a[t] = Broadcast(xs[t]);
    for (int o = 0; o < whole; o += kLanes) {
      if (o % line == 0)
        for (int t = 0; t < 4; ++t) PrefetchLine(next[t], o, m);
      const Packet p01 = Fma(a[1], LoadWeights(r[1] + o), a[0] * LoadWeights(r[0] + o));
      const Packet p23 = Fma(a[3], LoadWeights(r[3] + o), a[2] * LoadWeights(r[2] + o));
      StoreFloats(z + o, LoadFloats(z + o) + (p01 + p23));
    }
    for (int o = whole; o < m; ++o)
      for (int t = 0; t < 4; ++t) z[o] += xs[t] * WeightToFloat(r[t][o]);
  }
  for (; i < num_active; ++i) {
    const float xj = x_at(i);
    const Wt* r = row(i);
    for (int o = 0; o < whole; o += kLanes)
      StoreFloats(z + o, Fma(Broadcast(xj), LoadWeights(r + o), LoadFloats(z + o)));
    for (int o = whole; o < m; ++o) z[o] += xj * WeightToFloat(r[o]);
  }
}

// G rows at a time, each with its own accumulator: 8 for narrow rows (measured on Zen 5: 3-4 %
// faster than 4 with int8 weights, where the conversions leave the FMAs' latency exposed).
template <typename Wt>
void BackwardSimd(const Wt* in_major, const float* scale, const NdfLayer& layer, const float* dz, const float* active,
                  int num_active, float* dx) {
  const int m = layer.out, whole = m / kLanes * kLanes, line = 64 / static_cast<int>(sizeof(Wt));
  constexpr int G = sizeof(Wt) < sizeof(float) ? 8 : 4;
  const Wt* wt = in_major + layer.weight_in_major;
  auto row = [&](int i) { return i >= 0 ? wt + static_cast<int64_t>(active[i]) * m : nullptr; };
  for (int j = 0; j < layer.in; ++j) dx[j] = 0.0f;
  int i = num_active - 1;
  for (; i >= G - 1; i -= G) {  // reverse order, as LinearActiveBackward
    const Wt* r[G];
    const Wt* next[G];
    Packet acc[G];
    for (int t = 0; t < G; ++t) {
      r[t] = row(i - t);
      next[t] = row(i - G - t);
      acc[t] = Zero();
    }
    for (int o = 0; o < whole; o += kLanes) {
      if (o % line == 0)
        for (int t = 0; t < G; ++t) PrefetchLine(next[t], o, m);
      const Packet g = LoadFloats(dz + o);
      for (int t = 0; t < G; ++t) acc[t] = Fma(LoadWeights(r[t] + o), g, acc[t]);
    }
    for (int t = 0; t < G; ++t) {
      float sum = Sum(acc[t]);
      for (int o = whole; o < m; ++o) sum += WeightToFloat(r[t][o]) * dz[o];
      const int j = static_cast<int>(active[i - t]);
      dx[j] = sum * RowScale<Wt>(scale, j);
    }
  }
  for (; i >= 0; --i) {
    const Wt* r = row(i);
    Packet acc = Zero();
    for (int o = 0; o < whole; o += kLanes) acc = Fma(LoadWeights(r + o), LoadFloats(dz + o), acc);
    float sum = Sum(acc);
    for (int o = whole; o < m; ++o) sum += WeightToFloat(r[o]) * dz[o];
    const int j = static_cast<int>(active[i]);
    dx[j] = sum * RowScale<Wt>(scale, j);
  }
}
#endif

// The one-pose sums (float only: the double kernel has no one-pose weights): by SIMD packets with
// float, half or int8 weights where the kernel has F16C and FMA, else (the generic kernel) through
// Eigen with float weights.
template <typename S>
void ForwardActive(const S* params, const NdfOnePoseWeights& w, const NdfLayer& layer, const S* x, const S* active,
                   int num_active, S* z) {
  if constexpr (sizeof(S) == sizeof(float)) {
#if defined(BODYFIT_NDF_HALF)
    const float* scale = w.i8_scale != nullptr ? w.i8_scale + layer.input_in_major : nullptr;
    if (w.i8 != nullptr) return ForwardSimd(params, w.i8, scale, layer, x, active, num_active, z);
    if (w.f16 != nullptr) return ForwardSimd(params, w.f16, scale, layer, x, active, num_active, z);
    return ForwardSimd(params, w.f32, scale, layer, x, active, num_active, z);
#else
    LinearActive(params, w.f32, layer, x, active, num_active, z);
#endif
  }
}
template <typename S>
void BackwardActive(const NdfOnePoseWeights& w, const NdfLayer& layer, const S* dz, const S* active, int num_active,
                    S* dx) {
  if constexpr (sizeof(S) == sizeof(float)) {
#if defined(BODYFIT_NDF_HALF)
    const float* scale = w.i8_scale != nullptr ? w.i8_scale + layer.input_in_major : nullptr;
    if (w.i8 != nullptr) return BackwardSimd(w.i8, scale, layer, dz, active, num_active, dx);
    if (w.f16 != nullptr) return BackwardSimd(w.f16, scale, layer, dz, active, num_active, dx);
    return BackwardSimd(w.f32, scale, layer, dz, active, num_active, dx);
#else
    LinearActiveBackward(w.f32, layer, dz, active, num_active, dx);
#endif
  }
}

// `one_pose`: null, or (float only) the weights of the one-pose path.
template <typename S>
void Evaluate(const NdfNet& net, const S* params, const NdfOnePoseWeights* one_pose, int n, const S* quats, S* f,
              S* grad, S* work) {
  const NdfWorkspaceLayout w = NdfLayout(net, n);
  const int J = net.num_joints, k = net.encoder[net.num_encoder_layers - 1].out, D = 4 * J;
  const int L = net.num_distance_layers, M = net.num_encoder_layers;
  // The workspace has NdfWorkspaceSize elements: the layout plus slack to align its start.
  S* base = reinterpret_cast<S*>((reinterpret_cast<uintptr_t>(work) + 63) / 64 * 64);
  S* qn = base + w.qn;        // D x n   flipped, normalised quaternions
  S* scale = base + w.scale;  // J x n   s / r per joint
  S* feat = base + w.feat;    // Jk x n  encoder features
  S* gfeat = base + w.gfeat;  // Jk x n  their gradient
  S* buf0 = base + w.buf0;    // three width x n scratch buffers
  S* buf1 = base + w.buf1;
  S* buf2 = base + w.buf2;
  // act'(z) of encoder layer l of joint j, and of distance layer l.
  auto enc_d = [&](int j, int l) {
    S* d = base + w.enc_d + j * w.enc_block;
    for (int i = 0; i < l; ++i) d += NdfPad(static_cast<int64_t>(net.encoder[i].out) * n);
    return d;
  };
  auto dist_d = [&](int l) {
    S* d = base + w.dist_d;
    for (int i = 0; i < l; ++i) d += NdfPad(static_cast<int64_t>(net.distance[i].out) * n);
    return d;
  };

  // Input: flip to w >= 0, normalise.
  for (int p = 0; p < n; ++p) {
    const S* q = quats + static_cast<int64_t>(p) * D;
    for (int j = 0; j < J; ++j) {
      const S* qj = q + 4 * j;
      const S r = std::sqrt(qj[0] * qj[0] + qj[1] * qj[1] + qj[2] * qj[2] + qj[3] * qj[3]);
      const S s = qj[0] < S(0) ? S(-1) : S(1);
      const S c = s / r;
      S* out = qn + static_cast<int64_t>(p) * D + 4 * j;
      for (int e = 0; e < 4; ++e) out[e] = c * qj[e];
      scale[static_cast<int64_t>(p) * J + j] = c;
    }
  }
  MatMap<S> Qn(qn, D, n);
  MatMap<S> F(feat, J * k, n);

  // Structural encoder.
  for (int j = 0; j < J; ++j) {
    const NdfLayer* layers = net.encoder + j * M;
    const int parent = net.parents[j];
    const int in0 = layers[0].in;
    MatMap<S> X(buf0, in0, n);
    X.topRows(4) = Qn.middleRows(4 * j, 4);
    if (parent >= 0) X.bottomRows(k) = F.middleRows(parent * k, k);
    S* x = buf0;
    for (int l = 0; l < M; ++l) {
      S* z = x == buf0 ? buf1 : buf0;
      Linear(params, layers[l], x, n, z);
      Activate(net.encoder_activation, z, enc_d(j, l), buf2, layers[l].out, n);
      x = z;
    }
    F.middleRows(j * k, k) = MatMap<S>(x, k, n);
  }

  // Distance net. One pose with in-major weights: only the active inputs of each layer (their
  // indices, per layer, kept for the backward pass).
  const bool sparse = n == 1 && one_pose != nullptr;
  auto active_of = [&](int l) {
    S* a = base + w.active;
    for (int i = 0; i < l; ++i) a += net.distance[i].in;
    return a;
  };
  S* num_active = active_of(L);  // the count of each layer (as S)
  if (sparse) {
    S* fd = base + w.feat_d;
    for (int j = 0; j < J; ++j)
      for (int c = 0; c < k; ++c) fd[j * k + c] = enc_d(j, M - 1)[c];
  }
  {
    const S* x = feat;
    for (int l = 0; l < L; ++l) {
      S* z = x == buf0 ? buf1 : buf0;
      if (sparse) {
        const S* xd = l == 0 ? base + w.feat_d : dist_d(l - 1);
        num_active[l] = S(SelectActive(x, xd, net.distance[l].in, active_of(l)));
        ForwardActive(params, *one_pose, net.distance[l], x, active_of(l), static_cast<int>(num_active[l]), z);
      } else {
        Linear(params, net.distance[l], x, n, z);
      }
      Activate(l + 1 < L ? net.hidden_activation : net.output_activation, z, dist_d(l), buf2, net.distance[l].out, n);
      x = z;
    }
    for (int p = 0; p < n; ++p) f[p] = x[p];
  }
  if (grad == nullptr) return;

  // Backward through the distance net: dz of the last layer = act'(z_last) (df/da = 1).
  {
    const S* d = dist_d(L - 1);
    S* dz = buf0;
    for (int p = 0; p < n; ++p) dz[p] = d[p];
    for (int l = L - 1; l >= 0; --l) {
      S* dx = l > 0 ? (dz == buf0 ? buf1 : buf0) : gfeat;
      if (sparse)
        BackwardActive(*one_pose, net.distance[l], dz, active_of(l), static_cast<int>(num_active[l]), dx);
      else
        LinearBackward(params, net.distance[l], dz, n, dx);
      if (l > 0) {
        const Eigen::Index size = static_cast<Eigen::Index>(net.distance[l - 1].out) * n;
        Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>>(dx, size) *=
            Eigen::Map<const Eigen::Array<S, Eigen::Dynamic, 1>>(dist_d(l - 1), size);
      }
      dz = dx;
    }
  }

  // Backward through the encoder, children before parents.
  MatMap<S> GF(gfeat, J * k, n);
  MatMap<S> GQ(buf2, D, n);  // df/dq' (buf2 is free now: only softplus used it, in the forward pass)
  for (int j = J - 1; j >= 0; --j) {
    const NdfLayer* layers = net.encoder + j * M;
    const int parent = net.parents[j];
    MatMap<S> DZ(buf0, k, n);
    DZ = GF.middleRows(j * k, k).cwiseProduct(MatMap<S>(enc_d(j, M - 1), k, n));
    S* dz = buf0;
    for (int l = M - 1; l >= 0; --l) {
      S* dx = dz == buf0 ? buf1 : buf0;
      LinearBackward(params, layers[l], dz, n, dx);
      if (l > 0) {
        const Eigen::Index size = static_cast<Eigen::Index>(layers[l - 1].out) * n;
        Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>>(dx, size) *=
            Eigen::Map<const Eigen::Array<S, Eigen::Dynamic, 1>>(enc_d(j, l - 1), size);
      }
      dz = dx;
    }
    MatMap<S> DX(dz, layers[0].in, n);
    GQ.middleRows(4 * j, 4) = DX.topRows(4);
    if (parent >= 0) GF.middleRows(parent * k, k) += DX.bottomRows(k);
  }

  // Input chain: df/dq = (s / r) (g - q' (q' . g)).
  for (int p = 0; p < n; ++p) {
    for (int j = 0; j < J; ++j) {
      const S* qp = qn + static_cast<int64_t>(p) * D + 4 * j;
      const S* g = buf2 + static_cast<int64_t>(p) * D + 4 * j;
      const S dot = qp[0] * g[0] + qp[1] * g[1] + qp[2] * g[2] + qp[3] * g[3];
      const S c = scale[static_cast<int64_t>(p) * J + j];
      S* out = grad + static_cast<int64_t>(p) * D + 4 * j;
      for (int e = 0; e < 4; ++e) out[e] = c * (g[e] - qp[e] * dot);
    }
  }
}

}  // namespace

void EvaluateFloat(const NdfNet& net, const float* params, const NdfOnePoseWeights* one_pose, int n,
                   const float* quats, float* f, float* grad, float* work) {
  Evaluate<float>(net, params, one_pose, n, quats, f, grad, work);
}

void EvaluateDouble(const NdfNet& net, const double* params, int n, const double* quats, double* f, double* grad,
                    double* work) {
  Evaluate<double>(net, params, nullptr, n, quats, f, grad, work);
}

}  // namespace bodyfit::internal::BODYFIT_NDF_NS

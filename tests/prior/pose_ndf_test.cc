// SPDX-License-Identifier: MIT
// The Pose-NDF network: against an independent direct evaluation (golden), its gradient against
// central differences, batch against single, flip invariance, every kernel against the others.
#include "bodyfit/prior/pose_ndf.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "bodyfit/core/error.h"
#include "bodyfit/prior/pose_ndf_io.h"
#include "bodyfit/prior/pose_projection.h"

namespace bodyfit {
namespace {

constexpr PoseNdfEvalOptions kDouble{PoseNdfPrecision::kDouble, PoseNdfIsa::kAuto};
constexpr PoseNdfEvalOptions kFloat{PoseNdfPrecision::kFloat, PoseNdfIsa::kAuto};

// A small network in the released layout (21 joints, 10/6 encoder), with a given activation.
PoseNdfArchitecture Small(const Activation& hidden, const Activation& output, bool official_parents = true) {
  PoseNdfArchitecture a = PoseNdfArchitecture::Official();
  if (!official_parents) a.parents = PoseNdfArchitecture::TrueTreeParents();
  a.encoder_activation = a.hidden_activation = hidden;
  a.output_activation = output;
  a.distance_layers = {48, 32, 16, 1};
  return a;
}

PoseNdfArchitecture SmallSoftplus() { return Small(Activation::Softplus(100, 20), Activation::Softplus(100, 20)); }
PoseNdfArchitecture SmallLeaky() { return Small(Activation::LeakyRelu(0.01), Activation::Relu(), false); }

// Random poses: unit quaternions with random signs; `near_identity` keeps them within ~0.05 rad.
std::vector<double> RandomPoses(int n, int joints, unsigned seed, bool near_identity = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> q(static_cast<size_t>(n) * 4 * joints);
  for (size_t j = 0; j < q.size() / 4; ++j) {
    double* p = &q[4 * j];
    if (near_identity) {
      p[0] = 1.0;
      for (int e = 1; e < 4; ++e) p[e] = 0.03 * normal(rng);
    } else {
      for (int e = 0; e < 4; ++e) p[e] = normal(rng);
    }
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    const double sign = rng() % 2 ? 1.0 : -1.0;
    for (int e = 0; e < 4; ++e) p[e] *= sign / r;
  }
  return q;
}

// PoseNdf::Random, with the last bias shifted so that the output unit is alive on random poses
// (at torch's initialisation it is often below its bend, where f and its gradient vanish).
PoseNdf AliveFrom(const PoseNdf& raw, uint64_t seed) {
  const PoseNdfArchitecture& a = raw.architecture();
  PoseNdfArchitecture linear = a;
  linear.output_activation = Activation::Identity();
  const PoseNdf probe(linear, raw.parameters());
  const int n = 64;
  const std::vector<double> q = RandomPoses(n, a.num_joints(), static_cast<unsigned>(seed) + 1000);
  std::vector<double> z(n);
  probe.EvaluateBatch(n, q.data(), z.data(), nullptr, kDouble);
  double shift = 0;
  if (a.output_activation.type == ActivationType::kSoftplus) {
    double mean = 0;
    for (double v : z) mean += v / n;
    shift = -mean + 2.0 / a.output_activation.beta;
  } else {
    shift = -*std::min_element(z.begin(), z.end()) + 0.05;
  }
  std::vector<float> params = raw.parameters();
  params.back() += static_cast<float>(shift);
  return PoseNdf(a, params);
}
PoseNdf Alive(const PoseNdfArchitecture& a, uint64_t seed) { return AliveFrom(PoseNdf::Random(a, seed), seed); }
// As Alive, with the hidden distance layers' weights 4 times torch's initial ones (the
// pre-activations then spread past the softplus bend, as in trained networks, and f varies more).
PoseNdf AliveSpread(const PoseNdfArchitecture& a, uint64_t seed) {
  std::vector<float> params = PoseNdf::Random(a, seed).parameters();
  const std::vector<PoseNdfTensor> tensors = PoseNdfTensorLayout(a);
  for (size_t t = 0; t + 2 < tensors.size(); ++t)
    if (tensors[t].name.rfind("distance.", 0) == 0 && tensors[t].shape.size() == 2)
      for (int64_t i = 0; i < tensors[t].size(); ++i) params[tensors[t].offset + i] *= 4.0f;
  return AliveFrom(PoseNdf(a, params), seed);
}

// ---- Independent reference: the paper's network written out with plain loops, in double. ----
double Act(const Activation& a, double x) {
  switch (a.type) {
    case ActivationType::kSoftplus:
      return a.beta * x > a.threshold ? x : std::log1p(std::exp(a.beta * x)) / a.beta;
    case ActivationType::kLeakyRelu:
      return x > 0 ? x : a.negative_slope * x;
    case ActivationType::kRelu:
      return x > 0 ? x : 0.0;
    case ActivationType::kIdentity:
      return x;
  }
  return 0;
}

// Units counted by Dense: all, and those far below their bend (softplus: beta z < -23, where the
// one-pose float path skips them; relu: z <= 0).
struct UnitCount {
  int64_t all = 0, off = 0;
};
UnitCount unit_count;

// y = act(W x + b) with W [out, in] row-major at `w`, b right after the weight's tensor.
std::vector<double> Dense(const std::vector<float>& p, int64_t& offset, const std::vector<double>& x, int out,
                          const Activation& act) {
  const int in = static_cast<int>(x.size());
  std::vector<double> y(out);
  const int64_t b = offset + static_cast<int64_t>(out) * in;
  for (int o = 0; o < out; ++o) {
    double s = p[b + o];
    for (int i = 0; i < in; ++i) s += static_cast<double>(p[offset + static_cast<int64_t>(o) * in + i]) * x[i];
    y[o] = Act(act, s);
    ++unit_count.all;
    if ((act.type == ActivationType::kSoftplus && act.beta * s < -23) || (act.type == ActivationType::kRelu && s <= 0))
      ++unit_count.off;
  }
  offset = b + out;
  return y;
}

double Reference(const PoseNdf& net, const double* quats) {
  const PoseNdfArchitecture& a = net.architecture();
  const std::vector<float>& p = net.parameters();
  int64_t offset = 0;
  std::vector<std::vector<double>> features(a.num_joints());
  for (int j = 0; j < a.num_joints(); ++j) {
    const double* q = quats + 4 * j;
    const double sign = q[0] < 0 ? -1.0 : 1.0;
    const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    std::vector<double> x = {sign * q[0] / r, sign * q[1] / r, sign * q[2] / r, sign * q[3] / r};
    if (a.parents[j] >= 0) x.insert(x.end(), features[a.parents[j]].begin(), features[a.parents[j]].end());
    for (int out : a.encoder_layers) x = Dense(p, offset, x, out, a.encoder_activation);
    features[j] = x;
  }
  std::vector<double> x;
  for (const auto& f : features) x.insert(x.end(), f.begin(), f.end());
  for (size_t l = 0; l < a.distance_layers.size(); ++l)
    x = Dense(p, offset, x, a.distance_layers[l],
              l + 1 < a.distance_layers.size() ? a.hidden_activation : a.output_activation);
  EXPECT_EQ(offset, static_cast<int64_t>(p.size()));
  return x[0];
}

TEST(PoseNdfArchitectureTest, OfficialLayoutAndParentTables) {
  const PoseNdfArchitecture a = PoseNdfArchitecture::Official();
  EXPECT_NO_THROW(a.Validate());
  EXPECT_EQ(a.num_parameters(), 1365565);
  EXPECT_EQ(a.input_size(), 84);
  EXPECT_EQ(PoseNdfArchitecture::OfficialParents(),
            (std::vector<int>{-1, -1, -1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19}));
  EXPECT_EQ(PoseNdfArchitecture::TrueTreeParents(),
            (std::vector<int>{-1, -1, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 8, 8, 11, 12, 13, 15, 16, 17, 18}));
  const std::vector<PoseNdfTensor> t = PoseNdfTensorLayout(a);
  EXPECT_EQ(t.front().name, "encoder.0.0.weight");
  EXPECT_EQ(t.front().shape, (std::vector<int>{10, 4}));
  EXPECT_EQ(t[4 * 3].shape, (std::vector<int>{10, 10}));  // joint 3 has a parent: 4 + 6 inputs
  EXPECT_EQ(t.back().name, "distance.6.bias");
}

TEST(PoseNdfArchitectureTest, InvalidArchitecturesAreRejected) {
  auto expect_bad = [](PoseNdfArchitecture a, const char* what) {
    try {
      a.Validate();
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("Pose-NDF architecture"), std::string::npos) << e.what();
    }
  };
  PoseNdfArchitecture a = SmallSoftplus();
  a.parents[3] = 3;
  expect_bad(a, "self parent");
  a = SmallSoftplus();
  a.parents.pop_back();
  expect_bad(a, "short parent table");
  a = SmallSoftplus();
  a.distance_layers.back() = 2;
  expect_bad(a, "two outputs");
  a = SmallSoftplus();
  a.joints[4] = 24;
  expect_bad(a, "joint 24");
  a = SmallSoftplus();
  a.joints[4] = a.joints[5];
  expect_bad(a, "duplicate joint");
  a = SmallSoftplus();
  a.hidden_activation.beta = 0;
  expect_bad(a, "beta 0");
}

TEST(PoseNdfTest, GoldenAgainstDirectReference) {
  const PoseNdfArchitecture archs[] = {SmallSoftplus(), SmallLeaky(),
                                       Small(Activation::Softplus(10, 20), Activation::Softplus(10, 20), false)};
  for (const PoseNdfArchitecture& a : archs) {
    const PoseNdf net = Alive(a, 42);
    const std::vector<double> q = RandomPoses(20, 21, 7);
    for (int p = 0; p < 20; ++p) {
      const double ref = Reference(net, &q[84 * p]);
      EXPECT_NEAR(net.Evaluate(&q[84 * p], nullptr, kDouble), ref, 1e-12 * (1 + std::abs(ref)));
      EXPECT_NEAR(net.Evaluate(&q[84 * p], nullptr, kFloat), ref, 2e-6 * (1 + std::abs(ref)));
    }
  }
  // The rest pose too.
  const PoseNdf net = Alive(SmallSoftplus(), 1);
  std::vector<double> identity(84, 0.0);
  for (int j = 0; j < 21; ++j) identity[4 * j] = 1.0;
  EXPECT_NEAR(net.Evaluate(identity.data(), nullptr, kDouble), Reference(net, identity.data()), 1e-14);
}

// Central differences of the double path on the raw input.
void ExpectGradientMatchesFiniteDifferences(const PoseNdf& net, const std::vector<double>& poses, double tol) {
  const int D = net.input_size();
  const int n = static_cast<int>(poses.size()) / D;
  for (int p = 0; p < n; ++p) {
    std::vector<double> q(poses.begin() + p * D, poses.begin() + (p + 1) * D), g(D);
    net.Evaluate(q.data(), g.data(), kDouble);
    double max_err = 0, max_g = 0;
    for (int i = 0; i < D; ++i) {
      const double h = 1e-6, q0 = q[i];
      q[i] = q0 + h;
      const double fp = net.Evaluate(q.data(), nullptr, kDouble);
      q[i] = q0 - h;
      const double fm = net.Evaluate(q.data(), nullptr, kDouble);
      q[i] = q0;
      max_err = std::max(max_err, std::abs((fp - fm) / (2 * h) - g[i]));
      max_g = std::max(max_g, std::abs(g[i]));
    }
    EXPECT_GT(max_g, 0.0);
    EXPECT_LT(max_err, tol * max_g) << "pose " << p << ", max |g| " << max_g;
  }
}

TEST(PoseNdfTest, GradientMatchesCentralDifferences) {
  for (const PoseNdfArchitecture& a : {SmallSoftplus(), SmallLeaky()}) {
    // Smaller weights keep the softplus(beta = 100) units near their bend, where it matters.
    const PoseNdf net = Alive(a, 3);
    ExpectGradientMatchesFiniteDifferences(net, RandomPoses(4, 21, 11), 1e-5);
    ExpectGradientMatchesFiniteDifferences(net, RandomPoses(4, 21, 12, /*near_identity=*/true), 1e-5);
  }
}

TEST(PoseNdfTest, GradientOfTheOfficialArchitecture) {
  const PoseNdf net = Alive(PoseNdfArchitecture::Official(), 5);
  const std::vector<double> q = RandomPoses(1, 21, 13);
  std::vector<double> g(84), gf(84), x = q;
  net.Evaluate(q.data(), g.data(), kDouble);
  net.Evaluate(q.data(), gf.data(), kFloat);
  double gmax = 0;
  for (double v : g) gmax = std::max(gmax, std::abs(v));
  for (int i = 0; i < 84; i += 7) {
    const double h = 1e-6;
    x[i] = q[i] + h;
    const double fp = net.Evaluate(x.data(), nullptr, kDouble);
    x[i] = q[i] - h;
    const double fm = net.Evaluate(x.data(), nullptr, kDouble);
    x[i] = q[i];
    EXPECT_NEAR((fp - fm) / (2 * h), g[i], 1e-5 * gmax) << i;
  }
  for (int i = 0; i < 84; ++i) EXPECT_NEAR(gf[i], g[i], 1e-4 * gmax) << i;
}

TEST(PoseNdfTest, GradientIsTangentToEachJointQuaternion) {
  const PoseNdf net = Alive(SmallSoftplus(), 4);
  const std::vector<double> q = RandomPoses(1, 21, 14);
  std::vector<double> g(84);
  net.Evaluate(q.data(), g.data(), kDouble);
  for (int j = 0; j < 21; ++j) {
    double dot = 0;
    for (int e = 0; e < 4; ++e) dot += q[4 * j + e] * g[4 * j + e];
    EXPECT_NEAR(dot, 0.0, 1e-12);
  }
}

TEST(PoseNdfTest, BatchEqualsSingle) {
  for (const PoseNdfArchitecture& a : {SmallSoftplus(), SmallLeaky()}) {
    const PoseNdf net = Alive(a, 8);
    const int n = 37;
    const std::vector<double> q = RandomPoses(n, 21, 15);
    for (const PoseNdfEvalOptions& o : {kDouble, kFloat}) {
      std::vector<double> f(n), g(n * 84), g1(84);
      net.EvaluateBatch(n, q.data(), f.data(), g.data(), o);
      const double tol = o.precision == PoseNdfPrecision::kDouble ? 1e-12 : 2e-6;
      for (int p = 0; p < n; ++p) {
        const double f1 = net.Evaluate(&q[84 * p], g1.data(), o);
        EXPECT_NEAR(f[p], f1, tol * (1 + std::abs(f1)));
        double gmax = 0;
        for (double v : g1) gmax = std::max(gmax, std::abs(v));
        for (int i = 0; i < 84; ++i) EXPECT_NEAR(g[84 * p + i], g1[i], tol * (1 + gmax));
      }
      // Values only (no gradient) are the same too.
      std::vector<double> f_only(n);
      net.EvaluateBatch(n, q.data(), f_only.data(), nullptr, o);
      for (int p = 0; p < n; ++p) EXPECT_EQ(f_only[p], f[p]);
    }
  }
}

TEST(PoseNdfTest, BatchLargerThanOneChunk) {
  const PoseNdf net = Alive(SmallLeaky(), 9);
  const int n = 1100;  // three kernel calls of at most 512 poses
  const std::vector<double> q = RandomPoses(n, 21, 16);
  std::vector<double> f(n), g(n * 84), g1(84);
  net.EvaluateBatch(n, q.data(), f.data(), g.data(), kDouble);
  for (int p : {0, 511, 512, 1023, 1024, 1099}) {
    EXPECT_NEAR(f[p], net.Evaluate(&q[84 * p], g1.data(), kDouble), 1e-12);
    EXPECT_NEAR(g[84 * p + 5], g1[5], 1e-12);
  }
}

TEST(PoseNdfTest, FlipAndScaleInvariancePerJoint) {
  const PoseNdf net = Alive(SmallSoftplus(), 10);
  std::vector<double> q = RandomPoses(1, 21, 17);
  std::vector<double> g0(84), g1(84);
  const double f0 = net.Evaluate(q.data(), g0.data(), kDouble);
  for (int j = 0; j < 21; ++j) {
    std::vector<double> x = q;
    for (int e = 0; e < 4; ++e) x[4 * j + e] = -x[4 * j + e];
    EXPECT_EQ(net.Evaluate(x.data(), g1.data(), kDouble), f0) << "joint " << j;
    // f(-q) = f(q) for all q near: the gradient flips with the quaternion.
    for (int e = 0; e < 4; ++e) EXPECT_NEAR(g1[4 * j + e], -g0[4 * j + e], 1e-12);
    for (int e = 0; e < 4; ++e) x[4 * j + e] *= 2.5;
    EXPECT_NEAR(net.Evaluate(x.data(), nullptr, kDouble), f0, 1e-13);
  }
  // Norms far outside float's range still work on the float path (it normalises in double).
  const double f_float = net.Evaluate(q.data(), g0.data(), kFloat);
  for (double scale : {1e-30, 1e30}) {
    std::vector<double> x = q;
    for (int e = 0; e < 4; ++e) x[4 * 7 + e] *= scale;
    EXPECT_EQ(net.Evaluate(x.data(), g1.data(), kFloat), f_float) << scale;
    for (int e = 0; e < 4; ++e) EXPECT_NEAR(g1[4 * 7 + e] * scale, g0[4 * 7 + e], 1e-6 * std::abs(g0[4 * 7 + e]) + 1e-12);
  }
}

TEST(PoseNdfTest, EveryKernelAgrees) {
  const PoseNdf net = Alive(Small(Activation::Softplus(100, 20), Activation::Softplus(100, 20)), 18);
  const int n = 9;
  const std::vector<double> q = RandomPoses(n, 21, 18);
  std::vector<double> f_ref(n), g_ref(n * 84);
  net.EvaluateBatch(n, q.data(), f_ref.data(), g_ref.data(), {PoseNdfPrecision::kDouble, PoseNdfIsa::kGeneric});
  for (PoseNdfIsa isa : {PoseNdfIsa::kGeneric, PoseNdfIsa::kAvx2, PoseNdfIsa::kAvx512}) {
    for (PoseNdfPrecision prec : {PoseNdfPrecision::kDouble, PoseNdfPrecision::kFloat}) {
      const double tol = prec == PoseNdfPrecision::kDouble ? 1e-12 : 1e-5;
      for (int batch : {1, n}) {
        std::vector<double> f(n), g(n * 84);
        for (int p = 0; p < n; p += batch)
          net.EvaluateBatch(batch, &q[84 * p], &f[p], &g[84 * p], {prec, isa});
        for (int p = 0; p < n; ++p) EXPECT_NEAR(f[p], f_ref[p], tol) << PoseNdfIsaName(isa);
        for (int i = 0; i < n * 84; ++i) EXPECT_NEAR(g[i], g_ref[i], tol * 10) << PoseNdfIsaName(isa);
      }
    }
  }
  const std::string best = PoseNdfIsaName();
  EXPECT_TRUE(best == "generic" || best == "avx2" || best == "avx512") << best;
}

TEST(PoseNdfTest, ConcurrentEvaluationFromTwoThreads) {
  const PoseNdf net = Alive(SmallSoftplus(), 19);
  const std::vector<double> q = RandomPoses(64, 21, 19);
  std::vector<double> expected(64);
  net.EvaluateBatch(64, q.data(), expected.data(), nullptr, kFloat);
  auto work = [&](std::vector<double>* out) {
    std::vector<double> g(84);
    for (int rep = 0; rep < 20; ++rep)
      for (int p = 0; p < 64; ++p) (*out)[p] = net.Evaluate(&q[84 * p], g.data(), kFloat);
  };
  std::vector<double> a(64), b(64);
  std::thread t1(work, &a), t2(work, &b);
  t1.join();
  t2.join();
  for (int p = 0; p < 64; ++p) {
    EXPECT_NEAR(a[p], expected[p], 2e-6);
    EXPECT_EQ(a[p], b[p]);
  }
}

TEST(PoseNdfTest, ExplicitWorkspaceGivesTheSameValues) {
  const PoseNdf net = Alive(SmallLeaky(), 20);
  const std::vector<double> q = RandomPoses(3, 21, 20);
  PoseNdfWorkspace ws;
  for (int p = 0; p < 3; ++p)
    EXPECT_EQ(net.Evaluate(&q[84 * p], nullptr, kFloat, &ws), net.Evaluate(&q[84 * p], nullptr, kFloat));
}

TEST(PoseNdfTest, BadInputsThrow) {
  const PoseNdf net = Alive(SmallLeaky(), 21);
  std::vector<double> q = RandomPoses(1, 21, 21);
  for (int e = 0; e < 4; ++e) q[4 * 5 + e] = 0.0;
  EXPECT_THROW(net.Evaluate(q.data(), nullptr), Error);
  q = RandomPoses(1, 21, 21);
  q[7] = std::nan("");
  EXPECT_THROW(net.Evaluate(q.data(), nullptr), Error);
  std::vector<float> params = net.parameters();
  params[100] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(PoseNdf(net.architecture(), params), Error);
  params.pop_back();
  EXPECT_THROW(PoseNdf(net.architecture(), params), Error);
}

// One float pose runs the distance net over the inputs that are on (pose_ndf_kernels.h,
// kNdfSkipBelow): on the official architecture, with a third of its units or more off, it agrees with
// the double evaluation as closely as the float matrix products do (f within 2e-6 (1 + |f|), as
// GoldenAgainstDirectReference; df/dq within 1e-4 max |df/dq|, as GradientOfTheOfficialArchitecture),
// and with the float batch path to the same tolerances.
TEST(PoseNdfTest, OneFloatPoseSkipsOffUnitsWithinFloatRounding) {
  for (const Activation& act : {Activation::Softplus(100, 20), Activation::Relu()}) {
    PoseNdfArchitecture a = PoseNdfArchitecture::Official();
    a.hidden_activation = act;
    // Softplus: hidden weights 4 times torch's initial ones, so that pre-activations spread past
    // the bend (|z| > 0.22) as in trained networks; at the initial scale few units are off. Relu
    // units are off (exactly zero) half the time at any scale.
    const PoseNdf net = act.type == ActivationType::kSoftplus ? AliveSpread(a, 31) : Alive(a, 31);
    const int n = 12;
    const std::vector<double> q = RandomPoses(n, 21, 32);
    std::vector<double> f_batch(n), g_batch(n * 84);
    net.EvaluateBatch(n, q.data(), f_batch.data(), g_batch.data(), kFloat);
    unit_count = {};
    int compared = 0;
    for (int p = 0; p < n; ++p) {
      std::vector<double> g(84), g_ref(84);
      const double f = net.Evaluate(&q[84 * p], g.data(), kFloat);
      const double f_ref = net.Evaluate(&q[84 * p], g_ref.data(), kDouble);
      EXPECT_NEAR(f, f_ref, 2e-6 * (1 + std::abs(f_ref))) << act.ToString() << " pose " << p;
      EXPECT_NEAR(f, f_batch[p], 2e-6 * (1 + std::abs(f_ref))) << act.ToString() << " pose " << p;
      EXPECT_NEAR(Reference(net, &q[84 * p]), f_ref, 1e-12 * (1 + std::abs(f_ref)));
      double gmax = 0;
      for (double v : g_ref) gmax = std::max(gmax, std::abs(v));
      // A pose where the output unit itself is far below its bend has a vanishing gradient whose
      // float value carries no digits (exp of a rounded argument): only the value is compared.
      if (gmax < 1e-6) continue;
      ++compared;
      for (int i = 0; i < 84; ++i) {
        EXPECT_NEAR(g[i], g_ref[i], 1e-4 * gmax) << act.ToString() << " pose " << p << " input " << i;
        EXPECT_NEAR(g[i], g_batch[84 * p + i], 1e-4 * gmax) << act.ToString() << " pose " << p << " input " << i;
      }
    }
    std::printf("%s: %.0f%% of the units off\n", act.ToString().c_str(), 100.0 * unit_count.off / unit_count.all);
    EXPECT_GT(unit_count.off, unit_count.all / 3) << act.ToString();
    EXPECT_GE(compared, n / 2) << act.ToString();
  }
}

// ---- The low-precision modes (kHalfWeights, kInt8Weights). ----

// `net` with its distance-net weights rounded as `precision` rounds them, written out here
// independently: binary16 per weight, or per input j of a layer (a column of W [out, in]) the
// scale s = max_o |W[o, j]| / 127 in float and W[o, j] <- s round(W[o, j] / s).
PoseNdf RoundedAs(const PoseNdf& net, PoseNdfPrecision precision) {
  std::vector<float> p = net.parameters();
  for (const PoseNdfTensor& t : PoseNdfTensorLayout(net.architecture())) {
    if (t.name.rfind("distance.", 0) != 0 || t.shape.size() != 2) continue;
    const int out = t.shape[0], in = t.shape[1];
    auto w = [&](int o, int j) -> float& { return p[t.offset + static_cast<int64_t>(o) * in + j]; };
    for (int j = 0; j < in; ++j) {
      double amax = 0;
      for (int o = 0; o < out; ++o) amax = std::max(amax, std::abs(static_cast<double>(w(o, j))));
      const float s = static_cast<float>(amax / 127);
      for (int o = 0; o < out; ++o) {
        if (precision == PoseNdfPrecision::kHalfWeights) w(o, j) = static_cast<float>(Eigen::half(w(o, j)));
        if (precision == PoseNdfPrecision::kInt8Weights) w(o, j) = s > 0 ? s * std::nearbyint(w(o, j) / s) : 0.0f;
      }
    }
  }
  return PoseNdf(net.architecture(), p);
}

struct LowPrecision {
  PoseNdfPrecision precision;
  const char* name;
  double f_bound;  // |f - f_float| <= f_bound (1 + |f_float|)
  double g_bound;  // |df/dq - df/dq_float| <= g_bound max |df/dq|
};
// Half: each weight moves by at most 2^-12 of itself; int8: by at most max |row| / 254, about
// 1/80 of a typical (uniform) weight. On this test's network the worst measured (printed) are
// 1.9e-6 / 1.2e-3 (half) and 2.3e-5 / 2.1e-2 (int8); the bounds leave a factor of 2-4.
const LowPrecision kLowPrecisions[] = {{PoseNdfPrecision::kHalfWeights, "half", 1e-5, 5e-3},
                                       {PoseNdfPrecision::kInt8Weights, "int8", 1e-4, 5e-2}};

// The one-pose path of each mode computes, to float rounding, the network with its weights
// rounded (evaluated here in double), and stays within the mode's bound of the float network. A
// batch gives what single calls give, exactly (it runs pose by pose); the generic kernel (a CPU
// without F16C) ignores the request and gives the float results, exactly.
TEST(PoseNdfTest, LowPrecisionIsTheNetworkWithRoundedWeights) {
  const PoseNdf net = Alive(PoseNdfArchitecture::Official(), 41);
  const bool has_f16c = PoseNdfIsaName() != "generic";
  for (const LowPrecision& mode : kLowPrecisions) {
    const PoseNdf rounded = RoundedAs(net, mode.precision);
    const PoseNdfEvalOptions low{mode.precision, PoseNdfIsa::kAuto};
    const int n = 8;
    const std::vector<double> q = RandomPoses(n, 21, 42);
    std::vector<double> f_single(n), g_single(n * 84);
    double worst_f = 0, worst_g = 0;
    for (int p = 0; p < n; ++p) {
      std::vector<double> g(84), g_rounded(84), g_float(84);
      const double f = net.Evaluate(&q[84 * p], g.data(), low);
      const double f_float = net.Evaluate(&q[84 * p], g_float.data(), kFloat);
      const double f_rounded = has_f16c ? rounded.Evaluate(&q[84 * p], g_rounded.data(), kDouble) : f_float;
      if (!has_f16c) g_rounded = g_float;
      f_single[p] = f;
      std::copy(g.begin(), g.end(), g_single.begin() + 84 * p);
      EXPECT_NEAR(f, f_rounded, 2e-6 * (1 + std::abs(f_rounded))) << mode.name << " pose " << p;
      EXPECT_NEAR(f, f_float, mode.f_bound * (1 + std::abs(f_float))) << mode.name << " pose " << p;
      double gmax = 0;
      for (double v : g_rounded) gmax = std::max(gmax, std::abs(v));
      ASSERT_GT(gmax, 0.0);
      for (int i = 0; i < 84; ++i) {
        EXPECT_NEAR(g[i], g_rounded[i], 1e-4 * gmax) << mode.name << " pose " << p << " input " << i;
        EXPECT_NEAR(g[i], g_float[i], mode.g_bound * gmax) << mode.name << " pose " << p << " input " << i;
        worst_g = std::max(worst_g, std::abs(g[i] - g_float[i]) / gmax);
      }
      worst_f = std::max(worst_f, std::abs(f - f_float) / (1 + std::abs(f_float)));
    }
    std::printf("%s weights against float: |df| / (1 + |f|) <= %.2g, |d grad| / max |grad| <= %.2g\n", mode.name,
                worst_f, worst_g);
    std::vector<double> fb(n), gb(n * 84);
    net.EvaluateBatch(n, q.data(), fb.data(), gb.data(), low);
    for (int p = 0; p < n; ++p) EXPECT_EQ(fb[p], f_single[p]) << mode.name << " pose " << p;
    for (int i = 0; i < n * 84; ++i) EXPECT_EQ(gb[i], g_single[i]) << mode.name << " value " << i;
    const PoseNdfEvalOptions generic{PoseNdfPrecision::kFloat, PoseNdfIsa::kGeneric};
    const PoseNdfEvalOptions generic_low{mode.precision, PoseNdfIsa::kGeneric};
    EXPECT_EQ(net.Evaluate(q.data(), nullptr, generic_low), net.Evaluate(q.data(), nullptr, generic)) << mode.name;
    std::vector<double> fg(n), fg_low(n);
    net.EvaluateBatch(n, q.data(), fg.data(), nullptr, generic);
    net.EvaluateBatch(n, q.data(), fg_low.data(), nullptr, generic_low);
    for (int p = 0; p < n; ++p) EXPECT_EQ(fg_low[p], fg[p]) << mode.name << " pose " << p;
  }
}

// The gradient of each mode is the gradient of that mode's own value (what a fit sees): it
// matches central differences of the mode's f to the float noise of those differences, and for
// int8 (whose gradient moves by more than that noise) clearly better than the float gradient does
// (measured: 0.8 % of max |grad| against 6-9 %).
TEST(PoseNdfTest, LowPrecisionGradientIsTheGradientOfItsValue) {
  if (PoseNdfIsaName() == "generic") GTEST_SKIP() << "no F16C: the low-precision modes run float";
  const PoseNdf net = AliveSpread(PoseNdfArchitecture::Official(), 43);
  for (const LowPrecision& mode : kLowPrecisions) {
    const PoseNdfEvalOptions low{mode.precision, PoseNdfIsa::kAuto};
    for (bool near_identity : {false, true}) {
      const std::vector<double> q = RandomPoses(1, 21, 44, near_identity);
      std::vector<double> g(84), g_float(84), x = q;
      net.Evaluate(q.data(), g.data(), low);
      net.Evaluate(q.data(), g_float.data(), kFloat);
      double gmax = 0, err = 0, err_float = 0;
      for (double v : g) gmax = std::max(gmax, std::abs(v));
      ASSERT_GT(gmax, 0.0);
      for (int i = 0; i < 84; ++i) {
        // f is computed in float: its rounding over 2h is about 0.5 % of max |grad| at h = 3e-4
        // (measured; 2 % at 1e-4), and larger steps cross the flip of a joint with w near 0.
        const double h = 3e-4;
        x[i] = q[i] + h;
        const double fp = net.Evaluate(x.data(), nullptr, low);
        x[i] = q[i] - h;
        const double fm = net.Evaluate(x.data(), nullptr, low);
        x[i] = q[i];
        const double fd = (fp - fm) / (2 * h);
        err = std::max(err, std::abs(fd - g[i]));
        err_float = std::max(err_float, std::abs(fd - g_float[i]));
      }
      std::printf("%s%s: |central difference - grad| / max |grad| %.2g (the float gradient: %.2g)\n", mode.name,
                  near_identity ? ", near identity" : "", err / gmax, err_float / gmax);
      EXPECT_LT(err, 2e-2 * gmax) << mode.name;
      if (mode.precision == PoseNdfPrecision::kInt8Weights) {
        EXPECT_LT(err, 0.5 * err_float) << mode.name;
      }
    }
  }
}

// What the modes change on the shipped network (assets/prior/posendf_default.bpn) and on an
// official-size random one (AliveSpread: f varies), on random poses (uniform rotations) and near
// the manifold (those poses after 10 float projection steps), and how far apart 10 projection
// steps in the mode and in float end (the fit's projection residual points there), with double
// against float beside them (float's own rounding: the noise a mode is compared with). Printed
// for the README ("The pose prior: Pose-NDF"); the bounds are the worst measured times about two.
TEST(PoseNdfTest, LowPrecisionOnTheShippedAndAnOfficialSizeNetwork) {
  if (PoseNdfIsaName() == "generic") GTEST_SKIP() << "no F16C: the low-precision modes run float";
  struct Bounds {
    double f, g, angle_deg;  // |df| / (1 + |f|), |d grad| / max |grad|, end of the projection
  };
  struct Net {
    const char* name;
    PoseNdf net;
    Bounds bounds[3];  // double, half, int8 against float
  };
  const Net nets[] = {
      {"shipped",
       ReadPoseNdf(BODYFIT_ASSETS_DIR "/prior/posendf_default.bpn"),
       {{1e-6, 1e-3, 10}, {3e-4, 0.1, 20}, {3e-3, 1.5, 35}}},
      {"official-size", AliveSpread(PoseNdfArchitecture::Official(), 1), {{2e-6, 3e-4, 0.01}, {2e-3, 0.2, 2}, {4e-2, 8, 25}}}};
  const char* names[3] = {"double", "half", "int8"};
  const PoseNdfPrecision precisions[3] = {PoseNdfPrecision::kDouble, PoseNdfPrecision::kHalfWeights,
                                          PoseNdfPrecision::kInt8Weights};
  for (const Net& n : nets) {
    const int count = 64, D = n.net.input_size();
    const std::vector<double> random = RandomNdfInputs(n.net.architecture(), count, 51, 0.0);
    std::vector<double> near = random;
    ProjectionOptions project;
    project.max_steps = 10;
    ProjectPoses(n.net, count, near.data(), project);
    for (int kind = 0; kind < 2; ++kind) {
      const std::vector<double>& poses = kind == 0 ? random : near;
      ProjectionOptions steps;
      steps.max_steps = 10;
      steps.tolerance = 0;  // all 10 steps
      std::vector<double> target_float = poses;
      ProjectPoses(n.net, count, target_float.data(), steps);
      double f_sum = 0;
      for (int p = 0; p < count; ++p) f_sum += n.net.Evaluate(&poses[static_cast<int64_t>(p) * D], nullptr, kFloat);
      for (int m = 0; m < 3; ++m) {
        const PoseNdfEvalOptions mode{precisions[m], PoseNdfIsa::kAuto};
        double worst_f = 0, worst_g = 0, worst_angle = 0;
        std::vector<double> target = poses;
        steps.eval = mode;
        ProjectPoses(n.net, count, target.data(), steps);
        for (int p = 0; p < count; ++p) {
          std::vector<double> g(D), g_float(D);
          const double* q = &poses[static_cast<int64_t>(p) * D];
          const double f = n.net.Evaluate(q, g.data(), mode);
          const double f_float = n.net.Evaluate(q, g_float.data(), kFloat);
          double gmax = 0, dg = 0;
          for (int i = 0; i < D; ++i) {
            gmax = std::max(gmax, std::abs(g_float[i]));
            dg = std::max(dg, std::abs(g[i] - g_float[i]));
          }
          worst_f = std::max(worst_f, std::abs(f - f_float) / (1 + std::abs(f_float)));
          if (gmax > 0) worst_g = std::max(worst_g, dg / gmax);
          for (int j = 0; j < D / 4; ++j) {
            const double* a = &target_float[static_cast<int64_t>(p) * D + 4 * j];
            const double* b = &target[static_cast<int64_t>(p) * D + 4 * j];
            const double dot = std::min(1.0, std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]));
            worst_angle = std::max(worst_angle, 2 * std::acos(dot) * 180 / M_PI);
          }
        }
        std::printf("%s net, %s poses (mean f %.3g), %s against float: |df| / (1 + |f|) <= %.2g, "
                    "|d grad| / max |grad| <= %.2g, 10 projection steps end within %.3g deg per joint\n",
                    n.name, kind == 0 ? "random" : "near-manifold", f_sum / count, names[m], worst_f, worst_g,
                    worst_angle);
        EXPECT_LT(worst_f, n.bounds[m].f) << n.name << " " << names[m];
        EXPECT_LT(worst_g, n.bounds[m].g) << n.name << " " << names[m];
        EXPECT_LT(worst_angle, n.bounds[m].angle_deg) << n.name << " " << names[m];
      }
    }
  }
}

TEST(PoseNdfTest, DifferentJointSetsAndLayerSizes) {
  // Fewer joints, three encoder layers: the same code path.
  PoseNdfArchitecture a;
  a.joints = {1, 2, 4, 5};
  a.parents = {-1, -1, 0, 1};
  a.encoder_layers = {7, 5, 3};
  a.encoder_activation = Activation::Softplus(5, 20);
  a.distance_layers = {9, 1};
  a.hidden_activation = Activation::LeakyRelu(0.2);
  a.output_activation = Activation::Softplus(5, 20);
  const PoseNdf net = Alive(a, 22);
  const std::vector<double> q = RandomPoses(3, 4, 22);
  for (int p = 0; p < 3; ++p) EXPECT_NEAR(net.Evaluate(&q[16 * p], nullptr, kDouble), Reference(net, &q[16 * p]), 1e-12);
  ExpectGradientMatchesFiniteDifferences(net, q, 1e-6);
}

}  // namespace
}  // namespace bodyfit

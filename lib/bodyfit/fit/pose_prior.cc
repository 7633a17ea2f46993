// SPDX-License-Identifier: MIT
#include "bodyfit/fit/pose_prior.h"

#include <cmath>

#include "bodyfit/core/error.h"
#include "bodyfit/fit/cost_functions/pose_l2_prior.h"

namespace bodyfit {

void L2PosePrior::AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                                    std::vector<ceres::ResidualBlockId>* ids) const {
  ids->push_back(problem->AddResidualBlock(PoseL2PriorCostFunctor::Create(weight), nullptr, body_pose));
}

SumPosePrior::SumPosePrior(std::vector<Member> members, std::string name)
    : members_(std::move(members)), name_(std::move(name)) {
  BODYFIT_CHECK(!members_.empty()) << "SumPosePrior: no members";
  for (const Member& m : members_) {
    BODYFIT_CHECK(m.prior != nullptr) << "SumPosePrior: null member";
    BODYFIT_CHECK(std::isfinite(m.scale) && m.scale >= 0) << "SumPosePrior: scale must be >= 0";
  }
}

void SumPosePrior::AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                                     std::vector<ceres::ResidualBlockId>* ids) const {
  for (const Member& m : members_)
    if (m.scale > 0) m.prior->AddResidualBlocks(problem, body_pose, m.scale * weight, ids);
}

std::vector<std::vector<double>> SumPosePrior::StartPoses() const {
  std::vector<std::vector<double>> out;
  for (const Member& m : members_)
    for (std::vector<double>& p : m.prior->StartPoses()) out.push_back(std::move(p));
  return out;
}

}  // namespace bodyfit

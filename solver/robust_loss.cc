#include "solver/robust_loss.h"

#include <algorithm>
#include <cmath>

#include "solver/enum_names.h"
#include "solver/select_nth.h"

namespace ironfit {
namespace {

// Robust loss scale per robust standard deviation: the usual 95 %-efficiency constants.
constexpr double kCauchyScale = 2.3849;
constexpr double kHuberScale = 1.345;
// Median absolute deviation to standard deviation for Gaussian residuals.
constexpr double kMadToSigma = 1.4826;

// The default first: the name of a value outside the table.
constexpr EnumName<RobustLoss> kRobustLossNames[] = {
    {RobustLoss::kCauchy, "cauchy"}, {RobustLoss::kNone, "none"}, {RobustLoss::kHuber, "huber"}};

}  // namespace

std::string RobustLossName(RobustLoss loss) { return NameOf(kRobustLossNames, loss); }

bool ParseRobustLoss(const std::string& name, RobustLoss* loss) {
  return ValueOf(kRobustLossNames, name, loss);
}

std::unique_ptr<ChunkLoss> MakeLoss(RobustLoss loss, double sigma) {
  switch (loss) {
    case RobustLoss::kCauchy:
      return std::make_unique<CauchyChunkLoss>(kCauchyScale * sigma);
    case RobustLoss::kHuber:
      return std::make_unique<HuberChunkLoss>(kHuberScale * sigma);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// Residuals of a fit of p parameters are smaller than the noise by about sqrt((N − p)/N),
// which at N = 20 would make a 5σ threshold a 3.7σ one; the factor dof undoes that.
double RobustSigma(std::vector<double> r, int parameters) {
  const auto middle = r.begin() + r.size() / 2;
  SelectNth(r.begin(), middle, r.end());
  const double median = *middle;
  return RobustSigmaAbout(median, std::move(r), parameters);
}

double RobustSigmaAbout(double median, std::vector<double> r, int parameters) {
  const double n = static_cast<double>(r.size());
  const double dof = n > parameters ? std::sqrt(n / (n - parameters)) : 1.0;
  for (double& x : r) x = std::abs(x - median);
  const auto middle = r.begin() + r.size() / 2;
  SelectNth(r.begin(), middle, r.end());
  return kMadToSigma * *middle * dof;
}

}  // namespace ironfit

// The robust losses of the fit's robust stage (--loss), and the noise scale they are set by.
//
// A robust loss ρ weighs a residual beyond its scale less than its square would, so that a
// spike cannot pull the ellipsoid; its scale is a fixed multiple of the residuals' robust
// standard deviation, the multiple that gives 95 % of least squares' efficiency under Gaussian
// noise.
#ifndef IRONFIT_SOLVER_ROBUST_LOSS_H_
#define IRONFIT_SOLVER_ROBUST_LOSS_H_

#include <memory>
#include <string>
#include <vector>

#include "solver/chunk_loss.h"

namespace ironfit {

enum class RobustLoss { kNone, kCauchy, kHuber };

// "none", "cauchy", "huber".
std::string RobustLossName(RobustLoss loss);
bool ParseRobustLoss(const std::string& name, RobustLoss* loss);

// The loss (chunk_loss.h) for a robust standard deviation sigma; null for kNone (plain least
// squares).
std::unique_ptr<ChunkLoss> MakeLoss(RobustLoss loss, double sigma);

// 1.4826 · median |r − median r| of the residuals of a fit of `parameters` parameters, a
// standard deviation that outliers do not move, corrected for the fit's degrees of freedom.
double RobustSigma(std::vector<double> residuals, int parameters);
// The same for residuals whose median (the element of rank size/2) is already known.
double RobustSigmaAbout(double median, std::vector<double> residuals, int parameters);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ROBUST_LOSS_H_

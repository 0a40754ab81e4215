// An independent MSRCR of the IPOL definition (Petro, Sbert, Morel 2014) for fidelity checks: double
// precision throughout, exact Gaussian convolution in the frequency domain (cv::dft in double over the
// reflect-101 periodic extension, the same border rule as aquavis), a sort-based simplest colour balance.
#pragma once
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/msrcr_params.hpp"

namespace aquavis::test {

// Exact Gaussian blur of a w x h plane, reflect-101 borders.
std::vector<double> exact_gaussian(const std::vector<double>& plane, int w, int h, double sigma);
HostImage exact_msrcr(const MsrcrParams& params, ConstImageView input);

}  // namespace aquavis::test

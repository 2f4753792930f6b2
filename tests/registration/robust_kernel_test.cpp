// Robust kernels: w(r) = rho'(r) / r for each, their known values, and the factory.
#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal {
namespace {

class KernelTest : public ::testing::TestWithParam<std::string> {};

TEST_P(KernelTest, WeightIsTheDerivativeOfRhoOverR) {
  const auto kernel = make_robust_kernel(GetParam());
  ASSERT_NE(kernel, nullptr);
  const double c = 0.02;
  for (double r : {1e-4, 0.005, 0.019, 0.021, 0.05, 0.3}) {
    const double h = 1e-8;
    const double derivative = (kernel->rho(r + h, c) - kernel->rho(r - h, c)) / (2 * h);
    EXPECT_NEAR(kernel->weight(r, c), derivative / r, 1e-5) << GetParam() << " r = " << r;
    EXPECT_GE(kernel->weight(r, c), 0.0);
    EXPECT_LE(kernel->weight(r, c), 1.0);
    EXPECT_EQ(kernel->weight(-r, c), kernel->weight(r, c));  // even
  }
  // Near zero every kernel is least squares: rho ~ r^2 / 2, w ~ 1.
  EXPECT_NEAR(kernel->weight(1e-9, c), 1.0, 1e-9);
  EXPECT_NEAR(kernel->rho(1e-4, c), 0.5e-8, 1e-12);
  // The batch call agrees with the single one.
  const double rs[3] = {0.001, 0.02, 0.2};
  double ws[3];
  kernel->weights(rs, 3, c, ws);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(ws[k], kernel->weight(rs[k], c));
}

INSTANTIATE_TEST_SUITE_P(AllKernels, KernelTest, ::testing::Values("huber", "cauchy", "tukey", "geman_mcclure"));

TEST(RobustKernel, KnownValues) {
  const double c = 1.0;
  EXPECT_DOUBLE_EQ(HuberKernel().weight(2.0, c), 0.5);
  EXPECT_DOUBLE_EQ(HuberKernel().rho(2.0, c), 1.5);
  EXPECT_DOUBLE_EQ(CauchyKernel().weight(1.0, c), 0.5);
  EXPECT_DOUBLE_EQ(TukeyKernel().weight(1.5, c), 0.0);  // redescending: no influence beyond c
  EXPECT_DOUBLE_EQ(TukeyKernel().rho(1.5, c), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(GemanMcClureKernel().weight(1.0, c), 0.25);
}

TEST(RobustKernel, FactoryNames) {
  EXPECT_EQ(make_robust_kernel(""), nullptr);
  EXPECT_EQ(make_robust_kernel("none"), nullptr);
  EXPECT_EQ(make_robust_kernel("gm")->name(), "geman_mcclure");
  EXPECT_THROW(make_robust_kernel("welsch"), Error);
}

}  // namespace
}  // namespace recal

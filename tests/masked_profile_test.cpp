// The branch-free profiles the vectorised lane loops use (ray_math.h) equal the branching
// ones (field_kernels.h) for every kernel, inside the support, at its edge and outside.
#include <cmath>

#include "core/ray_math_cpu.h"
#include "test_support.h"

namespace bc::test {
namespace {

template <typename Real, typename Masked, typename Value, typename Slope>
void expect_same_profiles(Masked masked, Value value, Slope slope, double tolerance)
{
  for (int kernel = BC_KERNEL_POLY6; kernel <= BC_KERNEL_BLINN; ++kernel) {
    RenderParams p{};
    p.kernel_family = kernel;
    p.sharpness = 4;
    p.blinn_floor = static_cast<float>(std::exp(-4.0));
    for (int i = 0; i <= 2000; ++i) {
      Real q = static_cast<Real>(i) / 1000;  // 0 .. 2: centre, the cubic's sigma = 1 knot, edge, outside
      Real k = -1, dk = -1;
      masked(&p, q, &k, &dk);
      SCOPED_TRACE(testing::Message() << kernel_name(kernel) << " q=" << q);
      EXPECT_NEAR(k, value(&p, q), tolerance);
      EXPECT_NEAR(dk, slope(&p, q), tolerance * 10);
      if (q >= 1) {
        EXPECT_EQ(k, 0);
        EXPECT_EQ(dk, 0);
      }
    }
  }
}

TEST(MaskedProfiles, EqualTheBranchingProfilesInDouble)
{
  expect_same_profiles<double>(cpu64::kernel_value_slope_masked, cpu64::kernel_value, cpu64::kernel_slope, 1e-12);
}

TEST(MaskedProfiles, EqualTheBranchingProfilesInFloat)
{
  expect_same_profiles<float>(cpu32::kernel_value_slope_masked, cpu32::kernel_value, cpu32::kernel_slope, 1e-6);
}

}  // namespace
}  // namespace bc::test

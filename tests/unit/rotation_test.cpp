#include "veritas/sim/math.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace veritas::sim;

TEST(Rotation, EulerDecompositionRecomposesForSignedAxes) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Vec3 triples[][3] = {{-Vec3::UnitY(), -Vec3::UnitX(), Vec3::UnitZ()},
                             {Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitY()},
                             {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}};
  for (const auto& axes : triples)
    for (int i = 0; i < 200; ++i) {
      const Mat3 r = axis_rotation(axes[0], u(rng)) * axis_rotation(axes[1], u(rng)) * axis_rotation(axes[2], u(rng));
      const EulerSolutions s = decompose_euler(r, axes[0], axes[1], axes[2]);
      for (const auto& t : {s.first, s.second}) {
        const Mat3 back = axis_rotation(axes[0], t[0]) * axis_rotation(axes[1], t[1]) * axis_rotation(axes[2], t[2]);
        EXPECT_NEAR((back - r).norm(), 0.0, 1e-9);
      }
    }
}

TEST(Rotation, TwoAxisDecompositionIsExactInsideTheFamily) {
  const Vec3 a1 = -Vec3::UnitY(), a2 = Vec3::UnitZ();
  const Mat3 r = axis_rotation(a1, 1.1) * axis_rotation(a2, -0.7);
  const auto t = decompose_two_axes(r, a1, a2);
  EXPECT_NEAR(t[0], 1.1, 1e-12);
  EXPECT_NEAR(t[1], -0.7, 1e-12);
}

TEST(Rotation, NonPerpendicularAxesAreRejected) {
  EXPECT_THROW(decompose_euler(Mat3::Identity(), Vec3::UnitX(), Vec3::UnitX(), Vec3::UnitZ()), std::invalid_argument);
}

TEST(Rotation, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, 1e-15);
}

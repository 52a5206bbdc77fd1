// Tests of FlightSpline: against the spline's defining equations solved densely, finite differences, stops and bad knots.
#include "assembly/flight_spline.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

// The same curve from its definition, solved as one dense system: per segment a cubic
// a + b s + c s^2 + d s^3 in s = t - t_i, with the knot values, C1 and C2 at interior knots and
// zero rate at both ends (no stops in the data). An independent path to the knot rates.
std::vector<Eigen::Vector4d> dense_coefficients(const std::vector<double>& t, const std::vector<Eigen::Vector4d>& p, int dim) {
  const int segs = static_cast<int>(t.size()) - 1;
  const int n = 4 * segs;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  int row = 0;
  for (int i = 0; i < segs; ++i) {
    const double h = t[i + 1] - t[i];
    A(row, 4 * i) = 1;
    b(row++) = p[i][dim];
    A(row, 4 * i) = 1, A(row, 4 * i + 1) = h, A(row, 4 * i + 2) = h * h, A(row, 4 * i + 3) = h * h * h;
    b(row++) = p[i + 1][dim];
    if (i + 1 < segs) {  // C1 and C2 with the next segment at s = 0
      A(row, 4 * i + 1) = 1, A(row, 4 * i + 2) = 2 * h, A(row, 4 * i + 3) = 3 * h * h, A(row, 4 * (i + 1) + 1) = -1;
      ++row;
      A(row, 4 * i + 2) = 2, A(row, 4 * i + 3) = 6 * h, A(row, 4 * (i + 1) + 2) = -2;
      ++row;
    }
  }
  A(row++, 1) = 1;  // zero rate at the start
  const double h = t[segs] - t[segs - 1];
  A(row, 4 * (segs - 1) + 1) = 1, A(row, 4 * (segs - 1) + 2) = 2 * h, A(row, 4 * (segs - 1) + 3) = 3 * h * h;
  ++row;
  EXPECT_EQ(row, n);
  const Eigen::VectorXd x = A.fullPivLu().solve(b);
  std::vector<Eigen::Vector4d> coef(segs);
  for (int i = 0; i < segs; ++i) coef[i] = x.segment<4>(4 * i);
  return coef;
}

struct Knots {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> p;
};

Knots tour() {
  Knots k;
  k.t = {0.0, 1.3, 2.0, 4.5, 5.0, 7.2};
  k.p = {Eigen::Vector4d(0, 0, 1, 0),   Eigen::Vector4d(1, 0.5, 1.5, 10), Eigen::Vector4d(1.5, 2, 1.2, 45),
         Eigen::Vector4d(-1, 3, 2, 90), Eigen::Vector4d(-1.2, 2.5, 2.1, 80), Eigen::Vector4d(0, 0, 1, 0)};
  return k;
}

TEST(FlightSpline, AgreesWithTheDenseSolutionOfItsDefinition) {
  const Knots k = tour();
  const FlightSpline s(k.t, k.p);
  for (int dim = 0; dim < 4; ++dim) {
    const auto coef = dense_coefficients(k.t, k.p, dim);
    for (std::size_t i = 0; i + 1 < k.t.size(); ++i) {
      for (double f : {0.0, 0.17, 0.5, 0.83}) {
        const double ds = f * (k.t[i + 1] - k.t[i]);
        const Eigen::Vector4d& c = coef[i];
        const auto x = s.at(k.t[i] + ds);
        EXPECT_NEAR(x.value[dim], c[0] + ds * (c[1] + ds * (c[2] + ds * c[3])), 1e-12) << dim << " " << i << " " << f;
        EXPECT_NEAR(x.rate[dim], c[1] + ds * (2 * c[2] + 3 * ds * c[3]), 1e-11);
        EXPECT_NEAR(x.accel[dim], 2 * c[2] + 6 * ds * c[3], 1e-10);
      }
    }
  }
}

TEST(FlightSpline, PassesThroughItsKnotsAndStartsAndEndsAtRest) {
  const Knots k = tour();
  const FlightSpline s(k.t, k.p);
  for (std::size_t i = 0; i < k.t.size(); ++i) EXPECT_LT((s.at(k.t[i]).value - k.p[i]).norm(), 1e-12) << i;
  EXPECT_EQ(s.at(k.t.front()).rate, Eigen::Vector4d::Zero());
  EXPECT_LT(s.at(k.t.back() - 1e-12).rate.norm(), 1e-9);
  // Before and after: the end knots, at rest.
  EXPECT_EQ(s.at(-3.0).value, k.p.front());
  EXPECT_EQ(s.at(99.0).value, k.p.back());
  EXPECT_EQ(s.at(99.0).rate, Eigen::Vector4d::Zero());
  EXPECT_EQ(s.at(99.0).accel, Eigen::Vector4d::Zero());
}

TEST(FlightSpline, RatesAndAccelerationsAreTheDerivativesOfItsValues) {
  const FlightSpline s(tour().t, tour().p);
  const double h = 1e-5;
  for (double t = 0.05; t < 7.15; t += 0.0937) {
    const auto a = s.at(t - h), b = s.at(t), c = s.at(t + h);
    EXPECT_LT(((c.value - a.value) / (2 * h) - b.rate).norm(), 1e-6) << t;
    EXPECT_LT(((c.rate - a.rate) / (2 * h) - b.accel).norm(), 1e-5) << t;
  }
}

TEST(FlightSpline, IsTwiceContinuouslyDifferentiableAtItsKnots) {
  const Knots k = tour();
  const FlightSpline s(k.t, k.p);
  const double e = 1e-9;
  for (std::size_t i = 1; i + 1 < k.t.size(); ++i) {
    const auto l = s.at(k.t[i] - e), r = s.at(k.t[i] + e);
    EXPECT_LT((l.rate - r.rate).norm(), 1e-6) << i;
    EXPECT_LT((l.accel - r.accel).norm(), 1e-5) << i;
    EXPECT_GT(r.rate.norm(), 0.1) << "it flies through knot " << i << " without stopping";
  }
}

TEST(FlightSpline, ARepeatedKnotIsAStopHeldUntilTheRepeat) {
  std::vector<double> t = {0.0, 2.0, 3.0, 5.0, 7.0};
  std::vector<Eigen::Vector4d> p = {Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector4d(1, 1, 1, 0), Eigen::Vector4d(2, 0, 1, 0),
                                    Eigen::Vector4d(2, 0, 1, 0), Eigen::Vector4d(3, 3, 3, 30)};
  const FlightSpline s(t, p);
  EXPECT_EQ(s.rates()[2], Eigen::Vector4d::Zero());
  EXPECT_EQ(s.rates()[3], Eigen::Vector4d::Zero());
  for (double x = 3.0; x <= 5.0; x += 0.25) {
    EXPECT_LT((s.at(x).value - p[2]).norm(), 1e-12) << x;
    EXPECT_LT(s.at(x).rate.norm(), 1e-12) << x;
  }
  EXPECT_GT(s.rates()[1].norm(), 0.1);  // not a stop
  // The piece after the stop is the clamped spline of its own knots alone.
  const FlightSpline after(std::vector<double>{5.0, 7.0}, std::vector<Eigen::Vector4d>{p[3], p[4]});
  for (double x = 5.1; x < 7.0; x += 0.3) EXPECT_LT((s.at(x).value - after.at(x).value).norm(), 1e-12) << x;
}

TEST(FlightSpline, CollinearEvenlyTimedKnotsStayOnTheirLine) {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> p;
  const Eigen::Vector4d dir(1.0, -2.0, 0.5, 10.0);
  for (int i = 0; i < 7; ++i) t.push_back(i * 0.8), p.push_back(Eigen::Vector4d(1, 2, 3, 0) + i * dir);
  const FlightSpline s(t, p);
  for (double x = 0.0; x <= 4.8; x += 0.13) {
    const Eigen::Vector4d off = s.at(x).value - Eigen::Vector4d(1, 2, 3, 0);
    const double along = off.dot(dir) / dir.squaredNorm();
    EXPECT_LT((off - along * dir).norm(), 1e-12) << x;
  }
}

TEST(FlightSpline, RefusesKnotsThatAreNotAFunctionOfTime) {
  const std::vector<Eigen::Vector4d> two = {Eigen::Vector4d::Zero(), Eigen::Vector4d::Ones()};
  EXPECT_THROW(FlightSpline(std::vector<double>{1.0, 1.0}, two), std::invalid_argument);
  EXPECT_THROW(FlightSpline(std::vector<double>{2.0, 1.0}, two), std::invalid_argument);
  EXPECT_THROW(FlightSpline(std::vector<double>{0.0, NAN}, two), std::invalid_argument);
  EXPECT_THROW(FlightSpline(std::vector<double>{0.0}, two), std::invalid_argument);
  EXPECT_THROW(FlightSpline(std::vector<double>{}, std::vector<Eigen::Vector4d>{}), std::invalid_argument);
  const FlightSpline one(std::vector<double>{1.0}, std::vector<Eigen::Vector4d>{Eigen::Vector4d::Ones()});
  EXPECT_EQ(one.at(0.0).value, Eigen::Vector4d::Ones());
  EXPECT_EQ(one.at(5.0).rate, Eigen::Vector4d::Zero());
}

}  // namespace
}  // namespace ftasim::assembly

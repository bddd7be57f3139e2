// Finite-difference checks of every analytic derivative in the MPC through ONE shared test body:
// the dynamics Jacobians [A B], each cost term's gradient and Hessian, and the cost sum's.

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "g2p/core/rng.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/costs.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/model.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc {
namespace {

using Vec5 = Eigen::Matrix<double, 5, 1>;  // z = (x, y, yaw, v, w)

// A vector function of z with its analytic Jacobian; the check compares J with central
// differences of f.
struct DerivativeCase {
  std::string name;
  std::function<void(const Vec5& z, int t, Eigen::VectorXd* f, Eigen::MatrixXd* J)> eval;
  bool needs_obstacle_nearby = false;  // sample states close to the obstacle (collision term)
};

struct Fixture {
  reference::Scene scene = reference::MakePersonScene(0.05);
  grid::DistanceField field{scene.grid};
  UnicycleModel model{0.1};
  std::vector<Control> u_ref = std::vector<Control>(30, Control(0.3, -0.2));
  CostsConfig costs = [] {
    CostsConfig c;
    c.smoothness.enabled = true;  // check every term, including the optional one
    return c;
  }();
  CostSum sum{costs, Footprint::Of(RobotDescription{}, 3)};
  CostContext ctx;
  Fixture() {
    ctx.horizon = 30;
    ctx.goal = {9.0, 4.5};
    ctx.field = &field;
    ctx.u_ref = u_ref;
    sum.context() = ctx;
  }
};

Fixture& F() {
  static Fixture f;
  return f;
}

// value -> gradient and gradient -> Hessian cases for one term
template <class Term>
std::vector<DerivativeCase> TermCases(const std::string& name, const Term* term, bool near) {
  auto quad = [term](const Vec5& z, int t, StageQuadratic* q) {
    q->SetZero();
    term->Accumulate(z.head<3>(), z.tail<2>(), t, F().ctx, q);
  };
  DerivativeCase value{name + "_gradient",
                       [term, quad](const Vec5& z, int t, Eigen::VectorXd* f, Eigen::MatrixXd* J) {
                         StageQuadratic q;
                         quad(z, t, &q);
                         f->resize(1);
                         (*f)[0] = term->Value(z.head<3>(), z.tail<2>(), t, F().ctx);
                         J->resize(1, 5);
                         J->leftCols<3>() = q.lx.transpose();
                         J->rightCols<2>() = q.lu.transpose();
                         // the accumulated value must equal Value()
                         EXPECT_NEAR(q.l, (*f)[0], 1e-9 * (1 + std::abs(q.l)));
                       },
                       near};
  DerivativeCase hessian{name + "_hessian",
                         [quad](const Vec5& z, int t, Eigen::VectorXd* f, Eigen::MatrixXd* J) {
                           StageQuadratic q;
                           quad(z, t, &q);
                           f->resize(5);
                           f->head<3>() = q.lx;
                           f->tail<2>() = q.lu;
                           J->resize(5, 5);
                           J->topLeftCorner<3, 3>() = q.lxx;
                           J->topRightCorner<3, 2>() = q.lux.transpose();
                           J->bottomLeftCorner<2, 3>() = q.lux;
                           J->bottomRightCorner<2, 2>() = q.luu;
                         },
                         near};
  return {value, hessian};
}

std::vector<DerivativeCase> AllCases() {
  std::vector<DerivativeCase> cases;
  cases.push_back({"dynamics", [](const Vec5& z, int, Eigen::VectorXd* f, Eigen::MatrixXd* J) {
                     StateMatrix A;
                     InputMatrix B;
                     *f = F().model.Linearize(z.head<3>(), z.tail<2>(), &A, &B);
                     EXPECT_LT((*f - F().model.Step(z.head<3>(), z.tail<2>())).norm(), 1e-12);
                     J->resize(3, 5);
                     J->leftCols<3>() = A;
                     J->rightCols<2>() = B;
                   }});
  // near-straight driving: the series branch of sin(h)/h
  cases.push_back({"dynamics_small_w", [](const Vec5& z0, int, Eigen::VectorXd* f,
                                          Eigen::MatrixXd* J) {
                     Vec5 z = z0;
                     z[4] *= 1e-4;
                     StateMatrix A;
                     InputMatrix B;
                     *f = F().model.Linearize(z.head<3>(), z.tail<2>(), &A, &B);
                     J->resize(3, 5);
                     J->leftCols<3>() = A;
                     J->rightCols<2>() = B;
                     J->rightCols<1>() *= 1e-4;  // chain rule for the scaled w
                   }});
  const Fixture& fx = F();
  for (auto& c : TermCases("goal", &fx.sum.goal(), false)) cases.push_back(c);
  for (auto& c : TermCases("collision", &fx.sum.collision(), true)) cases.push_back(c);
  for (auto& c : TermCases("control", &fx.sum.control(), false)) cases.push_back(c);
  for (auto& c : TermCases("smoothness", &fx.sum.smoothness(), false)) cases.push_back(c);
  // the sum as the solver sees it
  cases.push_back({"cost_sum_hessian",
                   [](const Vec5& z, int t, Eigen::VectorXd* f, Eigen::MatrixXd* J) {
                     StageQuadratic q;
                     F().sum.Quadratize(z.head<3>(), z.tail<2>(), t, &q);
                     EXPECT_NEAR(q.l, F().sum.Value(z.head<3>(), z.tail<2>(), t), 1e-9);
                     f->resize(5);
                     f->head<3>() = q.lx;
                     f->tail<2>() = q.lu;
                     J->resize(5, 5);
                     J->topLeftCorner<3, 3>() = q.lxx;
                     J->topRightCorner<3, 2>() = q.lux.transpose();
                     J->bottomLeftCorner<2, 3>() = q.lux;
                     J->bottomRightCorner<2, 2>() = q.luu;
                   },
                   true});
  return cases;
}

class DerivativeTest : public ::testing::TestWithParam<DerivativeCase> {};

TEST_P(DerivativeTest, MatchesCentralDifferences) {
  const DerivativeCase& c = GetParam();
  Rng rng(1234);
  const reference::Scene& scene = F().scene;
  const Eigen::Vector2d person = scene.obstacles[0].center;
  int checked = 0;
  for (int sample = 0; sample < 400 && checked < 60; ++sample) {
    // a random state (near the obstacle for the collision term) and control, and a random stage
    Vec5 z;
    if (c.needs_obstacle_nearby) {
      const double r = rng.Uniform(0.35, 1.0), a = rng.Uniform(-3.14, 3.14);
      z.head<2>() = person + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    } else {
      z.head<2>() = Eigen::Vector2d(rng.Uniform(1, 9), rng.Uniform(1, 7));
    }
    z[2] = rng.Uniform(-3.5, 3.5);
    z[3] = rng.Uniform(-0.3, 0.9);
    z[4] = rng.Uniform(-1.3, 1.3);
    const int t = int(rng.UniformInt(0, 30));
    if (c.needs_obstacle_nearby &&
        F().sum.collision().Value(z.head<3>(), z.tail<2>(), t, F().ctx) <= 0.0)
      continue;  // the term is inactive here: nothing to check
    Eigen::VectorXd f0;
    Eigen::MatrixXd J;
    c.eval(z, t, &f0, &J);
    ASSERT_EQ(J.rows(), f0.size());
    ASSERT_EQ(J.cols(), 5);
    // central differences column by column
    const double eps = 1e-6;
    Eigen::MatrixXd J_fd(f0.size(), 5);
    for (int j = 0; j < 5; ++j) {
      Vec5 zp = z, zm = z;
      zp[j] += eps;
      zm[j] -= eps;
      Eigen::VectorXd fp, fm;
      Eigen::MatrixXd unused;
      c.eval(zp, t, &fp, &unused);
      c.eval(zm, t, &fm, &unused);
      J_fd.col(j) = (fp - fm) / (2 * eps);
    }
    const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 2e-5 * scale)
        << c.name << " at z = " << z.transpose() << ", t = " << t << "\nanalytic\n"
        << J << "\nnumeric\n"
        << J_fd;
    ++checked;
  }
  EXPECT_GE(checked, 30) << c.name << ": too few active samples";
}

INSTANTIATE_TEST_SUITE_P(AllDerivatives, DerivativeTest, ::testing::ValuesIn(AllCases()),
                         [](const auto& test_info) { return test_info.param.name; });

TEST(FootprintTest, CirclesCoverTheBase) {
  const Footprint fp = Footprint::Of(RobotDescription{}, 3);
  ASSERT_EQ(fp.count, 3);
  EXPECT_NEAR(fp.radius, std::hypot(0.1, 0.25), 1e-12);
  // every point of the 0.6 x 0.5 rectangle lies inside some circle
  for (double x = -0.3; x <= 0.3 + 1e-9; x += 0.01)
    for (double y = -0.25; y <= 0.25 + 1e-9; y += 0.01) {
      double best = 1e9;
      for (int i = 0; i < fp.count; ++i)
        best = std::min(best, (Eigen::Vector2d(x, y) - fp.centers[i]).norm());
      EXPECT_LE(best, fp.radius + 1e-9) << x << "," << y;
    }
}

}  // namespace
}  // namespace g2p::mpc

#include "model/model.h"

#include <cmath>

namespace exo {

Mat2 inertia_matrix(const ModelParameters& p, double x3) noexcept {
  const double c3 = std::cos(x3);
  Mat2 m;
  m(0, 0) = p.m1 * p.ds1 * p.ds1 + p.I1 + p.m2 * (p.l1 * p.l1 + p.ds2 * p.ds2 + 2.0 * p.l1 * p.ds2 * c3) + p.I2;
  m(0, 1) = -(p.m2 * (p.ds2 * p.ds2 + p.l1 * p.ds2 * c3) + p.I2);
  m(1, 0) = m(0, 1);
  m(1, 1) = p.m2 * p.ds2 * p.ds2 + p.I2;
  return m;
}

Mat2 inertia_matrix_rate(const ModelParameters& p, double x3, double x4) noexcept {
  const double h = p.m2 * p.l1 * p.ds2 * std::sin(x3);
  Mat2 m_dot;
  m_dot << -2.0 * h * x4, h * x4, h * x4, 0.0;
  return m_dot;
}

Vec2 coriolis_vector(const ModelParameters& p, const Vec4& x) noexcept {
  const double h = p.m2 * p.l1 * p.ds2 * std::sin(x(2));
  return {-h * x(3) * (2.0 * x(1) - x(3)), h * x(1) * x(1)};
}

Mat2 coriolis_matrix(const ModelParameters& p, const Vec4& x) noexcept {
  // Christoffel symbols of M(θ2): only ∂M/∂θ2 is non-zero (∂M11 = −2h, ∂M12 = h, ∂M22 = 0).
  const double h = p.m2 * p.l1 * p.ds2 * std::sin(x(2));
  Mat2 c;
  c << -h * x(3), h * (x(3) - x(1)), h * x(1), 0.0;
  return c;
}

Vec2 gravity_vector(const ModelParameters& p, const Vec4& x) noexcept {
  const double shank = p.m2 * p.gravity * p.ds2 * std::sin(x(0) - x(2));
  return {(p.m1 * p.ds1 + p.m2 * p.l1) * p.gravity * std::sin(x(0)) + shank, -shank};
}

AffineDynamics affine_dynamics(const ModelParameters& p, const Vec4& x) noexcept {
  const Mat2 m = inertia_matrix(p, x(2));
  const Vec2 cg = coriolis_vector(p, x) + gravity_vector(p, x);
  const double delta = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1);
  AffineDynamics a;
  a.drift(0) = (-m(1, 1) * cg(0) + m(0, 1) * cg(1)) / delta;
  a.drift(1) = (m(0, 1) * cg(0) - m(0, 0) * cg(1)) / delta;
  a.input(0, 0) = m(1, 1) / delta;
  a.input(0, 1) = -m(0, 1) / delta;
  a.input(1, 0) = -m(0, 1) / delta;
  a.input(1, 1) = m(0, 0) / delta;
  return a;
}

Vec4 state_derivative(const ModelParameters& p, const Vec4& x, const Vec2& torque) noexcept {
  const AffineDynamics a = affine_dynamics(p, x);
  const Vec2 acceleration = a.drift + a.input * torque;
  return {x(1), acceleration(0), x(3), acceleration(1)};
}

double total_energy(const ModelParameters& p, const Vec4& x) noexcept {
  const Vec2 rate(x(1), x(3));
  const double kinetic = 0.5 * rate.dot(inertia_matrix(p, x(2)) * rate);
  const double potential = -(p.m1 * p.ds1 + p.m2 * p.l1) * p.gravity * std::cos(x(0)) -
                           p.m2 * p.gravity * p.ds2 * std::cos(x(0) - x(2));
  return kinetic + potential;
}

Vec2 ankle_position(const ModelParameters& p, const InteractionParameters& q, const Vec4& x) noexcept {
  return {q.x0 + p.l1 * std::sin(x(0)) + p.l2 * std::sin(x(0) - x(2)),
          p.l1 + p.l2 - p.l1 * std::cos(x(0)) - p.l2 * std::cos(x(0) - x(2))};
}

Mat2 ankle_jacobian(const ModelParameters& p, const Vec4& x) noexcept {
  const double c1 = std::cos(x(0)), s1 = std::sin(x(0));
  const double c13 = std::cos(x(0) - x(2)), s13 = std::sin(x(0) - x(2));
  Mat2 j;
  j << p.l1 * c1 + p.l2 * c13, -p.l2 * c13, p.l1 * s1 + p.l2 * s13, -p.l2 * s13;
  return j;
}

Vec2 interaction_torque(const ModelParameters& p, const InteractionParameters& q, const Vec4& x) noexcept {
  const Vec2 force(q.k11 * (x(0) - q.tau11 * x(1)) + q.k21 * (x(2) - q.tau21 * x(3)),
                   q.k12 * (x(0) - q.tau12 * x(1)) + q.k22 * (x(2) - q.tau22 * x(3)));
  return ankle_jacobian(p, x).transpose() * force;
}

}  // namespace exo

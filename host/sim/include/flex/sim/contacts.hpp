// Tip force models: a constant load, a stiff surface and a human hand. Forces at the tip origin,
// base frame.
#pragma once

#include <vector>

#include "flex/sim/plant.hpp"

namespace flex::sim {

// A constant wrench [force; moment] (N, Nm): a payload's weight, a steady push from a script.
class ConstantWrench final : public TipForce {
 public:
  explicit ConstantWrench(const model::Vector6& w = model::Vector6::Zero()) : value(w) {}
  model::Vector6 wrench(double, const Eigen::Isometry3d&, const model::Vector6&) override { return value; }
  model::Vector6 value;
};

// A unilateral spring-damper against a plane (a table, a wooden board): force along the normal
// only while the tip is below the plane, never pulling (the damper cannot make it negative).
// Stiffness up to 1e6 N/m: the force is explicit in the plant's kicks, so keep
// h * sqrt(stiffness / m_tip) well below 2 (m_tip: the Cartesian mass, a few kg): at 1e6 N/m
// use h <= 1/12 kHz.
class StiffSurface : public TipForce {
 public:
  StiffSurface(Eigen::Vector3d point_m, Eigen::Vector3d normal, double stiffness_N_per_m, double damping_Ns_per_m);
  model::Vector6 wrench(double t_s, const Eigen::Isometry3d& tip, const model::Vector6& twist) override;
  bool in_contact() const { return in_contact_; }

 private:
  Eigen::Vector3d point_, normal_;
  double stiffness_, damping_;
  bool in_contact_ = false;
};

// A hand pushing with a prescribed force profile: piecewise-linear force vectors over time
// (held at the last value after the end).
class HandForceProfile : public TipForce {
 public:
  struct Point {
    double t_s;
    Eigen::Vector3d force_N;
  };
  explicit HandForceProfile(std::vector<Point> points);  // times strictly increasing
  model::Vector6 wrench(double t_s, const Eigen::Isometry3d& tip, const model::Vector6& twist) override;
  Eigen::Vector3d force_at(double t_s) const;

 private:
  std::vector<Point> points_;
};

// A hand grasping the tip compliantly and moving along a trajectory: F = K_h (x_h - x) +
// D_h (x_h' - x'), positions only (the grasp transmits no moment).
class HandGrasp : public TipForce {
 public:
  struct Point {
    double t_s;
    Eigen::Vector3d position_m;
  };
  HandGrasp(std::vector<Point> trajectory, double stiffness_N_per_m, double damping_Ns_per_m);
  model::Vector6 wrench(double t_s, const Eigen::Isometry3d& tip, const model::Vector6& twist) override;

 private:
  std::vector<Point> trajectory_;
  double stiffness_, damping_;
};

}  // namespace flex::sim

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "flex/io/atomic_file.hpp"
#include "flex/io/numbers.hpp"
#include "flex/scenarios/scenario.hpp"

namespace flex::scenarios {

namespace {

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Recorder::Recorder(int n) : n_(n) {
  columns_.push_back("t_s");
  for (const char* prefix : {"q_", "theta_", "tau_", "u_", "tau_m_"}) {
    for (int i = 1; i <= n; ++i) columns_.push_back(prefix + std::to_string(i));
  }
  for (const char* c : {"x", "y", "z", "qw", "qx", "qy", "qz", "fx", "fy", "fz", "energy_J"}) columns_.push_back(c);
}

std::size_t Recorder::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return i;
  }
  throw std::out_of_range("trace has no column " + name);
}

void Recorder::record(closedloop::ClosedLoop& loop, double energy_J) {
  const auto& s = loop.plant().state();
  data_.push_back(s.t_s);
  for (int i = 0; i < n_; ++i) data_.push_back(s.q[i]);
  for (int i = 0; i < n_; ++i) data_.push_back(s.theta[i]);
  const model::VectorJ tau = loop.plant().joint_torque();
  for (int i = 0; i < n_; ++i) data_.push_back(tau[i]);
  for (int i = 0; i < n_; ++i) data_.push_back(loop.command()[i]);
  for (int i = 0; i < n_; ++i) data_.push_back(loop.motor_torque()[i]);
  const Eigen::Isometry3d tip = loop.plant().tip_pose();
  const Eigen::Quaterniond qt(tip.linear());
  for (const double v : {tip.translation().x(), tip.translation().y(), tip.translation().z(), qt.w(), qt.x(), qt.y(), qt.z()}) {
    data_.push_back(v);
  }
  const auto& w = loop.plant().tip_wrench();
  for (int i = 0; i < 3; ++i) data_.push_back(w[i]);
  data_.push_back(energy_J);
  ++stats_.cycles;
  if (loop.controller().limited) ++stats_.limited_cycles;
  if (loop.faulted()) ++stats_.faulted_cycles;
  stats_.max_gravity_iterations = std::max(stats_.max_gravity_iterations, loop.controller().gravity_iterations);
}

void Recorder::write_csv(const std::string& path) const {
  io::AtomicFile file(path);
  auto& out = file.stream();
  for (std::size_t c = 0; c < columns_.size(); ++c) out << (c ? "," : "") << columns_[c];
  out << "\n";
  std::string line;  // a row at a time, numbers appended without temporaries
  for (std::size_t r = 0; r < rows(); ++r) {
    line.clear();
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (c) line += ',';
      io::append_double(line, at(r, c));
    }
    line += '\n';
    out << line;
  }
  file.commit();
}

void Recorder::progress(const std::string& scenario, double t_s, double end_s) {
  const double now = wall_s();
  if (started_wall_s_ < 0) started_wall_s_ = last_progress_wall_s_ = now;
  if (now - last_progress_wall_s_ >= 3.0) {
    std::fprintf(stderr, "flexctl sim %s: %.1f / %.1f s simulated (%.0f s elapsed)\n", scenario.c_str(), t_s, end_s,
                 now - started_wall_s_);
    last_progress_wall_s_ = now;
  }
}

}  // namespace flex::scenarios

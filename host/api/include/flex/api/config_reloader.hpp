// A running law's parameters reloaded from its ROBOT.yaml (flexctl node on SIGHUP): off the
// control thread, the file re-read with the same --set overrides and checked whole
// (robot::update_params: the same robot, the design and condition (18) as at start); a set
// that passes goes to the law (TunableImpedance::set_params: taken at a cycle start, its stiffness
// through the transition), one that does not is reported and the running parameters stay.
//
// A reload is asked for by request() (any thread) or by a signal handler's flag (signal_flag,
// polled every 20 ms and cleared here); reload_now() does one in the caller's thread.
#pragma once

#include <atomic>
#include <csignal>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "flex/api/impedance_laws.hpp"
#include "flex/robot/params_update.hpp"

namespace flex::api {

class ConfigReloader {
 public:
  // applied, and the refusal's message (empty when applied): each reload's outcome.
  using Report = std::function<void(bool applied, const std::string& message)>;

  // path empty: the project's default robot file. Starts the reloader's thread.
  ConfigReloader(const robot::Robot& running, std::string path, std::vector<std::string> overrides, TunableImpedance& law,
                 const volatile std::sig_atomic_t* signal_flag = nullptr, Report report = {});
  ~ConfigReloader();  // stops the thread (a reload under way completes first)
  ConfigReloader(const ConfigReloader&) = delete;
  ConfigReloader& operator=(const ConfigReloader&) = delete;

  void request() { requested_ = true; }
  robot::ParamsUpdate reload_now();
  int applied() const { return applied_; }
  int refused() const { return refused_; }
  const std::string& path() const { return path_; }

 private:
  void run();
  const robot::Robot& running_;
  std::string path_;
  std::vector<std::string> overrides_;
  TunableImpedance& law_;
  volatile std::sig_atomic_t* signal_flag_;
  Report report_;
  std::atomic<bool> requested_{false}, done_{false};
  std::atomic<int> applied_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace flex::api

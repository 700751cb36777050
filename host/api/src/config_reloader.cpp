#include "flex/api/config_reloader.hpp"

#include <chrono>

#include "flex/io/robot_config.hpp"

namespace flex::api {

ConfigReloader::ConfigReloader(const robot::Robot& running, std::string path, std::vector<std::string> overrides, TunableImpedance& law,
                               const volatile std::sig_atomic_t* signal_flag, Report report)
    : running_(running), path_(path.empty() ? io::default_robot_config_path() : std::move(path)), overrides_(std::move(overrides)),
      law_(law), signal_flag_(const_cast<volatile std::sig_atomic_t*>(signal_flag)), report_(std::move(report)) {
  thread_ = std::thread([this] { run(); });
}

ConfigReloader::~ConfigReloader() {
  done_ = true;
  thread_.join();
}

robot::ParamsUpdate ConfigReloader::reload_now() {
  control::ImpedanceParams candidate;
  const robot::ParamsUpdate u = robot::update_params(running_, path_, overrides_, candidate);
  if (u.applied) {
    law_.set_params(candidate);
    ++applied_;
  } else {
    ++refused_;
  }
  if (report_) report_(u.applied, u.error);
  return u;
}

void ConfigReloader::run() {
  while (!done_) {
    const bool signalled = signal_flag_ != nullptr && *signal_flag_ != 0;
    if (signalled || requested_.exchange(false)) {
      if (signalled) *signal_flag_ = 0;
      reload_now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace flex::api

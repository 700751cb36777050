#include "flex/hal/sim/sim_bus.hpp"

#include <stdexcept>

#include "flex/protocol/bus_timing.hpp"

namespace flex::hal::sim {

SimBus::SimBus(const SimBusConfig& config, int stations)
    : config_(config), stations_(static_cast<std::size_t>(stations)), rng_(config.seed * 0x9E3779B97F4A7C15ull + 1) {
  const auto probability = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!(config.nominal_bitrate_bps > 0) || !(config.data_bitrate_bps > 0) || !probability(config.loss_probability) ||
      !probability(config.corruption_probability) || stations < 1) {
    throw std::invalid_argument("simulated bus: bit rates > 0, probabilities in [0, 1], at least one station");
  }
}

double SimBus::uniform() {
  // splitmix64: small, fast and good enough for loss and corruption draws.
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

double SimBus::wire_time_s(const protocol::CanFrame& f) const {
  const bool fd = config_.fd && f.fd;
  const protocol::FrameBits bits = protocol::worst_case_frame_bits(fd, fd && f.brs, f.len);
  return bits.nominal / config_.nominal_bitrate_bps + bits.data / config_.data_bitrate_bps;
}

bool SimBus::send(int station, const protocol::CanFrame& f, double t_s) {
  Station& s = stations_.at(static_cast<std::size_t>(station));
  if (s.tx_count == kQueueDepth || (f.fd && !config_.fd)) {
    ++stats_.dropped_tx_full;  // a full controller, or an FD frame on a classic bus (an error there)
    return false;
  }
  s.tx[s.tx_count++] = {f, t_s};
  return true;
}

void SimBus::set_fault_probabilities(double loss, double corruption) {
  if (!(loss >= 0.0 && loss <= 1.0) || !(corruption >= 0.0 && corruption <= 1.0)) {
    throw std::invalid_argument("sim bus: loss and corruption probabilities must be in [0, 1]");
  }
  config_.loss_probability = loss;
  config_.corruption_probability = corruption;
}

void SimBus::run_until(double t_s) {
  for (;;) {
    // The bus falls idle at free_at_s_ (or later, when the first frame is ready): every frame
    // ready by then contends, the lowest identifier wins.
    double earliest = 0.0;
    bool any = false;
    for (const Station& s : stations_) {
      for (int i = 0; i < s.tx_count; ++i) {
        if (!any || s.tx[i].ready_s < earliest) earliest = s.tx[i].ready_s;
        any = true;
      }
    }
    if (!any) return;
    const double start = earliest > free_at_s_ ? earliest : free_at_s_;
    if (start > t_s) return;
    int winner_station = -1, winner_index = -1;
    for (std::size_t si = 0; si < stations_.size(); ++si) {
      const Station& s = stations_[si];
      for (int i = 0; i < s.tx_count; ++i) {
        if (s.tx[i].ready_s > start) continue;
        if (winner_station < 0 || s.tx[i].frame.id < stations_[static_cast<std::size_t>(winner_station)].tx[winner_index].frame.id) {
          winner_station = static_cast<int>(si);
          winner_index = i;
        }
      }
    }
    Station& w = stations_[static_cast<std::size_t>(winner_station)];
    protocol::CanFrame frame = w.tx[winner_index].frame;
    for (int i = winner_index; i + 1 < w.tx_count; ++i) w.tx[i] = w.tx[i + 1];
    --w.tx_count;
    const double duration = wire_time_s(frame);
    const double end = start + duration;
    free_at_s_ = end;
    stats_.busy_s += duration;
    ++stats_.transmitted;
    if (config_.loss_probability > 0.0 && uniform() < config_.loss_probability) {
      ++stats_.lost;
      if (fault_monitor_) fault_monitor_(frame, Fault::kLost, end);
      continue;
    }
    if (config_.corruption_probability > 0.0 && uniform() < config_.corruption_probability && frame.len > 0) {
      const int bit = static_cast<int>(uniform() * 8.0 * frame.len) % (8 * frame.len);
      frame.data[bit / 8] = static_cast<std::uint8_t>(frame.data[bit / 8] ^ (1u << (bit % 8)));
      ++stats_.corrupted;
      if (fault_monitor_) fault_monitor_(frame, Fault::kCorrupted, end);
    }
    if (monitor_) monitor_(frame, end);  // what a listener on the bus (candump) would log, and when
    for (std::size_t si = 0; si < stations_.size(); ++si) {
      if (static_cast<int>(si) == winner_station) continue;
      Station& r = stations_[si];
      if (r.rx_count == kQueueDepth) {
        ++stats_.dropped_rx_full;
        continue;
      }
      r.rx[(r.rx_head + r.rx_count) % kQueueDepth] = {frame, end};
      ++r.rx_count;
    }
  }
}

int SimBus::receive(int station, double t_s, protocol::CanFrame* out, int max) {
  Station& s = stations_.at(static_cast<std::size_t>(station));
  int n = 0;
  while (n < max && s.rx_count > 0 && s.rx[s.rx_head].at_s <= t_s) {
    out[n++] = s.rx[s.rx_head].frame;
    s.rx_head = (s.rx_head + 1) % kQueueDepth;
    --s.rx_count;
  }
  return n;
}

}  // namespace flex::hal::sim

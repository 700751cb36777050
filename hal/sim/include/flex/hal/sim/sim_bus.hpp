// The simulated CAN bus: stations queue frames at a time; the bus arbitrates by identifier (the
// lowest identifier among the frames ready when the bus falls idle wins, as bitwise arbitration
// does), each frame occupies the bus for its worst-case stuffed length at the configured bit rates
// (flex/protocol/bus_timing.hpp) and reaches every other station when its transmission ends.
// Configurable loss (a frame no station receives) and corruption (one payload bit flipped in what
// the stations receive: an error the bus's own CRC missed, for the end-to-end check to catch),
// from a seeded generator: runs are reproducible. Fixed-size queues: nothing allocates after
// construction.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "flex/protocol/can_frame.hpp"

namespace flex::hal::sim {

struct SimBusConfig {
  bool fd = true;
  double nominal_bitrate_bps = 1e6;
  double data_bitrate_bps = 5e6;
  double loss_probability = 0.0;
  double corruption_probability = 0.0;
  std::uint64_t seed = 1;
};

struct SimBusStats {
  std::uint64_t transmitted = 0, lost = 0, corrupted = 0, dropped_tx_full = 0, dropped_rx_full = 0;
  double busy_s = 0.0;  // time the bus carried frames
};

class SimBus {
 public:
  static constexpr int kQueueDepth = 32;  // per station, each way

  // Throws std::invalid_argument for bad bit rates or probabilities.
  SimBus(const SimBusConfig& config, int stations);

  // Station s queues f, ready to contend from t_s on. False if its queue is full (counted).
  bool send(int station, const protocol::CanFrame& f, double t_s);
  // Arbitrates and transmits every frame whose transmission starts by t_s (it may end later).
  void run_until(double t_s);
  // Frames that reached station s by t_s, oldest first; returns how many were copied.
  int receive(int station, double t_s, protocol::CanFrame* out, int max);

  double wire_time_s(const protocol::CanFrame& f) const;
  // Called with every frame that reaches the stations (as they receive it) and the end of its
  // transmission: a bus listener's log. Empty: none.
  using Monitor = std::function<void(const protocol::CanFrame& frame, double end_s)>;
  void set_monitor(Monitor m) { monitor_ = std::move(m); }
  // Called with every frame the bus lost (as sent) or corrupted (as the stations receive it) and
  // the end of its transmission: the injected faults frame by frame, for a fault scenario to
  // count who must notice each (stats() has only the totals). Empty: none.
  enum class Fault : std::uint8_t { kLost, kCorrupted };
  using FaultMonitor = std::function<void(const protocol::CanFrame& frame, Fault fault, double end_s)>;
  void set_fault_monitor(FaultMonitor m) { fault_monitor_ = std::move(m); }
  const SimBusStats& stats() const { return stats_; }
  // Changes loss and corruption from now on (fault injection: bursts); throws
  // std::invalid_argument outside [0, 1].
  void set_fault_probabilities(double loss, double corruption);
  const SimBusConfig& config() const { return config_; }

 private:
  struct Pending {
    protocol::CanFrame frame;
    double ready_s;
  };
  struct Delivered {
    protocol::CanFrame frame;
    double at_s;
  };
  struct Station {
    Pending tx[kQueueDepth];
    int tx_count = 0;
    Delivered rx[kQueueDepth];
    int rx_head = 0, rx_count = 0;
  };
  double uniform();

  SimBusConfig config_;
  std::vector<Station> stations_;
  double free_at_s_ = 0.0;  // the bus is idle from here
  std::uint64_t rng_;
  SimBusStats stats_;
  Monitor monitor_;
  FaultMonitor fault_monitor_;
};

// One station's CanPort view of the bus (hal::CanPort), at the time its owner sets.
class SimPort {
 public:
  SimPort(SimBus& bus, int station) : bus_(&bus), station_(station) {}
  void set_time(double t_s) { t_s_ = t_s; }
  bool send(const protocol::CanFrame& f) { return bus_->send(station_, f, t_s_); }
  int receive(protocol::CanFrame* out, int max) {
    bus_->run_until(t_s_);
    return bus_->receive(station_, t_s_, out, max);
  }

 private:
  SimBus* bus_;
  int station_;
  double t_s_ = 0.0;
};

}  // namespace flex::hal::sim

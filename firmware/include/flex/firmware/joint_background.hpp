// The background's work (thread mode): the received frames decoded and checked (E2E), their
// requests and the command passed to the control interrupt, parameter sets staged and designed,
// and after each control tick its events, the scope upload, the state and the heartbeat encoded
// into the transmit queue. Software double is allowed here (the coefficient design), never in the
// control interrupt.
//
// The background predicts the state its requests lead to (after_request over the telemetry's
// state), so that the frames of one pass are judged as the control interrupt will apply them:
// a command after a reset is kept, one before it is not; a parameter commit after an enable is
// refused. The control interrupt re-checks every request against its own state.
#pragma once

#include <cstdint>

#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/joint_config.hpp"
#include "flex/firmware/param_stager.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/firmware/scope_recorder.hpp"
#include "flex/firmware/tx_queue.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class JointBackground {
 public:
  void reset(const JointAppConfig& config, TorqueQ torque_limit_Nm);  // the set's clamp on u (BoardLimits)
  // Drains the receive ring. A frame waits in the ring while the request queue is full (it
  // would post a request): backpressure, nothing lost.
  void receive(BoardChannels& ch);
  // After a control tick: the tick's frames into the transmit queue. The scope buffer is read for
  // an upload only while its capture is complete and no request is pending.
  void after_tick(BoardChannels& ch, const ScopeRecorder& scope);

  TxQueue& tx() { return tx_; }
  int joint() const { return joint_; }
  const protocol::FrameCounts& counts() const { return inbox_.counts(); }
  const TorqueLoopParams& params() const { return stager_.active(); }
  std::uint32_t config_crc() const { return stager_.active_crc(); }
  bool uploading() const { return uploading_; }
  bool saving() const { return save_.saving; }
  bool bootloader_requested() const { return bootloader_requested_; }
  const BoardIdentity& identity() const { return identity_; }
  std::uint32_t frames_dropped() const { return tx_.dropped(); }
  std::uint32_t ticks_missed() const { return ticks_missed_; }  // control ticks the background never saw (overload)

 private:
  // Inline (defined in joint_background.cpp, their only user): each runs every tick.
  inline void refresh_view(BoardChannels& ch);  // the latest telemetry, and the prediction where nothing is pending
  bool post(const ControlRequest& r, BoardChannels& ch);  // false: the queue was full (counted)
  void ack(const protocol::ParamWriteMsg& p, protocol::AckStatus status);
  void handle(const protocol::JointInbox::Message& m, BoardChannels& ch);
  void handle_upload();
  void emit_scope_status(protocol::ScopePhase phase, std::uint16_t captured, const TauDotState& start);
  inline void count_lost(BoardChannels& ch);
  void settle_commit();  // the pending commit's ack, once the control interrupt has taken its request
  void start_save(const protocol::ParamWriteMsg& p);
  void step_save();  // one flash operation of the save in progress, its ack when it ends
  void answer(const protocol::BoardQueryMsg& q);
  void answer_boot(const protocol::BootCommandMsg& c);
  // A board info page's value; false: no such page.
  bool info_page(std::uint8_t page, std::uint32_t& value) const;
  // A scope arm or abort posted and not yet applied: the capture's buffer may change under an upload.
  bool scope_request_pending() const { return static_cast<std::int32_t>(scope_posted_ - latest_.requests_applied) > 0; }

  int joint_ = 1;
  bool classic_ = false;
  std::uint32_t state_period_ticks_ = 1, state_phase_ticks_ = 0, heartbeat_ticks_ = 1, heartbeat_phase_ticks_ = 0;
  TorqueQ torque_limit_Nm_{};
  protocol::JointInbox inbox_{1, false};
  protocol::JointInbox::Message message_{};  // the latest frame's, decoded in place
  ParamStager stager_{};
  TxQueue tx_{};
  // The prediction: the telemetry's state and scope with this side's requests not yet applied.
  protocol::JointState view_ = protocol::JointState::kBoot;
  Telemetry latest_{};
  std::uint32_t posted_ = 0, scope_posted_ = 0;  // requests posted; the count at the last scope arm or abort
  // A committed parameter set on its way to the control interrupt: its request's number, the
  // refusals counted before it, and the frame its ack answers. Parameter frames wait in the
  // receive ring meanwhile (only while the motor is off: no command waits behind them for long).
  struct PendingCommit {
    bool pending = false;
    std::uint32_t request = 0, refused_before = 0;
    protocol::ParamWriteMsg frame{};
    TorqueQ torque_limit_Nm{};  // the set's clamp on u, for the commands after it
  } commit_{};
  // A save of the active set in progress (parameter frames wait in the receive ring meanwhile).
  struct PendingSave {
    bool saving = false;
    protocol::ParamWriteMsg frame{};
  } save_{};
  BoardIdentity identity_{};
  bool bootloader_requested_ = false;  // a begin taken: the platform resets into the bootloader
  ParamsStorage* storage_ = nullptr;
  bool uploading_ = false;
  std::uint16_t upload_index_ = 0;
  std::uint32_t last_tick_ = 0, ticks_missed_ = 0, rx_lost_ = 0, events_lost_ = 0;
  std::uint8_t state_counter_ = 0, emergency_counter_ = 0, ack_counter_ = 0, heartbeat_counter_ = 0;
  std::uint8_t scope_status_counter_ = 0, scope_data_counter_ = 0;
};

}  // namespace flex::fw

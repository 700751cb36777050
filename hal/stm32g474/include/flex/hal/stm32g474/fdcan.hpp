// FDCAN1 of the STM32G474 as the joint board's CAN port (RM0440 section 44): configured once with
// the bit timing of fdcan_bit_timing.hpp, standard-identifier filters that accept only the
// board's own frames into Rx FIFO 0 (everything else, extended and remote frames rejected by the
// controller), the 3-buffer Tx FIFO, the receive interrupt on line 0 and the error states on
// line 1. `Bus` reads and writes 32-bit words at absolute addresses (register_bus.hpp): the
// registers on the board, a register-level model in the tests.
//
// The interrupt side takes one frame per call (receive(): no loop over frames in an interrupt;
// the platform re-enters while pending() says more wait), and acknowledges it at once, so that
// the 3-element FIFO is free again before the next frame ends. A frame that arrives while the
// FIFO is full is lost in the controller (blocking mode, 44.3.6): the controller flags it, not how
// many, so lost_events() counts the flags seen (at least one frame each).
// Bus-off (TEC > 255): the controller sets INIT itself and stops; recover() clears INIT when the
// protocol's policy says so, and the controller rejoins after 129 x 11 recessive bits.
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/fdcan_bit_timing.hpp"
#include "flex/hal/stm32g474/fdcan_registers.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"
#include "flex/protocol/can_frame.hpp"

namespace flex::hal::stm32g474 {

struct FdcanSettings {
  FdcanTiming timing{};           // compute_fdcan_timing(kernel clock, ...): must be ok
  bool fd = true;                 // CAN FD with bit-rate switching; false: classic CAN 2.0 only
  const std::uint16_t* accept_ids = nullptr;  // the standard identifiers this board takes
  int accept_count = 0;                       // at most 2 x 28 (a dual-ID filter element holds two)
  std::uint32_t max_polls = 1000;             // reads of CCCR while INIT settles (clock-domain sync)
};

struct FdcanErrors {
  std::uint32_t tec = 0, rec = 0;
  bool warning = false, passive = false, bus_off = false;
};

template <RegisterBus Bus>
class G474Fdcan {
 public:
  static constexpr int kMaxAcceptIds = 2 * static_cast<int>(fdcan::kStdFilterCount);

  constexpr G474Fdcan(Bus& bus, std::uint32_t registers = fdcan::kFdcan1Base, std::uint32_t message_ram = fdcan::kMessageRamBase)
      : bus_(bus), reg_(registers), ram_(message_ram) {}

  // Initialization mode, the configuration, normal mode again. False: a timing that is not ok,
  // too many identifiers, or INIT that did not follow (the controller is left in INIT).
  bool configure(const FdcanSettings& s) {
    using namespace fdcan;
    if (!s.timing.ok || s.accept_count < 0 || s.accept_count > kMaxAcceptIds || (s.accept_count > 0 && s.accept_ids == nullptr)) {
      return false;
    }
    write(kCccr, cccr::kInit);
    if (!wait_init(true, s.max_polls)) return false;
    write(kCccr, cccr::kInit | cccr::kCce);
    write(kNbtp, nbtp(s.timing.nominal));
    write(kDbtp, dbtp(s.timing.data, s.fd));
    write(kTdcr, s.fd ? tdcr(s.timing.data) : 0u);
    write(kCccr, cccr::kInit | cccr::kCce | (s.fd ? cccr::kFdoe | cccr::kBrse : 0u));
    // The board's identifiers, two to a dual-ID element; the rest of the list disabled.
    const int elements = (s.accept_count + 1) / 2;
    for (int e = 0; e < static_cast<int>(kStdFilterCount); ++e) {
      std::uint32_t word = sfe::kSftDisabled << sfe::kSftShift;
      if (e < elements) {
        const std::uint32_t a = s.accept_ids[2 * e] & 0x7FFu;
        const std::uint32_t b = 2 * e + 1 < s.accept_count ? s.accept_ids[2 * e + 1] & 0x7FFu : a;
        word = sfe::kSftDual << sfe::kSftShift | sfe::kSfecFifo0 << sfe::kSfecShift | a << sfe::kId1Shift | b;
      }
      bus_.write32(ram_ + kStdFilters + 4 * static_cast<std::uint32_t>(e), word);
    }
    write(kRxgfc, static_cast<std::uint32_t>(elements) << rxgfc::kLssShift | rxgfc::kReject << rxgfc::kAnfsShift |
                      rxgfc::kReject << rxgfc::kAnfeShift | rxgfc::kRrfs | rxgfc::kRrfe);
    write(kTxbc, 0);  // Tx FIFO
    write(kIe, ir::kRf0n | ir::kRf0l | ir::kBo | ir::kEp | ir::kEw);
    write(kIls, ils::kPerr | ils::kBerr);  // the receive group on line 0, the error states on line 1
    write(kIle, ile::kEint0 | ile::kEint1);
    write(kIr, ~0u);
    write(kCccr, (s.fd ? cccr::kFdoe | cccr::kBrse : 0u));  // INIT cleared (CCE with it)
    return wait_init(false, s.max_polls);
  }

  // Receive interrupt: the oldest frame of Rx FIFO 0 into out, acknowledged; false if empty.
  bool receive(protocol::CanFrame& out) {
    using namespace fdcan;
    const std::uint32_t ir_now = read(kIr);
    if ((ir_now & ir::kRf0l) != 0) ++lost_events_;
    write(kIr, ir_now & (ir::kRf0n | ir::kRf0l));
    const std::uint32_t status = read(kRxf0s);
    if ((status & rxf0s::kFillMask) == 0) return false;
    const std::uint32_t get = (status & rxf0s::kGetMask) >> rxf0s::kGetShift;
    const std::uint32_t at = ram_ + kRxFifo0 + get * kElementBytes;
    const std::uint32_t r0 = bus_.read32(at), r1 = bus_.read32(at + 4);
    out.id = (r0 >> element::kStdIdShift) & 0x7FFu;
    out.fd = (r1 & element::kFdf) != 0;
    out.brs = (r1 & element::kBrs) != 0;
    out.len = dlc_bytes(r1 >> element::kDlcShift);
    for (std::uint32_t w = 0; w < (out.len + 3u) / 4u; ++w) {  // at most 16 words of one frame
      const std::uint32_t v = bus_.read32(at + element::kDataOffset + 4 * w);
      for (std::uint32_t b = 0; b < 4 && 4 * w + b < out.len; ++b) out.data[4 * w + b] = static_cast<std::uint8_t>(v >> (8 * b));
    }
    write(kRxf0a, get);
    return true;
  }
  bool pending() const { return (read(fdcan::kRxf0s) & fdcan::rxf0s::kFillMask) != 0; }

  // One frame into the Tx FIFO; false if its three buffers are all pending (the caller keeps it).
  bool transmit(const protocol::CanFrame& f) {
    using namespace fdcan;
    const std::uint32_t status = read(kTxfqs);
    if ((status & txfqs::kFull) != 0) return false;
    const std::uint32_t put = (status & txfqs::kPutMask) >> txfqs::kPutShift;
    const std::uint32_t at = ram_ + kTxBuffers + put * kElementBytes;
    bus_.write32(at, (f.id & 0x7FFu) << element::kStdIdShift);
    bus_.write32(at + 4, (f.fd ? element::kFdf : 0u) | (f.fd && f.brs ? element::kBrs : 0u) | dlc_of(f.len) << element::kDlcShift);
    for (std::uint32_t w = 0; w < (f.len + 3u) / 4u; ++w) {
      std::uint32_t v = 0;
      for (std::uint32_t b = 0; b < 4 && 4 * w + b < f.len; ++b) v |= std::uint32_t{f.data[4 * w + b]} << (8 * b);
      bus_.write32(at + element::kDataOffset + 4 * w, v);
    }
    write(kTxbar, 1u << put);
    return true;
  }

  FdcanErrors errors() const {
    using namespace fdcan;
    const std::uint32_t e = read(kEcr), p = read(kPsr);
    return {e & ecr::kTecMask, (e & ecr::kRecMask) >> ecr::kRecShift, (p & psr::kEw) != 0, (p & psr::kEp) != 0, (p & psr::kBo) != 0};
  }
  // Bus-off recovery begins (INIT cleared: 129 x 11 recessive bits, then error active); false if
  // the controller is not in bus-off, or its recovery has begun already (INIT clear, BO still set).
  bool recover() {
    using namespace fdcan;
    const std::uint32_t control = read(kCccr);
    if ((read(kPsr) & psr::kBo) == 0 || (control & cccr::kInit) == 0) return false;
    write(kCccr, control & ~(cccr::kInit | cccr::kCce));
    return true;
  }
  std::uint32_t lost_events() const { return lost_events_; }

 private:
  std::uint32_t read(std::uint32_t offset) const { return bus_.read32(reg_ + offset); }
  void write(std::uint32_t offset, std::uint32_t value) { bus_.write32(reg_ + offset, value); }
  bool wait_init(bool set, std::uint32_t polls) const {
    for (std::uint32_t k = 0; k < polls; ++k) {
      if (((read(fdcan::kCccr) & fdcan::cccr::kInit) != 0) == set) return true;
    }
    return false;
  }

  Bus& bus_;
  std::uint32_t reg_, ram_;
  std::uint32_t lost_events_ = 0;
};

}  // namespace flex::hal::stm32g474

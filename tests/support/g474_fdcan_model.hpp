// A register-level model of FDCAN1 of the STM32G474 (RM0440 section 44), written from the
// reference manual for the tests of the driver (hal/stm32g474/fdcan.hpp), which cannot run on the
// part here. Modelled: CCCR's INIT and CCE (configuration registers written only with both set,
// CCE only while INIT, cleared with it; setting CCE resets the FIFO states, 44.3.4), the message
// RAM (44.3.6) with its fixed layout, standard filter elements in list order (44.3.11: range,
// dual, classic and disabled; store in FIFO 0 or 1, reject; the first match ends the search) and
// RXGFC's handling of the rest (ANFS, remote frames), Rx FIFO 0 with its get, put and fill level,
// acknowledged through RXF0A, full in blocking mode (a new frame lost, RF0L) or overwrite mode
// (the oldest overwritten), the Tx FIFO's put index, free level and TXBAR requests sent in FIFO
// order, IR's rc_w1 flags, the error counters' warning and passive states and bus-off (TEC above
// 255: BO, INIT set by the controller; after INIT is cleared, 129 sequences of 11 recessive bits
// to error active). The bus side is the test's: deliver() a frame, take() what the board sent.
#pragma once

#include <cstdint>
#include <vector>

#include "flex/hal/stm32g474/fdcan_registers.hpp"
#include "flex/protocol/can_frame.hpp"

namespace flex::test {

class G474FdcanModel {
 public:
  G474FdcanModel() : ram_(hal::stm32g474::fdcan::kMessageRamBytes / 4, 0) {}

  // The bus (RegisterBus).
  std::uint32_t read32(std::uint32_t address) {
    namespace c = hal::stm32g474::fdcan;
    if (in_ram(address)) return ram_[(address - c::kMessageRamBase) / 4];
    switch (address - c::kFdcan1Base) {
      case c::kCccr: return cccr_;
      case c::kNbtp: return nbtp_;
      case c::kDbtp: return dbtp_;
      case c::kTdcr: return tdcr_;
      case c::kEcr: return (tec_ > 255 ? 255u : tec_) | rec_ << c::ecr::kRecShift;
      case c::kPsr: return (tec_ >= 96 || rec_ >= 96 ? c::psr::kEw : 0u) | (tec_ >= 128 || rec_ >= 128 ? c::psr::kEp : 0u) |
                           (bus_off_ ? c::psr::kBo : 0u);
      case c::kIr: return ir_;
      case c::kIe: return ie_;
      case c::kIls: return ils_;
      case c::kIle: return ile_;
      case c::kRxgfc: return rxgfc_;
      case c::kRxf0s:
        return fill_ | get_ << c::rxf0s::kGetShift | put_ << c::rxf0s::kPutShift | (fill_ == 3 ? c::rxf0s::kFull : 0u) |
               ((ir_ & c::ir::kRf0l) != 0 ? c::rxf0s::kLost : 0u);
      case c::kTxbc: return txbc_;
      case c::kTxfqs:
        return (3 - tx_count_) | tx_get_ << 8 | tx_put_ << c::txfqs::kPutShift | (tx_count_ == 3 ? c::txfqs::kFull : 0u);
      case c::kTxbrp: return tx_pending_;
      default: return 0;
    }
  }

  void write32(std::uint32_t address, std::uint32_t value) {
    namespace c = hal::stm32g474::fdcan;
    if (in_ram(address)) {
      ram_[(address - c::kMessageRamBase) / 4] = value;
      return;
    }
    const bool configurable = (cccr_ & c::cccr::kInit) != 0 && (cccr_ & c::cccr::kCce) != 0;
    switch (address - c::kFdcan1Base) {
      case c::kCccr: return write_cccr(value, configurable);
      case c::kNbtp: if (configurable) nbtp_ = value; return;
      case c::kDbtp: if (configurable) dbtp_ = value; return;
      case c::kTdcr: if (configurable) tdcr_ = value; return;
      case c::kRxgfc: if (configurable) rxgfc_ = value; return;
      case c::kTxbc: if (configurable) txbc_ = value; return;
      case c::kIr: ir_ &= ~value; return;
      case c::kIe: ie_ = value; return;
      case c::kIls: ils_ = value; return;
      case c::kIle: ile_ = value; return;
      case c::kRxf0a: return acknowledge(value & 0x7u);
      case c::kTxbar: if ((cccr_ & c::cccr::kCce) == 0) request(value & 0x7u); return;
      default: return;
    }
  }

  // The bus side. A frame from another node: true if the controller stored it in Rx FIFO 0.
  bool deliver(const protocol::CanFrame& f, bool remote = false) {
    namespace c = hal::stm32g474::fdcan;
    if ((cccr_ & c::cccr::kInit) != 0 || bus_off_) return false;  // not on the bus
    if (f.fd && (cccr_ & c::cccr::kFdoe) == 0) return false;       // an FD frame answered with an error frame
    if (remote && (rxgfc_ & c::rxgfc::kRrfs) != 0) return false;
    int fifo = static_cast<int>((rxgfc_ >> c::rxgfc::kAnfsShift) & 3u);  // no filter matched: ANFS
    std::uint32_t index = 0;
    bool matched = false;
    const std::uint32_t list = (rxgfc_ >> c::rxgfc::kLssShift) & 0x1Fu;
    for (std::uint32_t e = 0; e < (list > 28 ? 28u : list) && !matched; ++e) {
      const std::uint32_t s = ram_[(c::kStdFilters + 4 * e) / 4];
      const std::uint32_t sft = s >> c::sfe::kSftShift, sfec = (s >> c::sfe::kSfecShift) & 7u;
      const std::uint32_t id1 = (s >> c::sfe::kId1Shift) & 0x7FFu, id2 = s & 0x7FFu;
      if (sft == c::sfe::kSftDisabled || sfec == c::sfe::kSfecDisable) continue;
      const bool hit = sft == c::sfe::kSftRange ? f.id >= id1 && f.id <= id2
                       : sft == c::sfe::kSftDual ? f.id == id1 || f.id == id2
                                                 : (f.id & id2) == (id1 & id2);
      if (!hit) continue;
      matched = true;
      index = e;
      fifo = sfec == c::sfe::kSfecFifo0 ? 0 : sfec == c::sfe::kSfecFifo1 ? 1 : 2;  // 011 reject (priority codes not modelled)
    }
    if (fifo == 1) {
      ++fifo1_frames_;
      return false;
    }
    if (fifo != 0) return false;
    if (fill_ == 3) {
      if ((rxgfc_ & c::rxgfc::kF0om) == 0) {  // blocking: the new frame is lost
        ir_ |= c::ir::kRf0l;
        ++lost_;
        return false;
      }
      get_ = (get_ + 1) % 3;  // overwrite: the oldest goes
      --fill_;
    }
    const std::uint32_t at = (c::kRxFifo0 + put_ * c::kElementBytes) / 4;
    ram_[at] = f.id << c::element::kStdIdShift;
    ram_[at + 1] = (matched ? index << 24 : c::element::kAnmf) | (f.fd ? c::element::kFdf : 0u) | (f.brs ? c::element::kBrs : 0u) |
                   c::dlc_of(f.len) << c::element::kDlcShift;
    for (std::uint32_t w = 0; w < 16; ++w) {
      std::uint32_t v = 0;
      for (std::uint32_t b = 0; b < 4; ++b) v |= std::uint32_t{4 * w + b < f.len ? f.data[4 * w + b] : std::uint8_t{0}} << (8 * b);
      ram_[at + 2 + w] = v;
    }
    put_ = (put_ + 1) % 3;
    ++fill_;
    ir_ |= c::ir::kRf0n | (fill_ == 3 ? c::ir::kRf0f : 0u);
    return true;
  }

  // The oldest requested Tx buffer goes on the bus (FIFO order); false if none, or not on the bus.
  bool take(protocol::CanFrame& f) {
    namespace c = hal::stm32g474::fdcan;
    if ((cccr_ & c::cccr::kInit) != 0 || bus_off_ || (tx_pending_ & (1u << tx_get_)) == 0) return false;
    const std::uint32_t at = (c::kTxBuffers + tx_get_ * c::kElementBytes) / 4;
    f.id = (ram_[at] >> c::element::kStdIdShift) & 0x7FFu;
    f.fd = (ram_[at + 1] & c::element::kFdf) != 0 && (cccr_ & c::cccr::kFdoe) != 0;
    f.brs = f.fd && (ram_[at + 1] & c::element::kBrs) != 0 && (cccr_ & c::cccr::kBrse) != 0;
    f.len = c::dlc_bytes(ram_[at + 1] >> c::element::kDlcShift);
    if (!f.fd && f.len > 8) f.len = 8;
    for (std::uint32_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(ram_[at + 2 + i / 4] >> (8 * (i % 4)));
    tx_pending_ &= ~(1u << tx_get_);
    tx_get_ = (tx_get_ + 1) % 3;
    --tx_count_;
    ir_ |= c::ir::kTc;
    return true;
  }

  // Errors on the bus: the counters as the protocol controller keeps them; above 255 transmit
  // errors, bus-off (the controller sets INIT itself).
  void set_error_counters(std::uint32_t tec, std::uint32_t rec) {
    namespace c = hal::stm32g474::fdcan;
    tec_ = tec;
    rec_ = rec;
    if (tec_ > 255 && !bus_off_) {
      bus_off_ = true;
      recovery_ = 0;
      cccr_ |= c::cccr::kInit;
      ir_ |= c::ir::kBo;
    }
  }
  // n sequences of 11 recessive bits monitored; with INIT clear they count toward recovery (129).
  void bus_idle(int n) {
    namespace c = hal::stm32g474::fdcan;
    if (!bus_off_ || (cccr_ & c::cccr::kInit) != 0) return;
    recovery_ += n;
    if (recovery_ >= 129) {
      bus_off_ = false;
      tec_ = rec_ = 0;
      ir_ |= c::ir::kBo;
    }
  }
  void stick_init(bool stuck) { init_stuck_ = stuck; }  // INIT never follows a write (a controller without its clock)

  // The interrupt lines (44.3.3): a flag raises its line when enabled in IE, its group assigned to
  // the line by ILS (the Rx FIFO 0 group: RF0N, RF0F, RF0L; the protocol-error group: EP, EW,
  // BO; the rest here on line 0), and the line enabled in ILE.
  bool line_pending(int line) const {
    namespace c = hal::stm32g474::fdcan;
    const std::uint32_t active = ir_ & ie_;
    const std::uint32_t rx = c::ir::kRf0n | c::ir::kRf0f | c::ir::kRf0l, protocol = c::ir::kEp | c::ir::kEw | c::ir::kBo;
    const int rx_line = (ils_ & c::ils::kRxFifo0) != 0 ? 1 : 0, protocol_line = (ils_ & c::ils::kPerr) != 0 ? 1 : 0;
    const bool raised = ((active & rx) != 0 && rx_line == line) || ((active & protocol) != 0 && protocol_line == line) ||
                        ((active & ~(rx | protocol)) != 0 && line == 0);
    return raised && (ile_ & (line == 0 ? c::ile::kEint0 : c::ile::kEint1)) != 0;
  }

  std::uint32_t lost() const { return lost_; }
  std::uint32_t fifo1_frames() const { return fifo1_frames_; }
  std::uint32_t ram_word(std::uint32_t offset) const { return ram_[offset / 4]; }

 private:
  static bool in_ram(std::uint32_t address) {
    namespace c = hal::stm32g474::fdcan;
    return address >= c::kMessageRamBase && address < c::kMessageRamBase + c::kMessageRamBytes;
  }

  void write_cccr(std::uint32_t value, bool configurable) {
    namespace c = hal::stm32g474::fdcan;
    if (init_stuck_) return;
    const bool init = (value & c::cccr::kInit) != 0, was_init = (cccr_ & c::cccr::kInit) != 0;
    std::uint32_t next = cccr_ & ~(c::cccr::kInit | c::cccr::kCce);
    if (init) next |= c::cccr::kInit;
    if (init && was_init && (value & c::cccr::kCce) != 0) {
      if ((cccr_ & c::cccr::kCce) == 0) {  // setting CCE resets the FIFO states (44.3.4)
        fill_ = get_ = put_ = 0;
        tx_count_ = tx_get_ = tx_put_ = 0;
        tx_pending_ = 0;
      }
      next |= c::cccr::kCce;
    }
    const std::uint32_t protected_bits = c::cccr::kFdoe | c::cccr::kBrse;
    if (configurable) next = (next & ~protected_bits) | (value & protected_bits);
    cccr_ = next;
  }

  void acknowledge(std::uint32_t index) {
    if (fill_ == 0 || index > 2) return;
    const std::uint32_t taken = (index + 3 - get_) % 3 + 1;
    fill_ = taken > fill_ ? 0 : fill_ - taken;
    get_ = (index + 1) % 3;
  }

  void request(std::uint32_t bits) {
    for (std::uint32_t k = 0; k < 3; ++k) {
      if ((bits & (1u << k)) == 0 || (tx_pending_ & (1u << k)) != 0 || tx_count_ == 3) continue;
      tx_pending_ |= 1u << k;
      tx_put_ = (tx_put_ + 1) % 3;
      ++tx_count_;
    }
  }

  std::vector<std::uint32_t> ram_;
  std::uint32_t cccr_ = hal::stm32g474::fdcan::cccr::kInit;  // reset value 0x0000 0001 (44.4.6)
  std::uint32_t nbtp_ = 0x0600'0A03, dbtp_ = 0x0000'0A33, tdcr_ = 0;  // reset values (44.4.3, 44.4.7)
  std::uint32_t ir_ = 0, ie_ = 0, ils_ = 0, ile_ = 0, rxgfc_ = 0, txbc_ = 0;
  std::uint32_t fill_ = 0, get_ = 0, put_ = 0;
  std::uint32_t tx_count_ = 0, tx_get_ = 0, tx_put_ = 0, tx_pending_ = 0;
  std::uint32_t tec_ = 0, rec_ = 0;
  bool bus_off_ = false, init_stuck_ = false;
  int recovery_ = 0;
  std::uint32_t lost_ = 0, fifo1_frames_ = 0;
};

}  // namespace flex::test

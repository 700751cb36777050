// FDCAN1 of the STM32G474 as facts from RM0440 section 44 ("FD controller area network"): the
// register offsets and bits the driver (fdcan.hpp) uses, and the message RAM, whose layout on
// the G4 is fixed (44.3.6, Figure 670: no start-address registers; three Rx elements per FIFO,
// three Tx buffers, every element with a 64-byte data field).
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474::fdcan {

// Memory map (RM0440 2.2.2, Table 3; 44.3.6).
inline constexpr std::uint32_t kFdcan1Base = 0x4000'6400;
inline constexpr std::uint32_t kMessageRamBase = 0x4000'A400;  // FDCAN1's; FDCAN2 +0x350, FDCAN3 +0x6A0
inline constexpr std::uint32_t kMessageRamBytes = 0x350;       // 212 words per instance

// Register offsets (44.4.38, the register map).
inline constexpr std::uint32_t kDbtp = 0x00C, kCccr = 0x018, kNbtp = 0x01C, kEcr = 0x040, kPsr = 0x044, kTdcr = 0x048;
inline constexpr std::uint32_t kIr = 0x050, kIe = 0x054, kIls = 0x058, kIle = 0x05C, kRxgfc = 0x080;
inline constexpr std::uint32_t kRxf0s = 0x090, kRxf0a = 0x094, kTxbc = 0x0C0, kTxfqs = 0x0C4, kTxbrp = 0x0C8, kTxbar = 0x0CC;

// FDCAN_CCCR (44.4.6). Configuration registers are writable only with INIT and CCE set; CCE only
// while INIT is set, and clearing INIT clears CCE (44.3.4).
namespace cccr {
inline constexpr std::uint32_t kInit = 1u << 0, kCce = 1u << 1, kFdoe = 1u << 8, kBrse = 1u << 9;
}
// FDCAN_ECR (44.4.12), FDCAN_PSR (44.4.13).
namespace ecr {
inline constexpr std::uint32_t kTecMask = 0xFF, kRecShift = 8, kRecMask = 0x7F << kRecShift;
}
namespace psr {
inline constexpr std::uint32_t kEp = 1u << 5, kEw = 1u << 6, kBo = 1u << 7;
}
// FDCAN_IR / FDCAN_IE (44.4.15, 44.4.16: the G4's own layout, bits 0 to 23; IR is rc_w1).
namespace ir {
inline constexpr std::uint32_t kRf0n = 1u << 0, kRf0f = 1u << 1, kRf0l = 1u << 2, kTc = 1u << 7, kEp = 1u << 17, kEw = 1u << 18,
                               kBo = 1u << 19;
}
// FDCAN_ILS (44.4.17): one bit per group (0: line 0, 1: line 1); FDCAN_ILE (44.4.18).
namespace ils {
inline constexpr std::uint32_t kRxFifo0 = 1u << 0, kBerr = 1u << 5, kPerr = 1u << 6;  // PERR: EW, BO ...
}
namespace ile {
inline constexpr std::uint32_t kEint0 = 1u << 0, kEint1 = 1u << 1;
}
// FDCAN_RXGFC (44.4.19).
namespace rxgfc {
inline constexpr std::uint32_t kRrfe = 1u << 0, kRrfs = 1u << 1, kAnfeShift = 2, kAnfsShift = 4, kF1om = 1u << 8, kF0om = 1u << 9;
inline constexpr std::uint32_t kLssShift = 16, kLseShift = 24;
inline constexpr std::uint32_t kAcceptFifo0 = 0, kAcceptFifo1 = 1, kReject = 2;  // ANFS / ANFE codes
}
// FDCAN_RXF0S (44.4.22), FDCAN_RXF0A (44.4.23).
namespace rxf0s {
inline constexpr std::uint32_t kFillMask = 0xF, kGetShift = 8, kGetMask = 0x3u << kGetShift, kPutShift = 16, kFull = 1u << 24,
                               kLost = 1u << 25;
}
// FDCAN_TXBC (44.4.26), FDCAN_TXFQS (44.4.27).
namespace txbc {
inline constexpr std::uint32_t kTfqm = 1u << 24;  // 0: Tx FIFO
}
namespace txfqs {
inline constexpr std::uint32_t kFreeMask = 0x7, kPutShift = 16, kPutMask = 0x3u << kPutShift, kFull = 1u << 21;
}

// The message RAM of one instance (44.3.6; the offsets are those of Figure 670, consistent with
// the element counts and sizes of the text and its end at 0x34C).
inline constexpr std::uint32_t kStdFilters = 0x000, kStdFilterCount = 28;  // one word each
inline constexpr std::uint32_t kRxFifo0 = 0x0B0, kRxFifo1 = 0x188;         // 3 elements of 18 words
inline constexpr std::uint32_t kTxBuffers = 0x278;                         // 3 elements of 18 words
inline constexpr std::uint32_t kElementBytes = 72, kFifoElements = 3, kTxBufferCount = 3;

// Standard filter element S0 (44.3.11): SFT[31:30], SFEC[29:27], SFID1[26:16], SFID2[10:0].
namespace sfe {
inline constexpr std::uint32_t kSftShift = 30, kSfecShift = 27, kId1Shift = 16;
inline constexpr std::uint32_t kSftRange = 0, kSftDual = 1, kSftClassic = 2, kSftDisabled = 3;
inline constexpr std::uint32_t kSfecDisable = 0, kSfecFifo0 = 1, kSfecFifo1 = 2, kSfecReject = 3;
}
// Rx element R0/R1 (44.3.8) and Tx element T0/T1 (44.3.9); data from the third word, little-endian.
namespace element {
inline constexpr std::uint32_t kEsi = 1u << 31, kXtd = 1u << 30, kRtr = 1u << 29, kStdIdShift = 18;
inline constexpr std::uint32_t kAnmf = 1u << 31, kFdf = 1u << 21, kBrs = 1u << 20, kDlcShift = 16;
inline constexpr std::uint32_t kDataOffset = 8;
}

// DLC to payload bytes and back (ISO 11898-1; 44.3.4 Table 409).
constexpr std::uint8_t dlc_bytes(std::uint32_t dlc) {
  constexpr std::uint8_t kBytes[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return kBytes[dlc & 0xF];
}
constexpr std::uint32_t dlc_of(std::uint8_t bytes) {
  if (bytes <= 8) return bytes;
  if (bytes <= 24) return 9 + (bytes - 9) / 4;  // 12 16 20 24 -> 9 10 11 12
  return bytes <= 32 ? 13 : bytes <= 48 ? 14 : 15;
}

}  // namespace flex::hal::stm32g474::fdcan

// Where a board keeps its torque-loop parameters across resets: the background starts a save of
// the active set on a save request (protocol::kSaveParam) and steps it one flash operation a pass,
// so that no pass holds the processor for more than one operation. The board's platform provides
// it (FlashParamsStorage over its flash, hal/flash.hpp); a board without one refuses saves
// (AckStatus::kNoStorage).
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/config_store.hpp"

namespace flex::fw {

class ParamsStorage {
 public:
  enum class Step : std::uint8_t { kBusy, kDone, kFailed };
  // Starts saving params (copied: the active set may change meanwhile); false: refused, nothing starts.
  virtual bool begin_save(const TorqueLoopParams& params) = 0;
  virtual Step step() = 0;  // one flash operation; kDone once the new record is the newest

 protected:
  ~ParamsStorage() = default;  // not deleted through this interface (no heap on a board)
};

// The parameters record (joint_params_record.hpp) in a two-page ConfigStore.
template <hal::Flash F>
class FlashParamsStorage final : public ParamsStorage {
 public:
  FlashParamsStorage(F& flash, std::uint32_t first_page_offset) : store_(flash, first_page_offset) {}

  // The saved set, validated, into out when check.ok(); found false when there is none. A record of
  // another format, or one the rules refuse (that rule in check), leaves out untouched: the
  // image's defaults stand.
  struct Loaded {
    bool found = false;
    ParamsRecordCheck check{};
    std::uint32_t sequence = 0;
  };
  Loaded load(TorqueLoopParams& out) const {
    std::uint8_t record[kJointParamsRecordBytes];
    const auto l = store_.load(record, sizeof record);
    if (!l.found) return {};
    return {true, read_params_record(record, l.bytes, l.format, out), l.sequence};
  }

  bool begin_save(const TorqueLoopParams& params) override {
    write_params_record(params, record_);
    return store_.begin_save(record_, kJointParamsRecordBytes, kJointParamsRecordFormat) == hal::FlashStatus::kOk;
  }
  Step step() override {
    if (!store_.saving()) return Step::kDone;
    if (store_.step() != hal::FlashStatus::kOk) return Step::kFailed;
    return store_.saving() ? Step::kBusy : Step::kDone;
  }

 private:
  ConfigStore<F> store_;
  std::uint8_t record_[kJointParamsRecordBytes] = {};
};

}  // namespace flex::fw

// What the GPU tells the host about a recording, without waiting: timestamps around each
// pass, and a completion marker. Each recording (a view's frame, or a csk_vk_cmd_prepare)
// gets a serial number and ends by writing it into a small host-visible buffer, so the
// library can read, never wait, how far the GPU has got. That proves a recording was
// submitted and executed, which a dropped command buffer never is: it decides when
// generated resources exist (context.cpp) and which frame a slot's timestamps belong to.
#pragma once

#include "vk_device.h"

#include "../core/host_memory.h"

#include <cloudsky/cloudsky.h>

#include <mutex>

namespace csk::vk {

// The passes recorded in one slot, and which recording filled it.
struct TimelineSlot {
    uint64_t frame_index = 0;
    uint32_t serial = 0; // 0: never recorded
    uint32_t pass_count = 0;
    const char* pass_names[CSK_MAX_PASSES] = {};
};

// The timings of one of the last recordings, kept after its query slot is reused.
struct KeptTimings {
    enum class State : uint8_t { Empty, Pending, Read, Lost };
    State state = State::Empty; // Pending: its slot still holds it; Lost: the slot was reused first
    uint32_t serial = 0;
    uint64_t frame_index = 0;
    csk_timings timings{}; // when Read
};

class Timeline {
  public:
    // `slot_count` recordings may be in flight; `timestamps` false: markers only. The
    // timings of the last `kept` recordings (at least slot_count) stay readable after their
    // query slots are reused: they are read from the queries when a reader asks or when the
    // slot is reused, whichever comes first, into memory from `host`.
    csk_result create(const Device& d, HostMemory& host, uint32_t slot_count, bool timestamps, const char* what,
                      uint32_t kept = 0);
    void destroy(const Device& d, HostMemory& host);

    // True once the GPU has finished the recording with this serial (never waits).
    bool has_completed(uint32_t serial) const;
    uint32_t next_serial() const { return next_serial_; }
    VkDeviceSize gpu_bytes() const { return marker_.bytes(); }

    // The serial of the recording that last filled `slot` (0: none).
    uint32_t slot_serial(uint32_t slot) const;

    // Timings of the newest finished recording: CSK_SUCCESS or CSK_NOT_READY.
    csk_result read_newest(const Device& d, csk_timings* out) const;
    // Timings of the recording of `frame_index`: CSK_SUCCESS; CSK_NOT_READY (recorded, not
    // finished on the GPU, or not recorded yet: newer than every recording); CSK_NOT_AVAILABLE
    // (not among the kept recordings, or its slot was reused before it finished: dropped).
    csk_result read_frame(const Device& d, uint64_t frame_index, csk_timings* out) const;

  private:
    friend class Recording;
    csk_result read_slot(const Device& d, const TimelineSlot& slot, uint32_t index, csk_timings* out) const;
    // Under mutex_: the kept entry of `serial`, read from its slot if it finished (Pending ->
    // Read); `reusing` marks it Lost when it has not (its slot is being reused).
    void settle(const Device& d, KeptTimings& entry, bool reusing) const;
    KeptTimings* kept_entry(uint32_t serial) const { return &kept_[serial % kept_count_]; }

    Buffer marker_;                         // uint32 serials: the newest finished recording, then per slot
    VkQueryPool queries_ = VK_NULL_HANDLE;  // 2 * CSK_MAX_PASSES per slot
    uint32_t slot_count_ = 0;
    uint32_t next_serial_ = 1;              // written by the one recording thread of this timeline
    TimelineSlot slots_[8];
    KeptTimings* kept_ = nullptr;           // ring of kept_count_ entries, by serial
    uint32_t kept_count_ = 0;
    uint64_t newest_frame_index_ = 0;       // of the newest published recording
    bool any_published_ = false;
    mutable std::mutex mutex_;              // slots_ and kept_, between the recording thread and readers
};

// One recording into a timeline slot: begin() resets the slot's queries, pass() brackets a
// pass with timestamps, end() writes the completion marker and publishes the slot. A
// recording that is abandoned before end() (an error) leaves the slot as it was.
class Recording {
  public:
    Recording(const Device& d, Timeline* timeline, VkCommandBuffer cmd, uint32_t slot, uint64_t frame_index);
    uint32_t serial() const { return pending_.serial; }
    void begin_pass(const char* name);
    void end_pass();
    void end();

  private:
    const Device& d_;
    Timeline* timeline_; // nullptr: nothing is timed or marked
    VkCommandBuffer cmd_;
    uint32_t slot_;
    TimelineSlot pending_;
};

} // namespace csk::vk

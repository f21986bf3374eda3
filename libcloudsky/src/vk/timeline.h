// What the GPU tells the host about a recording, without waiting: timestamps around each
// pass, and a completion marker. Each recording (a view's frame, or a csk_vk_cmd_prepare)
// gets a serial number and ends by writing it into a small host-visible buffer, so the
// library can read, never wait, how far the GPU has got. That proves a recording was
// submitted and executed, which a dropped command buffer never is: it decides when
// generated resources exist (context.cpp) and which frame a slot's timestamps belong to.
#pragma once

#include "vk_device.h"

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

class Timeline {
  public:
    // `slot_count` recordings may be in flight; `timestamps` false: markers only.
    csk_result create(const Device& d, uint32_t slot_count, bool timestamps, const char* what);
    void destroy(const Device& d);

    // True once the GPU has finished the recording with this serial (never waits).
    bool has_completed(uint32_t serial) const;
    uint32_t next_serial() const { return next_serial_; }
    VkDeviceSize gpu_bytes() const { return marker_.bytes(); }

    // Timings of the newest completed recording, or of the one of `frame_index`.
    csk_result read_newest(const Device& d, csk_timings* out) const;
    csk_result read_frame(const Device& d, uint64_t frame_index, uint32_t slot, csk_timings* out) const;

  private:
    friend class Recording;
    csk_result read_slot(const Device& d, const TimelineSlot& slot, uint32_t index, csk_timings* out) const;

    Buffer marker_;                         // uint32: serial of the newest finished recording
    VkQueryPool queries_ = VK_NULL_HANDLE;  // 2 * CSK_MAX_PASSES per slot
    uint32_t slot_count_ = 0;
    uint32_t next_serial_ = 1;              // written by the one recording thread of this timeline
    TimelineSlot slots_[8];
    mutable std::mutex mutex_;              // slots_, between the recording thread and readers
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

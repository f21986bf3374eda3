#include "timeline.h"

#include <cstring>

namespace csk::vk {
namespace {

// Word 0: the serial of the newest finished recording; word 1 + s: of the newest finished
// recording in slot s (a dropped recording leaves its slot's word at an older serial).
uint32_t load_marker(const Buffer& marker, uint32_t word = 0) {
    // Written by the GPU; a stale read only sees an older serial, which is safe.
    return __atomic_load_n(static_cast<const uint32_t*>(marker.mapped()) + word, __ATOMIC_ACQUIRE);
}

} // namespace

csk_result Timeline::create(const Device& d, HostMemory& host, uint32_t slot_count, bool timestamps,
                            const char* what, uint32_t kept) {
    slot_count_ = slot_count;
    kept_count_ = kept > slot_count ? kept : slot_count;
    kept_ = static_cast<KeptTimings*>(host.allocate(sizeof(KeptTimings) * kept_count_, alignof(KeptTimings)));
    if (!kept_) {
        kept_count_ = 0;
        return d.logger->fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY,
                              "out of host memory for the timings of %u frames (%s)", kept, what);
    }
    for (uint32_t i = 0; i < kept_count_; ++i) new (&kept_[i]) KeptTimings();
    const VkDeviceSize marker_bytes = sizeof(uint32_t) * (1 + slot_count);
    csk_result r = create_mapped_buffer(d, marker_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, what, &marker_);
    if (r != CSK_SUCCESS) return r;
    std::memset(marker_.mapped(), 0, marker_bytes); // serial 0: nothing has finished
    if (timestamps && d.timestamp_valid_bits != 0) {
        VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        info.queryType = VK_QUERY_TYPE_TIMESTAMP;
        info.queryCount = 2 * CSK_MAX_PASSES * slot_count;
        VkResult vr = d.fn.vkCreateQueryPool(d.device, &info, d.allocator, &queries_);
        if (vr != VK_SUCCESS) return vulkan_failure(d, vr, "vkCreateQueryPool", what);
    }
    return CSK_SUCCESS;
}

void Timeline::destroy(const Device& d, HostMemory& host) {
    if (queries_) d.fn.vkDestroyQueryPool(d.device, queries_, d.allocator);
    queries_ = VK_NULL_HANDLE;
    destroy_buffer(d, marker_);
    host.free(kept_, sizeof(KeptTimings) * kept_count_); // trivially destructible entries
    kept_ = nullptr;
    kept_count_ = 0;
}

uint32_t Timeline::slot_serial(uint32_t slot) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return slots_[slot].serial;
}

bool Timeline::has_completed(uint32_t serial) const {
    if (serial == 0 || !marker_.mapped()) return false;
    const uint32_t finished = load_marker(marker_);
    return finished != 0 && int32_t(finished - serial) >= 0; // serials wrap after 2^32 recordings
}

csk_result Timeline::read_slot(const Device& d, const TimelineSlot& slot, uint32_t index, csk_timings* out) const {
    // This very recording finished in its slot (not a later one after it was dropped).
    if (!queries_ || slot.pass_count == 0 || !marker_.mapped() || load_marker(marker_, 1 + index) != slot.serial)
        return CSK_NOT_READY;
    uint64_t values[2 * CSK_MAX_PASSES][2] = {}; // (timestamp, availability) pairs
    VkResult r = d.fn.vkGetQueryPoolResults(d.device, queries_, index * 2 * CSK_MAX_PASSES, 2 * slot.pass_count,
                                            sizeof values, values, 2 * sizeof(uint64_t),
                                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
    if (r != VK_SUCCESS && r != VK_NOT_READY) return CSK_NOT_READY;
    for (uint32_t q = 0; q < 2 * slot.pass_count; ++q)
        if (values[q][1] == 0) return CSK_NOT_READY;

    const uint64_t mask = d.timestamp_valid_bits >= 64 ? ~0ull : ((1ull << d.timestamp_valid_bits) - 1);
    const double ms_per_tick = double(d.properties.limits.timestampPeriod) * 1e-6;
    out->frame_index = slot.frame_index;
    out->pass_count = slot.pass_count;
    for (uint32_t p = 0; p < CSK_MAX_PASSES; ++p) {
        out->passes[p] = csk_pass_timing{nullptr, 0.0};
        if (p < slot.pass_count) {
            out->passes[p].name = slot.pass_names[p];
            out->passes[p].gpu_ms = double((values[2 * p + 1][0] - values[2 * p][0]) & mask) * ms_per_tick;
        }
    }
    out->total_gpu_ms = double((values[2 * slot.pass_count - 1][0] - values[0][0]) & mask) * ms_per_tick;
    return CSK_SUCCESS;
}

void Timeline::settle(const Device& d, KeptTimings& entry, bool reusing) const {
    if (entry.state != KeptTimings::State::Pending) return;
    for (uint32_t s = 0; s < slot_count_; ++s) {
        if (slots_[s].serial != entry.serial) continue;
        if (read_slot(d, slots_[s], s, &entry.timings) == CSK_SUCCESS) entry.state = KeptTimings::State::Read;
        else if (reusing) entry.state = KeptTimings::State::Lost;
        return;
    }
    entry.state = KeptTimings::State::Lost; // its slot holds a newer recording
}

csk_result Timeline::read_newest(const Device& d, csk_timings* out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!queries_) return CSK_NOT_READY; // the queue family has no timestamps
    // Newest first: the recordings in the slots, then the kept ones before them.
    uint32_t newest = 0;
    for (uint32_t s = 0; s < slot_count_; ++s)
        if (slots_[s].serial && (newest == 0 || int32_t(slots_[s].serial - newest) > 0)) newest = slots_[s].serial;
    for (uint32_t i = 0, serial = newest; newest && i < kept_count_; ++i, serial -= serial == 1 ? 2 : 1) {
        KeptTimings& entry = *kept_entry(serial);
        if (entry.serial != serial) break;
        settle(d, entry, false);
        if (entry.state == KeptTimings::State::Read) {
            *out = entry.timings;
            return CSK_SUCCESS;
        }
    }
    return CSK_NOT_READY;
}

csk_result Timeline::read_frame(const Device& d, uint64_t frame_index, csk_timings* out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!queries_ || !any_published_ || frame_index > newest_frame_index_) return CSK_NOT_READY; // not recorded yet
    for (uint32_t i = 0; i < kept_count_; ++i) {
        KeptTimings& entry = kept_[i];
        if (entry.state == KeptTimings::State::Empty || entry.frame_index != frame_index) continue;
        settle(d, entry, false);
        if (entry.state == KeptTimings::State::Read) {
            *out = entry.timings;
            return CSK_SUCCESS;
        }
        return entry.state == KeptTimings::State::Pending ? CSK_NOT_READY : CSK_NOT_AVAILABLE;
    }
    return CSK_NOT_AVAILABLE;
}

Recording::Recording(const Device& d, Timeline* timeline, VkCommandBuffer cmd, uint32_t slot, uint64_t frame_index)
    : d_(d), timeline_(timeline), cmd_(cmd), slot_(slot) {
    pending_.frame_index = frame_index;
    if (!timeline_) return;
    pending_.serial = timeline_->next_serial_;
    timeline_->next_serial_ += timeline_->next_serial_ == UINT32_MAX ? 2 : 1; // 0 means "never"
    if (timeline_->queries_) {
        // The slot's previous recording: its timings are read now if it has finished (the host
        // waited for it before reusing the slot), or never.
        std::lock_guard<std::mutex> lock(timeline_->mutex_);
        if (const uint32_t previous = timeline_->slots_[slot_].serial) {
            KeptTimings& entry = *timeline_->kept_entry(previous);
            if (entry.serial == previous) timeline_->settle(d_, entry, true);
        }
    }
    if (timeline_->queries_)
        d_.fn.vkCmdResetQueryPool(cmd_, timeline_->queries_, slot_ * 2 * CSK_MAX_PASSES, 2 * CSK_MAX_PASSES);
}

void Recording::begin_pass(const char* name) {
    if (!timeline_ || !timeline_->queries_ || pending_.pass_count >= CSK_MAX_PASSES) return;
    pending_.pass_names[pending_.pass_count] = name;
    d_.fn.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timeline_->queries_,
                              slot_ * 2 * CSK_MAX_PASSES + 2 * pending_.pass_count);
}

void Recording::end_pass() {
    if (!timeline_ || !timeline_->queries_ || pending_.pass_count >= CSK_MAX_PASSES) return;
    d_.fn.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timeline_->queries_,
                              slot_ * 2 * CSK_MAX_PASSES + 2 * pending_.pass_count + 1);
    pending_.pass_count += 1;
}

void Recording::end() {
    if (!timeline_) return;
    // After every pass of ours (compute, query resets) and the previous marker write.
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    before.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    before.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    d_.fn.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                               VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
    d_.fn.vkCmdFillBuffer(cmd_, timeline_->marker_.buffer, 0, sizeof(uint32_t), pending_.serial);
    d_.fn.vkCmdFillBuffer(cmd_, timeline_->marker_.buffer, sizeof(uint32_t) * (1 + slot_), sizeof(uint32_t),
                          pending_.serial);
    VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    to_host.srcQueueFamilyIndex = to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.buffer = timeline_->marker_.buffer;
    to_host.size = VK_WHOLE_SIZE;
    d_.fn.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1,
                               &to_host, 0, nullptr);
    std::lock_guard<std::mutex> lock(timeline_->mutex_);
    timeline_->slots_[slot_] = pending_;
    KeptTimings& entry = *timeline_->kept_entry(pending_.serial);
    entry = KeptTimings{};
    entry.state = timeline_->queries_ && pending_.pass_count ? KeptTimings::State::Pending : KeptTimings::State::Lost;
    entry.serial = pending_.serial;
    entry.frame_index = pending_.frame_index;
    timeline_->newest_frame_index_ = pending_.frame_index;
    timeline_->any_published_ = true;
}

} // namespace csk::vk

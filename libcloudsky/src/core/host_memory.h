// The library's CPU allocations, through the host's csk_allocator when it gave one.
// Objects are few (context, views, pipeline tables): no containers, no hidden heap use.
// Thread-safe as long as the host's allocator is.
#pragma once

#include <cloudsky/cloudsky.h>

#include <atomic>
#include <cstddef>
#include <new>
#include <utility>

namespace csk {

class HostMemory {
  public:
    explicit HostMemory(const csk_allocator* allocator = nullptr);
    HostMemory(const HostMemory& other) : allocator_(other.allocator_), bytes_in_use_(other.bytes_in_use()) {}
    HostMemory& operator=(const HostMemory& other) {
        allocator_ = other.allocator_;
        bytes_in_use_ = other.bytes_in_use();
        return *this;
    }

    void* allocate(size_t size, size_t alignment);
    void free(void* pointer, size_t size);
    size_t bytes_in_use() const { return bytes_in_use_.load(); }

    // Constructs a T in memory from allocate(); nullptr when out of memory.
    template <typename T, typename... Args> T* create(Args&&... args) {
        void* memory = allocate(sizeof(T), alignof(T));
        return memory ? new (memory) T(std::forward<Args>(args)...) : nullptr;
    }
    template <typename T> void destroy(T* object) {
        if (!object) return;
        object->~T();
        free(object, sizeof(T));
    }

  private:
    csk_allocator allocator_{};
    std::atomic<size_t> bytes_in_use_{0}; // views come and go while other threads record
};

} // namespace csk

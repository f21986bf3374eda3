#include "host_memory.h"

#include <cstdlib>

namespace csk {

HostMemory::HostMemory(const csk_allocator* allocator) {
    if (allocator) allocator_ = *allocator;
}

void* HostMemory::allocate(size_t size, size_t alignment) {
    void* pointer = nullptr;
    if (allocator_.allocate) {
        pointer = allocator_.allocate(allocator_.user_data, size, alignment);
    } else {
        // aligned_alloc needs a size that is a multiple of the alignment.
        size_t rounded = (size + alignment - 1) / alignment * alignment;
        pointer = std::aligned_alloc(alignment, rounded);
    }
    if (pointer) bytes_in_use_ += size;
    return pointer;
}

void HostMemory::free(void* pointer, size_t size) {
    if (!pointer) return;
    bytes_in_use_ -= size;
    if (allocator_.free) {
        allocator_.free(allocator_.user_data, pointer);
    } else {
        std::free(pointer);
    }
}

} // namespace csk

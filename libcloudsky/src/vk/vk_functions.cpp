#include "vk_functions.h"

namespace csk::vk {

const char* Functions::load(PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                            PFN_vkGetDeviceProcAddr get_device_proc_addr, VkInstance instance,
                            VkDevice device) {
#define CSK_VK_LOAD_INSTANCE(name)                                                                 \
    name = reinterpret_cast<PFN_##name>(get_instance_proc_addr(instance, #name));                 \
    if (!name) return #name;
    CSK_VK_INSTANCE_FUNCTIONS(CSK_VK_LOAD_INSTANCE)
#undef CSK_VK_LOAD_INSTANCE
    if (get_device_proc_addr) vkGetDeviceProcAddr = get_device_proc_addr;
#define CSK_VK_LOAD_DEVICE(name)                                                                   \
    name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));                      \
    if (!name) return #name;
    CSK_VK_DEVICE_FUNCTIONS(CSK_VK_LOAD_DEVICE)
#undef CSK_VK_LOAD_DEVICE
    return nullptr;
}

const char* result_name(VkResult result) {
    switch (result) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_FRAGMENTED_POOL: return "VK_ERROR_FRAGMENTED_POOL";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default: return "VkResult (other)";
    }
}

} // namespace csk::vk

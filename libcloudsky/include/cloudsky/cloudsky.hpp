// cloudsky C++ conveniences over the C API: owning handles and settings with the
// defaults filled in. Header-only; the C API stays the only ABI.
#pragma once

#include "cloudsky.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace cloudsky {

// Thrown by the helpers below when a call returns an error.
class Error : public std::runtime_error {
  public:
    Error(csk_result result, const std::string& what)
        : std::runtime_error(what + ": " + csk_result_to_string(result)), result_(result) {}
    csk_result result() const noexcept { return result_; }

  private:
    csk_result result_;
};

inline void check(csk_result result, const char* what) {
    if (result < 0) throw Error(result, what);
}

// The complete parameter set of a preset.
inline csk_settings default_settings(csk_preset preset = CSK_PRESET_DEFAULT) {
    csk_settings settings{};
    check(csk_settings_default(preset, &settings), "csk_settings_default");
    return settings;
}

// Move-only owner of a C handle with a destroy function.
template <typename T, void (*Destroy)(T*)> class Handle {
  public:
    Handle() = default;
    explicit Handle(T* raw) : raw_(raw) {}
    Handle(Handle&& other) noexcept : raw_(std::exchange(other.raw_, nullptr)) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) reset(std::exchange(other.raw_, nullptr));
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { reset(); }

    T* get() const noexcept { return raw_; }
    explicit operator bool() const noexcept { return raw_ != nullptr; }
    void reset(T* raw = nullptr) {
        if (raw_) Destroy(raw_);
        raw_ = raw;
    }

  private:
    T* raw_ = nullptr;
};

using Context = Handle<csk_context, csk_context_destroy>;
using View = Handle<csk_view, csk_view_destroy>;

inline View create_view(csk_context* context, uint32_t width, uint32_t height) {
    csk_view_create_info info{};
    info.type = CSK_STRUCTURE_TYPE_VIEW_CREATE_INFO;
    info.width = width;
    info.height = height;
    csk_view* raw = nullptr;
    check(csk_view_create(context, &info, &raw), "csk_view_create");
    return View(raw);
}

} // namespace cloudsky

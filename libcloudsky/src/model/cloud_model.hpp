// The C++ (double precision) side of the model code shared with the shaders: the same
// noise, geometry and lighting formulas, in namespace csk::model. Used by the CPU
// reference renderer and the tests.
#pragma once

#include "csk_shader_interface.h"

#include <glm/glm.hpp>

namespace csk::model {
using namespace glm;
using real = double;
using vec2 = glm::dvec2;
using vec3 = glm::dvec3;
using vec4 = glm::dvec4;
using uint = glm::uint;
using uvec2 = glm::uvec2;

// Internal linkage: GLSL has no `inline`, so each translation unit gets its own copy.
namespace {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#define CSK_INOUT(T) T&
#include "csk_noise.glsl"
#include "csk_geometry.glsl"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_sky.glsl"
#undef CSK_INOUT
#pragma GCC diagnostic pop
} // namespace
} // namespace csk::model

# Compiles the GLSL passes to SPIR-V at build time and wraps each blob in a C header
# (a uint32_t array), which the library embeds: no shader files ship beside the binary.
find_program(CSK_GLSLANG glslangValidator REQUIRED)

set(CSK_SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${CSK_SHADER_OUT}/cloudsky_spirv)
set(csk_spirv_headers "")

# csk_add_shader(<variable name> <source> [defines...])
function(csk_add_shader name source)
  set(header ${CSK_SHADER_OUT}/cloudsky_spirv/${name}.h)
  set(defines "")
  foreach(d IN LISTS ARGN)
    list(APPEND defines -D${d})
  endforeach()
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CSK_GLSLANG} -V --target-env vulkan1.1 -I${CMAKE_CURRENT_SOURCE_DIR}/include
            -I${PROJECT_SOURCE_DIR}/libcloudsky/include
            ${defines} --vn ${name} --depfile ${header}.d -o ${header}
            ${CMAKE_CURRENT_SOURCE_DIR}/${source}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source}
    DEPFILE ${header}.d
    COMMENT "SPIR-V ${name}"
    VERBATIM)
  set(csk_spirv_headers ${csk_spirv_headers} ${header} PARENT_SCOPE)
endfunction()

csk_add_shader(csk_spv_noise_base noise_base.comp)
csk_add_shader(csk_spv_noise_detail noise_detail.comp)
csk_add_shader(csk_spv_weather weather.comp)
csk_add_shader(csk_spv_weather_blend weather_blend.comp)
csk_add_shader(csk_spv_atmosphere_transmittance atmosphere_transmittance.comp)
csk_add_shader(csk_spv_atmosphere_multiscattering atmosphere_multiscattering.comp)
csk_add_shader(csk_spv_atmosphere_sky_view atmosphere_sky_view.comp)
csk_add_shader(csk_spv_atmosphere_aerial atmosphere_aerial.comp)
csk_add_shader(csk_spv_cloud_shadow_ubo cloud_shadow.comp)
csk_add_shader(csk_spv_cloud_shadow_ssbo cloud_shadow.comp CSK_FRAME_PARAMS_IN_STORAGE_BUFFER)
csk_add_shader(csk_spv_light_shafts_ubo light_shafts.comp)
csk_add_shader(csk_spv_light_shafts_ssbo light_shafts.comp CSK_FRAME_PARAMS_IN_STORAGE_BUFFER)
# The cloud and temporal passes, one variant per (colour format, cloud image format, frame
# parameter block: uniform buffer for GPUs, storage buffer for CPU implementations).
foreach(color rgba16f rgba32f rgba8)
  foreach(cloud rgba16f rgba32f rgba8)
    csk_add_shader(csk_spv_clouds_${color}_${cloud}_ubo clouds.comp
                   CSK_COLOR_FORMAT=${color} CSK_CLOUD_FORMAT=${cloud})
    csk_add_shader(csk_spv_clouds_${color}_${cloud}_ssbo clouds.comp
                   CSK_COLOR_FORMAT=${color} CSK_CLOUD_FORMAT=${cloud} CSK_FRAME_PARAMS_IN_STORAGE_BUFFER)
    csk_add_shader(csk_spv_temporal_${color}_${cloud}_ubo temporal.comp
                   CSK_COLOR_FORMAT=${color} CSK_CLOUD_FORMAT=${cloud})
    csk_add_shader(csk_spv_temporal_${color}_${cloud}_ssbo temporal.comp
                   CSK_COLOR_FORMAT=${color} CSK_CLOUD_FORMAT=${cloud} CSK_FRAME_PARAMS_IN_STORAGE_BUFFER)
  endforeach()
endforeach()

add_custom_target(cloudsky_spirv DEPENDS ${csk_spirv_headers})

# Headers shared by GLSL and C++ (binding indices, uniform layouts, the model) and the
# generated SPIR-V arrays.
add_library(cloudsky_shader_headers INTERFACE)
target_include_directories(cloudsky_shader_headers INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CSK_SHADER_OUT}>)
add_dependencies(cloudsky_shader_headers cloudsky_spirv)

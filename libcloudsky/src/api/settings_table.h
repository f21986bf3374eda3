// The one list of settings fields: drives validation, the effective-value fill-in,
// reflection (csk_param_*) and therefore every command line and binding.
//
// CSK_FLOAT_PARAM(field, unit, min, max, zero_is_default, description)
// CSK_UINT_PARAM (field, unit, min, max, zero_is_default, description)
// CSK_ENUM_PARAM (field, enum type, highest valid value, description)
//
// zero_is_default = 1: [0 = preset] fields; 0: [look] fields (zero is a meaningful value;
// all of them zero at once takes the preset's look: cloudsky.h).
// Order matters only for listings; it follows the struct.

CSK_ENUM_PARAM(preset, csk_preset, CSK_PRESET_PAPER,
               "preset filling the [0 = preset] fields: 1 reference, 2 ultra, 3 high, 4 medium, 5 low, 6 paper")
CSK_FLOAT_PARAM(coverage, "", 0.0, 4.0, 0, "multiplier on the weather map's coverage; 0 means no cloud")
CSK_FLOAT_PARAM(absorption, "1/m", 1e-9, 1e4, 1, "extinction per metre at density 1")
CSK_FLOAT_PARAM(erosion, "", 0.0, 1.0, 0, "strength of the detail noise's edge erosion")
CSK_FLOAT_PARAM(ambient, "", 0.0, 1e4, 0, "ambient radiance L_ambient (relative units)")
CSK_FLOAT_PARAM(sun_intensity, "", 0.0, 1e5, 0, "sun radiance L_sun (relative units)")
CSK_FLOAT_PARAM(phase_g, "", -0.999, 0.999, 0, "Henyey-Greenstein anisotropy")
CSK_FLOAT_PARAM(layer_bottom_m, "m", 0.0, 1e5, 0, "cloud layer bottom altitude")
CSK_FLOAT_PARAM(wind_speed_mps, "m/s", 0.0, 1000.0, 0, "speed at which the noise scrolls")
CSK_FLOAT_PARAM(wind_direction_deg, "deg", 0.0, 360.0, 0, "direction the wind blows toward, from -Z toward +X")
CSK_UINT_PARAM(seed, "", 0.0, 4294967295.0, 0, "noise and default weather seed")
CSK_FLOAT_PARAM(layer_top_m, "m", 1.0, 1e5, 1, "cloud layer top altitude, at least 1 m above the bottom")
CSK_FLOAT_PARAM(planet_radius_m, "m", 1e4, 1e12, 1, "planet radius; the largest values are effectively a flat slab")
CSK_FLOAT_PARAM(world_period_m, "m", 1e3, 1e7, 1, "extent of the periodic weather map")
CSK_UINT_PARAM(base_noise_tiles, "", 1.0, 65536.0, 1, "base noise repeats per world period")
CSK_UINT_PARAM(detail_noise_tiles, "", 1.0, 1048576.0, 1, "detail noise repeats per world period")
CSK_FLOAT_PARAM(light_distance_m, "m", 1.0, 1e5, 1, "length of the light march toward the sun")
CSK_FLOAT_PARAM(max_distance_m, "m", 100.0, 1e7, 1, "clouds farther from the camera are not marched")
CSK_ENUM_PARAM(integrator, csk_integrator, CSK_INTEGRATOR_ANALYTIC,
               "scattering per step: 1 paper (rectangle rule), 2 analytic (energy-conserving)")
CSK_FLOAT_PARAM(short_step_m, "m", 0.1, 1e4, 1, "step length inside clouds")
CSK_FLOAT_PARAM(long_step_m, "m", 0.1, 1e5, 1, "step length through empty space")
CSK_ENUM_PARAM(long_short_steps, csk_toggle, CSK_TOGGLE_ON, "adaptive long/short steps: 1 off, 2 on")
CSK_UINT_PARAM(empty_samples_to_long, "", 1.0, 1e6, 1, "consecutive empty short samples before long steps again")
CSK_FLOAT_PARAM(step_angle_scale, "", 1.0, 64.0, 1, "vertical rays step this many times longer than horizontal ones (less in a layer under 2.5 km thick, not at all under 2 km)")
CSK_ENUM_PARAM(cheap_sample_first, csk_toggle, CSK_TOGGLE_ON, "detail noise only where the base density is non-zero: 1 off, 2 on")
CSK_FLOAT_PARAM(min_transmittance, "", 1e-9, 0.5, 1, "a ray stops below this transmittance")
CSK_UINT_PARAM(max_steps, "", 1.0, 1e6, 1, "steps per ray at most")
CSK_UINT_PARAM(light_steps, "", 1.0, 1024.0, 1, "samples of the light march")
CSK_ENUM_PARAM(light_detail, csk_toggle, CSK_TOGGLE_ON, "light march uses the detailed density: 1 off, 2 on")
CSK_ENUM_PARAM(jitter, csk_toggle, CSK_TOGGLE_ON, "per-pixel random start offset of the march: 1 off, 2 on")
CSK_ENUM_PARAM(exact_filtering, csk_toggle, CSK_TOGGLE_ON,
               "trilinear filtering in the shader at float precision instead of the sampler's: 1 off, 2 on")
CSK_ENUM_PARAM(debug_output, csk_debug_output, CSK_DEBUG_OUTPUT_CLOUD_DISTANCE,
               "what frame->cloud receives: 1 the cloud image, 2 per-pixel fetch counts, 3 the march's cost per "
               "invocation in dispatch order, 4 the cloud's distance and opacity (diagnostics)")
CSK_ENUM_PARAM(temporal_pattern, csk_temporal_pattern, CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION,
               "pixels marched per frame: 1 all (no history), 2 one in 2x2, 3 one in 4x4 (history carries the rest), "
               "4 half resolution, 5 quarter resolution (block centres, upsampled, averaged over frames)")
CSK_FLOAT_PARAM(temporal_new_weight, "", 0.01, 1.0, 1, "least weight of a new sample against the history")
CSK_UINT_PARAM(scattering_octaves, "", 1.0, 8.0, 1,
               "octaves of the multiple-scattering approximation; 1 = single scattering (the paper)")
CSK_FLOAT_PARAM(octave_attenuation, "", 0.001, 1.0, 1, "energy of each scattering octave relative to the one before")
CSK_FLOAT_PARAM(octave_extinction, "", 0.001, 1.0, 1, "optical depth toward the sun each octave sees, relative to the one before")
CSK_FLOAT_PARAM(octave_eccentricity, "", 0.001, 1.0, 1, "phase anisotropy of each octave relative to the one before")
CSK_ENUM_PARAM(ambient_model, csk_ambient_model, CSK_AMBIENT_MODEL_SKY,
               "ambient light in the clouds: 1 paper (L_ambient (1 - e^-density)), 2 sky (the sky's irradiance by height, "
               "ground bounce at the base)")
CSK_FLOAT_PARAM(ground_albedo, "", 0.001, 1.0, 1, "ground reflectance lighting the clouds' base (ambient model sky)")
CSK_ENUM_PARAM(aerial_perspective, csk_toggle, CSK_TOGGLE_ON,
               "distant clouds, ground and scene fade into the atmosphere's haze: 1 off, 2 on")
CSK_FLOAT_PARAM(far_step_distance_m, "m", 100.0, 1e7, 1,
                "beyond this distance the march's long steps grow in proportion to the distance (the far field)")
CSK_UINT_PARAM(march_segments, "", 1.0, 4.0, 1,
               "invocations sharing each ray of the sparse (4x4) march, its path cut into parts of equal long-step count")
CSK_FLOAT_PARAM(layer2_bottom_m, "m", 0.0, 1e5, 0, "cloud layer 2's bottom altitude (with layer2_coverage > 0)")
CSK_FLOAT_PARAM(layer2_top_m, "m", 0.0, 1e5, 0, "cloud layer 2's top altitude, at least 1 m above its bottom")
CSK_FLOAT_PARAM(layer2_coverage, "", 0.0, 4.0, 0, "multiplier on the weather map's coverage in layer 2; 0: no layer 2")
CSK_FLOAT_PARAM(layer2_type, "", 0.0, 1.0, 0, "cloud type of layer 2: 0 stratus, 0.5 stratocumulus, 1 cumulus")
CSK_FLOAT_PARAM(layer3_bottom_m, "m", 0.0, 1e5, 0, "cloud layer 3's bottom altitude (with layer3_coverage > 0)")
CSK_FLOAT_PARAM(layer3_top_m, "m", 0.0, 1e5, 0, "cloud layer 3's top altitude, at least 1 m above its bottom")
CSK_FLOAT_PARAM(layer3_coverage, "", 0.0, 4.0, 0, "multiplier on the weather map's coverage in layer 3; 0: no layer 3")
CSK_FLOAT_PARAM(layer3_type, "", 0.0, 1.0, 0, "cloud type of layer 3: 0 stratus, 0.5 stratocumulus, 1 cumulus")
CSK_FLOAT_PARAM(layer4_bottom_m, "m", 0.0, 1e5, 0, "cloud layer 4's bottom altitude (with layer4_coverage > 0)")
CSK_FLOAT_PARAM(layer4_top_m, "m", 0.0, 1e5, 0, "cloud layer 4's top altitude, at least 1 m above its bottom")
CSK_FLOAT_PARAM(layer4_coverage, "", 0.0, 4.0, 0, "multiplier on the weather map's coverage in layer 4; 0: no layer 4")
CSK_FLOAT_PARAM(layer4_type, "", 0.0, 1.0, 0, "cloud type of layer 4: 0 stratus, 0.5 stratocumulus, 1 cumulus")
CSK_FLOAT_PARAM(cirrus_coverage, "", 0.0, 1.0, 0, "fraction of the sky the thin high (cirrus) layer covers; 0: none")
CSK_FLOAT_PARAM(cirrus_altitude_m, "m", 0.0, 30000.0, 0, "altitude of the thin high layer; 0 = 9000 m")

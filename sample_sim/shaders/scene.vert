#version 450
// The sample host's scene: meshes drawn camera-relative (the matrix carries the mesh
// origin minus the camera position, in double precision on the CPU).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 color; // linear, multiplies the base colour (glTF COLOR_0; white)

layout(push_constant) uniform Draw {
    mat4 clip_from_object;
    vec4 base_color; // linear
    vec4 sun;        // xyz toward the sun, w sun radiance
    vec4 light;      // x ambient radiance
} draw;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec4 v_color;

void main() {
    gl_Position = draw.clip_from_object * vec4(position, 1.0);
    v_normal = normal;
    v_uv = uv;
    v_color = color;
}

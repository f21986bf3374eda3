// The sample host's scene: triangle meshes with a base colour (factor and optional texture),
// flattened from a glTF 2.0 file (.gltf or .glb) or generated (the embedded default scene).
// Everything the renderer draws, in world space (metres, Y up), with each mesh's vertices
// relative to a double-precision origin so that huge coordinates keep their digits.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace scene {

struct Texture {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba; // width * height * 4, sRGB-encoded as glTF stores base colour
};

struct Material {
    std::array<float, 4> base_color{1.0f, 1.0f, 1.0f, 1.0f}; // linear
    int texture = -1;                                         // index into Scene::textures, or -1
};

struct Mesh {
    std::array<double, 3> origin{0.0, 0.0, 0.0}; // world position the vertices are relative to
    std::vector<float> positions;                // xyz per vertex, relative to origin
    std::vector<float> normals;                  // xyz per vertex, unit length, world space
    std::vector<float> uvs;                      // uv per vertex (zeros without a texture)
    std::vector<float> colors;                   // linear rgba per vertex multiplying the base
                                                 // colour (glTF COLOR_0), or empty: white
    std::vector<uint32_t> indices;               // triangles
    uint32_t material = 0;                       // index into Scene::materials
    // Part of the pilot's aircraft (the default scene's): drawn where DrawCamera puts the
    // vehicle when it has one (the windowed sample's chase view), else where it stands. Its
    // vertices and normals are then in the aircraft's frame (nose -Z, up +Y, right +X).
    bool vehicle = false;
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Material> materials; // at least one
    std::vector<Texture> textures;
};

// Limits a loaded file must respect (an absurd file is refused, not allocated).
constexpr size_t kMaxVertices = 16u << 20;  // per file
constexpr size_t kMaxIndices = 48u << 20;   // per file
constexpr uint32_t kMaxTextureSize = 8192;  // texels per side
constexpr int kMaxNodeDepth = 64;

// Loads a .gltf (with its external or embedded buffers and images) or a .glb. Meshes
// (triangles; node transforms applied), base colour factor and texture (its TEXCOORD set and
// KHR_texture_transform baked into the uvs), vertex colours (COLOR_0), normals (computed
// flat where the file has none); KHR_mesh_quantization and sparse accessors; geometry
// compressed by EXT_meshopt_compression or KHR_draco_mesh_compression; WebP images
// (EXT_texture_webp). A file of 32 MiB or more prints progress lines on stderr and a closing
// note with the time and the process's peak memory. false with `error` naming the file and
// the problem.
bool load_gltf(const std::string& path, Scene* out, std::string* error);

// The same from bytes in memory (`binary`: a .glb; otherwise .gltf JSON, whose external
// files are looked up relative to `base_dir`). `name` is used in messages.
bool load_gltf_from_memory(const uint8_t* data, size_t size, bool binary, const std::string& base_dir,
                           const std::string& name, Scene* out, std::string* error);

// Places a loaded scene: scales it by `scale` about the world origin, then (`on_ground`) moves
// it so that its lowest vertex is at y = 0 (a model centred on its origin is otherwise half
// under the ground), then moves it by `offset`. The aircraft's own meshes (Mesh::vehicle)
// are left where they are.
void place_scene(Scene* scene, double scale, bool on_ground, const std::array<double, 3>& offset);

// The embedded default scene: terrain around the origin with a mountain whose summit
// (3000 m) reaches into the default cloud layer (1500-4000 m), a runway, and a small
// low-poly aircraft parked at its end.
Scene default_scene();

} // namespace scene

// The glTF loader's decoders of compressed content (internal to sample_sim/scene): geometry
// compressed by EXT_meshopt_compression (Debian libmeshoptimizer-dev) or
// KHR_draco_mesh_compression (libdraco-dev), and EXT_texture_webp images (libwebp-dev).
//
// The geometry is decoded into the tinygltf model, before the loader reads it, as plain
// glTF: a meshopt buffer view gets its decoded bytes in a buffer of its own; a Draco
// primitive gets new accessors (its attributes in their declared component types, its
// triangles as UNSIGNED_INT indices) over a new buffer. Everything after that (quantized
// attributes, sparse substitution, strips, the limits) is the loader's ordinary path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace tinygltf {
class Model;
struct Image;
} // namespace tinygltf

namespace scene::gltf {

// What prepare_compressed changed in the document for tinygltf to read it: tinygltf 2.7
// refuses a buffer without a uri outside a .glb (and reads a .glb's BIN chunk into every
// buffer without one), which is what EXT_meshopt_compression's fallback buffers are, and
// refuses indices without a buffer view, which is what a Draco primitive's indices are; and
// it reads no WebP data URI.
struct Rewrites {
    bool changed = false; // the document must be written again for tinygltf
};

// Edits `doc` (a parsed glTF document) so that tinygltf reads it: meshopt fallback buffers
// without a uri become one byte long (their content is never read: the views over them are
// decoded), Draco primitives lose their indices, WebP and KTX2 data URIs are passed on as
// octet-stream data (tinygltf takes them for file names). Nothing is decoded here.
void prepare_compressed(nlohmann::json* doc, Rewrites* rewrites);

// Decodes every EXT_meshopt_compression buffer view and every KHR_draco_mesh_compression
// triangle primitive of `model` in place. false with `error` ("<name>: ...") naming the
// buffer view or primitive and what is wrong with it (a malformed stream, a size the
// stream cannot give, an attribute the stream lacks).
bool decode_compressed(tinygltf::Model* model, const std::string& name, std::string* error);

// Whether `bytes` are a WebP file (RIFF....WEBP).
bool is_webp(const uint8_t* bytes, size_t size);

// Decodes a WebP image into `image` (RGBA, 8 bits). false with `error` when it is not a
// WebP image libwebp reads, or larger than `max_side` texels a side.
bool decode_webp(const uint8_t* bytes, size_t size, uint32_t max_side, tinygltf::Image* image, std::string* error);

} // namespace scene::gltf

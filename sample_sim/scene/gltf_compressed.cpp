// Compressed glTF content: EXT_meshopt_compression (meshoptimizer's decoders),
// KHR_draco_mesh_compression (Draco's mesh decoder) and EXT_texture_webp (libwebp). See
// gltf_compressed.h. Every size a document claims is bounded before anything is allocated,
// and every argument the decoders assert on is checked first: a malformed file is refused
// with a message, never decoded into a crash.
#include "gltf_compressed.h"

#include "scene.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>
#include <webp/decode.h>

#include <cstring>
#include <limits>
#include <memory>
#include <vector>

namespace scene::gltf {
namespace {

constexpr const char* kMeshopt = "EXT_meshopt_compression";
constexpr const char* kDraco = "KHR_draco_mesh_compression";

// The most a meshopt stream may expand: meshoptimizer's densest codes give 64 bytes of
// vertex data per byte of stream (a 2-bit header per 16 equal bytes), 12 bytes of indices
// per byte of a triangle stream, 4 per byte of an index sequence. A view claiming more than
// this from its stream is refused before its output is allocated.
constexpr size_t kMeshoptMaxExpansion = 64;
// Decoded bytes a file may hold in all (compressed views and Draco primitives together).
constexpr size_t kMaxDecodedBytes = size_t(2) << 30;

bool fail(std::string* error, const std::string& name, const std::string& message) {
    *error = name + ": " + message;
    return false;
}

// A non-negative integer member of a tinygltf object value, `fallback` when absent; false
// when present and not a non-negative integer.
bool member(const tinygltf::Value& object, const char* key, int64_t fallback, int64_t* out) {
    if (!object.Has(key)) {
        *out = fallback;
        return fallback >= 0;
    }
    const tinygltf::Value& v = object.Get(key);
    if (!v.IsNumber()) return false;
    const double d = v.GetNumberAsDouble();
    if (!(d >= 0.0) || d > 9.0e15 || d != double(int64_t(d))) return false;
    *out = int64_t(d);
    return true;
}

// Appends `bytes` to the model as a buffer of its own; its index.
int add_buffer(tinygltf::Model* model, std::vector<unsigned char>&& bytes) {
    tinygltf::Buffer buffer;
    buffer.data = std::move(bytes);
    model->buffers.push_back(std::move(buffer));
    return int(model->buffers.size()) - 1;
}

class Decoder {
  public:
    Decoder(tinygltf::Model* model, const std::string& name, std::string* error)
        : m_(*model), name_(name), error_(error) {}

    bool run() {
        for (size_t i = 0; i < m_.bufferViews.size(); ++i)
            if (m_.bufferViews[i].extensions.count(kMeshopt) && !meshopt_view(i)) return false;
        for (size_t mi = 0; mi < m_.meshes.size(); ++mi)
            for (size_t pi = 0; pi < m_.meshes[mi].primitives.size(); ++pi)
                if (m_.meshes[mi].primitives[pi].extensions.count(kDraco) && !draco_primitive(mi, pi)) return false;
        return true;
    }

  private:
    bool fail(const std::string& message) { return gltf::fail(error_, name_, message); }

    bool reserve(size_t bytes, const std::string& what) {
        if (bytes > kMaxDecodedBytes - decoded_bytes_)
            return fail(what + " would decode to more than " + std::to_string(kMaxDecodedBytes >> 20) +
                        " MiB in all (the loader's limit)");
        decoded_bytes_ += bytes;
        return true;
    }

    // EXT_meshopt_compression: {buffer, byteOffset, byteLength, byteStride, count, mode,
    // filter}: the stream in `buffer` decodes to count * byteStride bytes, the view's content.
    bool meshopt_view(size_t index) {
        tinygltf::BufferView& view = m_.bufferViews[index];
        const std::string what = "bufferView " + std::to_string(index) + "'s " + kMeshopt;
        const tinygltf::Value& e = view.extensions.at(kMeshopt);
        if (!e.IsObject()) return fail(what + " is not an object");
        int64_t buffer = -1, offset = 0, length = 0, stride = 0, count = 0;
        if (!member(e, "buffer", -1, &buffer) || size_t(buffer) >= m_.buffers.size())
            return fail(what + " names no existing buffer");
        if (!member(e, "byteOffset", 0, &offset) || !member(e, "byteLength", -1, &length) || length == 0)
            return fail(what + " has no valid byteOffset and byteLength");
        if (!member(e, "byteStride", -1, &stride) || !member(e, "count", -1, &count) || count == 0)
            return fail(what + " has no valid byteStride and count");
        const std::string mode = e.Has("mode") && e.Get("mode").IsString() ? e.Get("mode").Get<std::string>() : "";
        const std::string filter =
            e.Has("filter") && e.Get("filter").IsString() ? e.Get("filter").Get<std::string>() : "NONE";
        const std::vector<unsigned char>& source = m_.buffers[size_t(buffer)].data;
        if (uint64_t(offset) > source.size() || uint64_t(length) > source.size() - uint64_t(offset))
            return fail(what + " reaches past buffer " + std::to_string(buffer) + " (" + std::to_string(offset) + " + " +
                        std::to_string(length) + " bytes of " + std::to_string(source.size()) + ")");
        // What the extension allows, checked here because meshoptimizer asserts it.
        size_t expansion = kMeshoptMaxExpansion;
        if (mode == "ATTRIBUTES") {
            if (stride == 0 || stride % 4 != 0 || stride > 256)
                return fail(what + ": ATTRIBUTES need a byteStride that is a multiple of 4, at most 256 (it is " +
                            std::to_string(stride) + ")");
            if (filter == "OCTAHEDRAL" && stride != 4 && stride != 8)
                return fail(what + ": the OCTAHEDRAL filter needs a byteStride of 4 or 8");
            if (filter == "QUATERNION" && stride != 8) return fail(what + ": the QUATERNION filter needs a byteStride of 8");
            if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
                return fail(what + " has the unknown filter '" + filter.substr(0, 40) + "'");
        } else if (mode == "TRIANGLES" || mode == "INDICES") {
            if (stride != 2 && stride != 4)
                return fail(what + ": " + mode + " need a byteStride of 2 or 4 (it is " + std::to_string(stride) + ")");
            if (mode == "TRIANGLES" && count % 3 != 0)
                return fail(what + ": TRIANGLES need a count that is a multiple of 3 (it is " + std::to_string(count) +
                            ")");
            if (filter != "NONE") return fail(what + ": " + mode + " take no filter (it names " + filter.substr(0, 40) + ")");
            expansion = mode == "TRIANGLES" ? 12 : 4;
        } else {
            return fail(what + " has the unknown mode '" + mode.substr(0, 40) + "' (ATTRIBUTES, TRIANGLES or INDICES)");
        }
        const size_t max_count = mode == "ATTRIBUTES" ? kMaxVertices : kMaxIndices;
        if (uint64_t(count) > max_count)
            return fail(what + " has " + std::to_string(count) + " elements, more than the loader's " +
                        std::to_string(max_count));
        const size_t bytes = size_t(count) * size_t(stride);
        if (bytes / expansion > size_t(length) + 64)
            return fail(what + " claims " + std::to_string(bytes) + " bytes from a stream of " + std::to_string(length) +
                        ", more than meshoptimizer's encoding can give (a malformed count or byteLength)");
        if (!reserve(bytes, what)) return false;
        std::vector<unsigned char> out(bytes);
        const unsigned char* in = source.data() + offset;
        int rc;
        const char* decoder;
        if (mode == "ATTRIBUTES") {
            decoder = "meshopt_decodeVertexBuffer";
            rc = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), in, size_t(length));
        } else if (mode == "TRIANGLES") {
            decoder = "meshopt_decodeIndexBuffer";
            rc = meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), in, size_t(length));
        } else {
            decoder = "meshopt_decodeIndexSequence";
            rc = meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), in, size_t(length));
        }
        if (rc != 0)
            return fail(what + " stream is malformed: " + decoder + " returned " + std::to_string(rc) +
                        (rc == -1 ? " (an encoding version meshoptimizer " + std::to_string(MESHOPTIMIZER_VERSION / 100) +
                                        "." + std::to_string(MESHOPTIMIZER_VERSION % 100) + " does not read)"
                                  : " (truncated or corrupt, or its count or byteStride is wrong)"));
        if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride));
        else if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride));
        else if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride));
        // The view now holds the decoded bytes, laid out count x byteStride from its start.
        view.buffer = add_buffer(&m_, std::move(out));
        view.byteOffset = 0;
        view.byteLength = bytes;
        if (mode == "ATTRIBUTES") view.byteStride = size_t(stride);
        view.extensions.erase(kMeshopt);
        return true;
    }

    template <typename T>
    static bool convert(const draco::PointAttribute& a, size_t points, size_t components, std::vector<unsigned char>* out) {
        out->resize(points * components * sizeof(T));
        T value[4];
        for (size_t i = 0; i < points; ++i) {
            const draco::AttributeValueIndex v = a.mapped_index(draco::PointIndex(uint32_t(i)));
            if (v.value() >= a.size() || !a.ConvertValue<T>(v, int8_t(components), value)) return false;
            std::memcpy(out->data() + i * components * sizeof(T), value, components * sizeof(T));
        }
        return true;
    }

    // KHR_draco_mesh_compression: {bufferView, attributes: {NAME: unique id}}: the view is a
    // Draco mesh whose attributes replace the primitive's named ones and whose faces are its
    // triangles.
    bool draco_primitive(size_t mesh_index, size_t primitive_index) {
        tinygltf::Primitive& p = m_.meshes[mesh_index].primitives[primitive_index];
        const std::string what = "mesh " + std::to_string(mesh_index) + " primitive " +
                                 std::to_string(primitive_index) + "'s " + kDraco;
        const int mode = p.mode == -1 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP)
            return true; // points and lines are skipped by the loader; other modes refused there
        const tinygltf::Value& e = p.extensions.at(kDraco);
        if (!e.IsObject()) return fail(what + " is not an object");
        int64_t view_index = -1;
        if (!member(e, "bufferView", -1, &view_index) || size_t(view_index) >= m_.bufferViews.size())
            return fail(what + " names no existing bufferView");
        const tinygltf::BufferView& view = m_.bufferViews[size_t(view_index)];
        if (view.buffer < 0 || size_t(view.buffer) >= m_.buffers.size())
            return fail(what + "'s bufferView names no existing buffer");
        const std::vector<unsigned char>& buffer = m_.buffers[size_t(view.buffer)].data;
        if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset || view.byteLength == 0)
            return fail(what + "'s bufferView reaches past its buffer");
        if (!e.Has("attributes") || !e.Get("attributes").IsObject()) return fail(what + " has no attributes object");
        const tinygltf::Value& attributes = e.Get("attributes");

        draco::DecoderBuffer in;
        in.Init(reinterpret_cast<const char*>(buffer.data() + view.byteOffset), view.byteLength);
        draco::Decoder decoder;
        auto decoded = decoder.DecodeMeshFromBuffer(&in);
        if (!decoded.ok()) return fail(what + " stream is malformed (Draco: " + decoded.status().error_msg_string() + ")");
        const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
        if (!mesh) return fail(what + " stream is malformed (Draco decoded no mesh)");
        const size_t points = mesh->num_points(), faces = mesh->num_faces();
        if (points == 0 || faces == 0) return fail(what + " stream decodes to no triangles");
        if (points > kMaxVertices || faces > kMaxIndices / 3)
            return fail(what + " stream decodes to " + std::to_string(points) + " points and " + std::to_string(faces) +
                        " triangles, more than the loader's limits");

        std::vector<unsigned char> bytes;
        auto add_view = [&](const std::vector<unsigned char>& data) {
            while (bytes.size() % 4) bytes.push_back(0);
            tinygltf::BufferView v;
            v.buffer = int(m_.buffers.size()); // the buffer appended below
            v.byteOffset = bytes.size();
            v.byteLength = data.size();
            bytes.insert(bytes.end(), data.begin(), data.end());
            m_.bufferViews.push_back(v);
            return int(m_.bufferViews.size()) - 1;
        };
        for (const std::string& key : attributes.Keys()) {
            const auto it = p.attributes.find(key);
            if (it == p.attributes.end())
                return fail(what + " names attribute " + key.substr(0, 40) + ", which the primitive does not have");
            if (it->second < 0 || size_t(it->second) >= m_.accessors.size())
                return fail(what + ": the primitive's " + key + " accessor is missing");
            const tinygltf::Value& id = attributes.Get(key);
            int64_t unique_id = -1;
            if (!id.IsNumber() || !member(attributes, key.c_str(), -1, &unique_id) || unique_id > 0xffffffffLL)
                return fail(what + "'s " + key + " is not a Draco attribute id");
            const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(uint32_t(unique_id));
            if (!a) return fail(what + "'s " + key + " names Draco attribute " + std::to_string(unique_id) +
                                ", which the stream does not have");
            tinygltf::Accessor accessor = m_.accessors[size_t(it->second)];
            const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(accessor.type));
            if (ncomp < 1 || ncomp > 4) return fail(what + "'s " + key + " accessor is not SCALAR or VEC2..VEC4");
            if (a->num_components() != ncomp)
                return fail(what + "'s " + key + " has " + std::to_string(int(a->num_components())) +
                            " components in the stream, " + std::to_string(ncomp) + " in its accessor");
            if (!reserve(points * size_t(ncomp) * 4, what)) return false;
            std::vector<unsigned char> data;
            bool ok = false;
            switch (accessor.componentType) {
            case TINYGLTF_COMPONENT_TYPE_BYTE: ok = convert<int8_t>(*a, points, size_t(ncomp), &data); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: ok = convert<uint8_t>(*a, points, size_t(ncomp), &data); break;
            case TINYGLTF_COMPONENT_TYPE_SHORT: ok = convert<int16_t>(*a, points, size_t(ncomp), &data); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: ok = convert<uint16_t>(*a, points, size_t(ncomp), &data); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: ok = convert<uint32_t>(*a, points, size_t(ncomp), &data); break;
            case TINYGLTF_COMPONENT_TYPE_FLOAT: ok = convert<float>(*a, points, size_t(ncomp), &data); break;
            default: return fail(what + "'s " + key + " accessor has a component type Draco cannot decode into");
            }
            if (!ok)
                return fail(what + "'s " + key + " values do not fit its accessor's component type (or the stream is "
                                                 "malformed)");
            accessor.bufferView = add_view(data);
            accessor.byteOffset = 0;
            accessor.count = points;
            accessor.sparse.isSparse = false; // the stream holds every value
            m_.accessors.push_back(accessor);
            it->second = int(m_.accessors.size()) - 1;
        }
        // The faces, as a triangle list of UNSIGNED_INT.
        if (!reserve(faces * 12, what)) return false;
        std::vector<unsigned char> indices(faces * 12);
        for (size_t f = 0; f < faces; ++f) {
            const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(uint32_t(f)));
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = face[k].value();
                if (v >= points) return fail(what + " stream is malformed (a face names point " + std::to_string(v) + ")");
                std::memcpy(&indices[f * 12 + size_t(k) * 4], &v, 4);
            }
        }
        tinygltf::Accessor index_accessor;
        index_accessor.bufferView = add_view(indices);
        index_accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        index_accessor.type = TINYGLTF_TYPE_SCALAR;
        index_accessor.count = faces * 3;
        m_.accessors.push_back(index_accessor);
        p.indices = int(m_.accessors.size()) - 1;
        p.mode = TINYGLTF_MODE_TRIANGLES; // Draco's faces are triangles, whatever the stream was made from
        add_buffer(&m_, std::move(bytes));
        p.extensions.erase(kDraco);
        return true;
    }

    tinygltf::Model& m_;
    const std::string& name_;
    std::string* error_;
    size_t decoded_bytes_ = 0;
};

} // namespace

void prepare_compressed(nlohmann::json* doc, Rewrites* rewrites) {
    if (!doc->is_object()) return;
    // tinygltf 2.7 reads data URIs of PNG, JPEG, BMP and GIF images only (it takes any other
    // for a file name): a WebP or KTX2 image's bytes are passed on as octet-stream data, and
    // the image callback knows WebP by its signature.
    auto images = doc->find("images");
    if (images != doc->end() && images->is_array())
        for (auto& image : *images) {
            if (!image.is_object()) continue;
            const auto uri = image.find("uri");
            if (uri == image.end() || !uri->is_string()) continue;
            const std::string& u = uri->get_ref<const std::string&>();
            for (const char* prefix : {"data:image/webp;base64,", "data:image/ktx2;base64,"})
                if (u.compare(0, std::strlen(prefix), prefix) == 0) {
                    *uri = "data:application/octet-stream;base64," + u.substr(std::strlen(prefix));
                    rewrites->changed = true;
                    break;
                }
        }
    auto buffers = doc->find("buffers");
    if (buffers != doc->end() && buffers->is_array())
        for (auto& b : *buffers) {
            if (!b.is_object()) continue;
            const auto uri = b.find("uri");
            if (uri != b.end() && !(uri->is_string() && uri->get<std::string>().empty())) continue;
            const auto ext = b.find("extensions");
            if (ext == b.end() || !ext->is_object()) continue;
            const auto meshopt = ext->find(kMeshopt);
            if (meshopt == ext->end() || !meshopt->is_object()) continue;
            const auto fallback = meshopt->find("fallback");
            if (fallback == meshopt->end() || !fallback->is_boolean() || !fallback->get<bool>()) continue;
            // A placeholder of one byte: only views decoded from other buffers lie over it.
            b["uri"] = "data:application/octet-stream;base64,AA==";
            b["byteLength"] = 1;
            rewrites->changed = true;
        }
    auto meshes = doc->find("meshes");
    if (meshes == doc->end() || !meshes->is_array()) return;
    for (auto& mesh : *meshes) {
        if (!mesh.is_object()) continue;
        auto primitives = mesh.find("primitives");
        if (primitives == mesh.end() || !primitives->is_array()) continue;
        for (auto& p : *primitives) {
            if (!p.is_object()) continue;
            const auto ext = p.find("extensions");
            if (ext == p.end() || !ext->is_object() || !ext->contains(kDraco)) continue;
            if (!p.contains("indices")) continue;
            p.erase("indices"); // the decoded faces replace them
            rewrites->changed = true;
        }
    }
}

bool decode_compressed(tinygltf::Model* model, const std::string& name, std::string* error) {
    return Decoder(model, name, error).run();
}

bool is_webp(const uint8_t* bytes, size_t size) {
    return size >= 12 && std::memcmp(bytes, "RIFF", 4) == 0 && std::memcmp(bytes + 8, "WEBP", 4) == 0;
}

bool decode_webp(const uint8_t* bytes, size_t size, uint32_t max_side, tinygltf::Image* image, std::string* error) {
    int width = 0, height = 0;
    if (!WebPGetInfo(bytes, size, &width, &height) || width <= 0 || height <= 0) {
        *error = "not a WebP image libwebp reads (corrupt or truncated)";
        return false;
    }
    if (uint32_t(width) > max_side || uint32_t(height) > max_side) {
        *error = "a WebP image of " + std::to_string(width) + "x" + std::to_string(height) + " (at most " +
                 std::to_string(max_side) + " a side)";
        return false;
    }
    std::vector<unsigned char> rgba(size_t(width) * size_t(height) * 4);
    if (!WebPDecodeRGBAInto(bytes, size, rgba.data(), rgba.size(), width * 4)) {
        *error = "a WebP image whose data libwebp cannot decode (corrupt or truncated)";
        return false;
    }
    image->width = width;
    image->height = height;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image = std::move(rgba);
    return true;
}

} // namespace scene::gltf

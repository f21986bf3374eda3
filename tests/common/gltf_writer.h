// Writes small glTF 2.0 documents for the tests (one buffer, embedded as base64): the tests
// make their own scenes, and their own broken ones.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace testgltf {

inline std::string base64(const std::vector<uint8_t>& bytes) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t a = bytes[i], b = i + 1 < bytes.size() ? bytes[i + 1] : 0, c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const uint32_t v = (a << 16) | (b << 8) | c;
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? table[v & 63] : '=';
    }
    return out;
}

// A mesh of `positions` (xyz floats) and `indices` (uint16) in one node with `node` fields
// (e.g. {"translation", {..}}), one material of `base_color`. Returns the document; tests
// edit it to break it.
inline nlohmann::json mesh_document(const std::vector<float>& positions, const std::vector<uint16_t>& indices,
                                    const nlohmann::json& node_fields = nlohmann::json::object(),
                                    const std::vector<double>& base_color = {1.0, 1.0, 1.0, 1.0}) {
    std::vector<uint8_t> bytes(positions.size() * 4 + indices.size() * 2);
    std::memcpy(bytes.data(), positions.data(), positions.size() * 4);
    std::memcpy(bytes.data() + positions.size() * 4, indices.data(), indices.size() * 2);
    while (bytes.size() % 4) bytes.push_back(0);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t i = 0; i < positions.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], positions[i]);
        hi[i % 3] = std::max(hi[i % 3], positions[i]);
    }
    nlohmann::json node = {{"mesh", 0}};
    for (auto& [k, v] : node_fields.items()) node[k] = v;
    return {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {node}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}}}}}},
        {"materials", {{{"pbrMetallicRoughness", {{"baseColorFactor", base_color}}}}}},
        {"buffers",
         {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positions.size() * 4}},
          {{"buffer", 0}, {"byteOffset", positions.size() * 4}, {"byteLength", indices.size() * 2}}}},
        {"accessors",
         {{{"bufferView", 0},
           {"componentType", 5126},
           {"count", positions.size() / 3},
           {"type", "VEC3"},
           {"min", {lo[0], lo[1], lo[2]}},
           {"max", {hi[0], hi[1], hi[2]}}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}}}},
    };
}

// A vertical quad facing +Z: x in [x0, x1], y in [y0, y1], at z.
inline nlohmann::json quad_document(double x0, double x1, double y0, double y1, double z,
                                    const std::vector<double>& base_color = {0.3, 0.3, 0.3, 1.0}) {
    const std::vector<float> p = {float(x0), float(y0), float(z), float(x1), float(y0), float(z),
                                  float(x1), float(y1), float(z), float(x0), float(y1), float(z)};
    return mesh_document(p, {0, 1, 2, 0, 2, 3}, nlohmann::json::object(), base_color);
}

// Builds a document from raw accessors, for the tests of component types, strides and sparse
// storage: view() appends bytes to the one buffer (4-byte aligned) as a buffer view,
// accessor() describes them, document() wraps one triangle-list primitive in a node.
struct Builder {
    std::vector<uint8_t> bytes;
    nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array();

    int view(const std::vector<uint8_t>& data, size_t stride = 0) {
        while (bytes.size() % 4) bytes.push_back(0);
        nlohmann::json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", data.size()}};
        if (stride) v["byteStride"] = stride;
        bytes.insert(bytes.end(), data.begin(), data.end());
        views.push_back(v);
        return int(views.size()) - 1;
    }
    template <typename T>
    int view_of(const std::vector<T>& values, size_t stride = 0) {
        std::vector<uint8_t> b(values.size() * sizeof(T));
        std::memcpy(b.data(), values.data(), b.size());
        return view(b, stride);
    }
    // `view` < 0: an accessor without a buffer view (zeros, unless sparse).
    int accessor(int view, int component, size_t count, const char* type, bool normalized = false,
                 size_t byte_offset = 0) {
        nlohmann::json a = {{"componentType", component}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        if (normalized) a["normalized"] = true;
        if (byte_offset) a["byteOffset"] = byte_offset;
        accessors.push_back(a);
        return int(accessors.size()) - 1;
    }
    // Gives accessor `a` a sparse substitution: `indices` (of `index_component`) and `values`
    // (packed as the accessor's elements).
    template <typename I, typename V>
    void sparse(int a, const std::vector<I>& indices, int index_component, const std::vector<V>& values) {
        const int index_view = view_of(indices), value_view = view_of(values);
        accessors[size_t(a)]["sparse"] = {
            {"count", indices.size()},
            {"indices", {{"bufferView", index_view}, {"componentType", index_component}}},
            {"values", {{"bufferView", value_view}}}};
    }
    nlohmann::json document(const nlohmann::json& attributes, int indices = -1,
                            const nlohmann::json& material = {{"pbrMetallicRoughness", nlohmann::json::object()}},
                            const nlohmann::json& node_fields = nlohmann::json::object()) const {
        nlohmann::json primitive = {{"attributes", attributes}, {"material", 0}};
        if (indices >= 0) primitive["indices"] = indices;
        nlohmann::json node = {{"mesh", 0}};
        for (auto& [k, v] : node_fields.items()) node[k] = v;
        std::vector<uint8_t> padded = bytes;
        while (padded.size() % 4 || padded.empty()) padded.push_back(0);
        return {
            {"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0}}}}},
            {"nodes", {node}},
            {"meshes", {{{"primitives", {primitive}}}}},
            {"materials", {material}},
            {"buffers",
             {{{"byteLength", padded.size()}, {"uri", "data:application/octet-stream;base64," + base64(padded)}}}},
            {"bufferViews", views},
            {"accessors", accessors},
        };
    }
};

// Element `values` (components of type T, `per_element` each) laid out `stride` bytes apart,
// zero-padded: e.g. BYTE VEC3 positions at the 4-byte stride glTF asks of vertex attributes.
template <typename T>
std::vector<uint8_t> strided(const std::vector<T>& values, size_t per_element, size_t stride) {
    const size_t n = values.size() / per_element;
    std::vector<uint8_t> b(n * stride, 0);
    for (size_t i = 0; i < n; ++i) std::memcpy(&b[i * stride], &values[i * per_element], per_element * sizeof(T));
    return b;
}

// A 2x2 RGBA PNG (red, green in each row), for a material that needs a base colour texture.
inline std::string png_data_uri() {
    return "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAIAAAACCAYAAABytg0kAAAAEElEQVR4nGP4z8DwHwoh"
           "FABFzAf5Zsv/OQAAAABJRU5ErkJggg==";
}

} // namespace testgltf

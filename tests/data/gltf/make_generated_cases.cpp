// Writes the generated part of the glTF corpus (tests/data/gltf/generated/): the cases no
// public sample file covers small enough (compressed streams made with the Debian encoders of
// the decoders the loader uses, malformed streams, WebP and KTX2 fallbacks, missing images,
// required and optional extensions, TEXCOORD_1, COLOR_0, sparse positions, mixed primitive
// modes, placement). Deterministic: running it again writes the same bytes.
//   cmake --build BUILD --target csk_gltf_corpus_generator
//   BUILD/tests/csk_gltf_corpus_generator tests/data/gltf/generated
#include "../../common/gltf_writer.h"

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>
#include <stb/stb_image_write.h>
#include <webp/encode.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using nlohmann::json;

namespace {

std::string out_dir;

void write(const std::string& name, const std::string& bytes) {
    std::ofstream(out_dir + "/" + name, std::ios::binary) << bytes;
    std::printf("%s (%zu bytes)\n", name.c_str(), bytes.size());
}
void write(const std::string& name, const json& doc) { write(name, doc.dump(1) + "\n"); }

std::string data_uri(const char* mime, const std::vector<uint8_t>& bytes) {
    return std::string("data:") + mime + ";base64," + testgltf::base64(bytes);
}

// A 4x4 RGBA test pattern: red and yellow checks.
std::vector<uint8_t> pattern_rgba() {
    std::vector<uint8_t> p(4 * 4 * 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            uint8_t* t = &p[size_t(y * 4 + x) * 4];
            t[0] = 230;
            t[1] = (x + y) % 2 ? 200 : 30;
            t[2] = 20;
            t[3] = 255;
        }
    return p;
}

std::vector<uint8_t> png_bytes() {
    std::vector<uint8_t> out;
    const std::vector<uint8_t> rgba = pattern_rgba();
    stbi_write_png_to_func([](void* ctx, void* data, int size) {
        auto* o = static_cast<std::vector<uint8_t>*>(ctx);
        o->insert(o->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
    }, &out, 4, 4, 4, rgba.data(), 16);
    return out;
}

std::vector<uint8_t> webp_bytes() {
    const std::vector<uint8_t> rgba = pattern_rgba();
    uint8_t* data = nullptr;
    const size_t n = WebPEncodeLosslessRGBA(rgba.data(), 4, 4, 16, &data);
    std::vector<uint8_t> out(data, data + n);
    WebPFree(data);
    return out;
}

// A unit box centred on (0, 0.5, 0) (standing on y = 0): 24 vertices (4 a face, own normals
// and uvs), 36 indices.
struct Box {
    std::vector<float> positions, normals, uvs;
    std::vector<uint32_t> indices;
};
Box box() {
    Box b;
    const int axes[6][3] = {{0, 1, 2}, {0, 1, 2}, {1, 2, 0}, {1, 2, 0}, {2, 0, 1}, {2, 0, 1}};
    for (int f = 0; f < 6; ++f) {
        const float s = f % 2 ? -1.0f : 1.0f;
        const int n = axes[f][2], u = axes[f][0], v = axes[f][1];
        const uint32_t base = uint32_t(b.positions.size() / 3);
        const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const auto& c : corners) {
            float p[3];
            p[n] = 0.5f * s;
            p[u] = 0.5f * c[0] * s;
            p[v] = 0.5f * c[1];
            p[1] += 0.5f;
            b.positions.insert(b.positions.end(), {p[0], p[1], p[2]});
            float nn[3] = {0, 0, 0};
            nn[n] = s;
            b.normals.insert(b.normals.end(), {nn[0], nn[1], nn[2]});
            b.uvs.insert(b.uvs.end(), {(c[0] + 1) * 0.5f, (1 - c[1]) * 0.5f});
        }
        b.indices.insert(b.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    return b;
}

json base_doc(const json& primitive, const json& material = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.3, 0.2, 1.0}}}}}) {
    return {{"asset", {{"version", "2.0"}, {"generator", "cloudsky tests/data/gltf/make_generated_cases.cpp"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0}}}}},
            {"nodes", {{{"mesh", 0}}}},
            {"meshes", {{{"primitives", {primitive}}}}},
            {"materials", {material}}};
}

template <typename T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
    std::vector<uint8_t> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

// An uncompressed box (POSITION, NORMAL, TEXCOORD_0, uint16 indices) through a Builder.
json plain_box(const json& material, bool uvs = true) {
    const Box b = box();
    testgltf::Builder g;
    std::vector<uint16_t> idx(b.indices.begin(), b.indices.end());
    const int pos = g.accessor(g.view_of(b.positions), 5126, 24, "VEC3");
    g.accessors[size_t(pos)]["min"] = {-0.5, 0.0, -0.5};
    g.accessors[size_t(pos)]["max"] = {0.5, 1.0, 0.5};
    json attributes = {{"POSITION", pos}, {"NORMAL", g.accessor(g.view_of(b.normals), 5126, 24, "VEC3")}};
    if (uvs) attributes["TEXCOORD_0"] = g.accessor(g.view_of(b.uvs), 5126, 24, "VEC2");
    return g.document(attributes, g.accessor(g.view_of(idx), 5123, 36, "SCALAR"), material);
}

json textured(int texture) { return {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", texture}}}}}}; }

// ---- EXT_meshopt_compression ----

struct Meshopt {
    std::vector<uint8_t> stream;   // the compressed buffer
    json views = json::array();    // buffer views over the fallback buffer (1), each with the extension
    size_t fallback_bytes = 0;
    int add(const std::vector<uint8_t>& encoded, size_t count, size_t stride, const char* mode, const char* filter,
            int target) {
        while (stream.size() % 4) stream.push_back(0);
        json ext = {{"buffer", 0}, {"byteOffset", stream.size()}, {"byteLength", encoded.size()},
                    {"byteStride", stride}, {"count", count}, {"mode", mode}};
        if (filter) ext["filter"] = filter;
        stream.insert(stream.end(), encoded.begin(), encoded.end());
        json v = {{"buffer", 1}, {"byteOffset", fallback_bytes}, {"byteLength", count * stride}, {"target", target},
                  {"extensions", {{"EXT_meshopt_compression", ext}}}};
        if (std::string(mode) == "ATTRIBUTES") v["byteStride"] = stride;
        fallback_bytes += (count * stride + 3) / 4 * 4;
        views.push_back(v);
        return int(views.size()) - 1;
    }
};

std::vector<uint8_t> encode_vertices(const void* data, size_t count, size_t stride) {
    std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), data, count, stride));
    return out;
}

// The box with positions through the EXPONENTIAL filter (FLOAT VEC3), normals OCTAHEDRAL
// (normalized BYTE VEC4 -> VEC3 at stride 4: KHR_mesh_quantization), uvs plain, and its
// indices as TRIANGLES (`sequence` false) or INDICES, 2 or 4 bytes.
json meshopt_box(bool sequence, size_t index_size, std::vector<uint8_t>* stream_out, bool quantized_normals = true) {
    const Box b = box();
    Meshopt m;
    std::vector<uint32_t> exp(24 * 3);
    meshopt_encodeFilterExp(exp.data(), 24, 12, 15, b.positions.data());
    const int pos = m.add(encode_vertices(exp.data(), 24, 12), 24, 12, "ATTRIBUTES", "EXPONENTIAL", 34962);
    int nrm;
    if (quantized_normals) {
        std::vector<float> n4;
        for (size_t i = 0; i < 24; ++i) n4.insert(n4.end(), {b.normals[i * 3], b.normals[i * 3 + 1], b.normals[i * 3 + 2], 1.0f});
        std::vector<int8_t> oct(24 * 4);
        meshopt_encodeFilterOct(oct.data(), 24, 4, 8, n4.data());
        nrm = m.add(encode_vertices(oct.data(), 24, 4), 24, 4, "ATTRIBUTES", "OCTAHEDRAL", 34962);
    } else {
        nrm = m.add(encode_vertices(b.normals.data(), 24, 12), 24, 12, "ATTRIBUTES", nullptr, 34962);
    }
    const int uv = m.add(encode_vertices(b.uvs.data(), 24, 8), 24, 8, "ATTRIBUTES", nullptr, 34962);
    std::vector<uint8_t> encoded;
    if (sequence) {
        encoded.resize(meshopt_encodeIndexSequenceBound(36, 24));
        encoded.resize(meshopt_encodeIndexSequence(encoded.data(), encoded.size(), b.indices.data(), 36));
    } else {
        encoded.resize(meshopt_encodeIndexBufferBound(36, 24));
        encoded.resize(meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), b.indices.data(), 36));
    }
    const int idx = m.add(encoded, 36, index_size, sequence ? "INDICES" : "TRIANGLES", nullptr, 34963);
    json accessors = {
        {{"bufferView", pos}, {"componentType", 5126}, {"count", 24}, {"type", "VEC3"}, {"min", {-0.5, 0.0, -0.5}},
         {"max", {0.5, 1.0, 0.5}}},
        quantized_normals ? json{{"bufferView", nrm}, {"componentType", 5120}, {"normalized", true}, {"count", 24}, {"type", "VEC3"}}
                          : json{{"bufferView", nrm}, {"componentType", 5126}, {"count", 24}, {"type", "VEC3"}},
        {{"bufferView", uv}, {"componentType", 5126}, {"count", 24}, {"type", "VEC2"}},
        {{"bufferView", idx}, {"componentType", index_size == 2 ? 5123 : 5125}, {"count", 36}, {"type", "SCALAR"}}};
    json doc = base_doc({{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}, {"material", 0}});
    doc["accessors"] = accessors;
    doc["bufferViews"] = m.views;
    while (m.stream.size() % 4) m.stream.push_back(0);
    doc["buffers"] = {{{"byteLength", m.stream.size()}, {"uri", data_uri("application/octet-stream", m.stream)}},
                      {{"byteLength", m.fallback_bytes}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}};
    doc["extensionsUsed"] = {"EXT_meshopt_compression"};
    if (quantized_normals) doc["extensionsUsed"].push_back("KHR_mesh_quantization");
    doc["extensionsRequired"] = doc["extensionsUsed"];
    if (stream_out) *stream_out = m.stream;
    return doc;
}

// A .glb of `doc` whose buffer 0 (the one with a data uri) becomes the BIN chunk.
std::string glb(json doc) {
    const std::string uri = doc["buffers"][0]["uri"];
    const std::string b64 = uri.substr(uri.find(',') + 1);
    std::vector<uint8_t> bin;
    static const std::string table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    uint32_t acc = 0;
    int bits = 0;
    for (char c : b64) {
        if (c == '=') break;
        acc = (acc << 6) | uint32_t(table.find(c));
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            bin.push_back(uint8_t((acc >> bits) & 0xff));
        }
    }
    doc["buffers"][0].erase("uri");
    std::string text = doc.dump();
    while (text.size() % 4) text.push_back(' ');
    while (bin.size() % 4) bin.push_back(0);
    std::string out = "glTF";
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(uint32_t(text.size()));
    u32(0x4E4F534Au);
    out += text;
    u32(uint32_t(bin.size()));
    u32(0x004E4942u);
    out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    return out;
}

// ---- KHR_draco_mesh_compression ----

json draco_box(std::vector<uint8_t>* stream_out) {
    const Box b = box();
    draco::TriangleSoupMeshBuilder builder;
    builder.Start(12);
    const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int nrm = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
    const int uv = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
    for (int f = 0; f < 12; ++f) {
        const uint32_t* t = &b.indices[size_t(f) * 3];
        builder.SetAttributeValuesForFace(pos, draco::FaceIndex(f), &b.positions[t[0] * 3], &b.positions[t[1] * 3],
                                          &b.positions[t[2] * 3]);
        builder.SetAttributeValuesForFace(nrm, draco::FaceIndex(f), &b.normals[t[0] * 3], &b.normals[t[1] * 3],
                                          &b.normals[t[2] * 3]);
        builder.SetAttributeValuesForFace(uv, draco::FaceIndex(f), &b.uvs[t[0] * 2], &b.uvs[t[1] * 2], &b.uvs[t[2] * 2]);
    }
    const std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
    draco::EncoderBuffer buffer;
    if (!encoder.EncodeMeshToBuffer(*mesh, &buffer).ok()) std::fprintf(stderr, "draco encoding failed\n");
    std::vector<uint8_t> stream(buffer.data(), buffer.data() + buffer.size());
    const size_t points = mesh->num_points();
    json doc = base_doc({{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
                         {"indices", 3},
                         {"material", 0},
                         {"extensions",
                          {{"KHR_draco_mesh_compression",
                            {{"bufferView", 0},
                             {"attributes",
                              {{"POSITION", mesh->attribute(pos)->unique_id()},
                               {"NORMAL", mesh->attribute(nrm)->unique_id()},
                               {"TEXCOORD_0", mesh->attribute(uv)->unique_id()}}}}}}}},
                        textured(0));
    doc["accessors"] = {{{"componentType", 5126}, {"count", points}, {"type", "VEC3"}, {"min", {-0.5, 0.0, -0.5}},
                         {"max", {0.5, 1.0, 0.5}}},
                        {{"componentType", 5126}, {"count", points}, {"type", "VEC3"}},
                        {{"componentType", 5126}, {"count", points}, {"type", "VEC2"}},
                        {{"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}};
    std::vector<uint8_t> padded = stream;
    while (padded.size() % 4) padded.push_back(0);
    doc["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", stream.size()}}};
    doc["buffers"] = {{{"byteLength", padded.size()}, {"uri", data_uri("application/octet-stream", padded)}}};
    doc["textures"] = {{{"source", 0}}};
    doc["images"] = {{{"uri", data_uri("image/png", png_bytes())}}};
    doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    if (stream_out) *stream_out = stream;
    return doc;
}

void set_buffer(json* doc, int index, const std::vector<uint8_t>& bytes) {
    std::vector<uint8_t> padded = bytes;
    while (padded.size() % 4) padded.push_back(0);
    (*doc)["buffers"][size_t(index)] = {{"byteLength", padded.size()}, {"uri", data_uri("application/octet-stream", padded)}};
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUT_DIR (tests/data/gltf/generated)\n", argv[0]);
        return 2;
    }
    out_dir = argv[1];
    const std::string png = data_uri("image/png", png_bytes()), webp = data_uri("image/webp", webp_bytes());

    // EXT_meshopt_compression: every mode and filter, .gltf and .glb, required and optional.
    std::vector<uint8_t> stream;
    write("meshopt_filters_triangles.gltf", meshopt_box(false, 2, &stream));
    write("meshopt_sequence_u32.glb", glb(meshopt_box(true, 4, nullptr)));
    {
        // Optional: the fallback buffer has the uncompressed bytes (a reader without the
        // extension reads them); the loader decodes the streams all the same.
        json doc = meshopt_box(false, 4, nullptr, false);
        const Box b = box();
        std::vector<uint8_t> plain;
        auto append = [&](const std::vector<uint8_t>& v) {
            plain.insert(plain.end(), v.begin(), v.end());
            while (plain.size() % 4) plain.push_back(0);
        };
        append(bytes_of(b.positions));
        append(bytes_of(b.normals));
        append(bytes_of(b.uvs));
        append(bytes_of(b.indices));
        doc["buffers"][1] = {{"byteLength", plain.size()}, {"uri", data_uri("application/octet-stream", plain)},
                             {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}};
        doc["extensionsRequired"] = json::array();
        write("meshopt_optional_with_fallback_data.gltf", doc);
    }
    {
        json doc = meshopt_box(false, 2, &stream);
        std::vector<uint8_t> cut(stream.begin(), stream.begin() + 40); // the first view's stream, truncated
        set_buffer(&doc, 0, cut);
        doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 40;
        write("meshopt_truncated_stream.gltf", doc);
    }
    {
        json doc = meshopt_box(false, 2, nullptr);
        doc["bufferViews"][2]["extensions"]["EXT_meshopt_compression"]["byteStride"] = 6;
        write("meshopt_bad_stride.gltf", doc);
    }
    {
        json doc = meshopt_box(false, 2, nullptr);
        doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = 100000000;
        write("meshopt_absurd_count.gltf", doc);
    }

    // KHR_draco_mesh_compression.
    write("draco_box_textured.gltf", draco_box(&stream));
    {
        json doc = draco_box(&stream);
        std::vector<uint8_t> bad = stream;
        for (size_t i = bad.size() / 3; i < bad.size(); ++i) bad[i] = uint8_t(bad[i] ^ 0x5a);
        bad.resize(bad.size() * 2 / 3);
        set_buffer(&doc, 0, bad);
        doc["bufferViews"][0]["byteLength"] = bad.size();
        write("draco_corrupt_stream.gltf", doc);
    }
    {
        json doc = draco_box(nullptr);
        doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["TEXCOORD_0"] = 7;
        write("draco_missing_attribute.gltf", doc);
    }

    // Images: WebP (required, optional with a PNG fallback, corrupt), KTX2 with a fallback,
    // KTX2 required, a KTX2 normal map, a missing file.
    {
        json doc = plain_box(textured(0));
        doc["textures"] = {{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}};
        doc["images"] = {{{"uri", webp}}};
        doc["extensionsUsed"] = {"EXT_texture_webp"};
        doc["extensionsRequired"] = {"EXT_texture_webp"};
        write("webp_required.gltf", doc);
        doc["images"] = {{{"uri", "../gltf-transform/test-lossy.webp"}}};
        write("webp_required_lossy_file.gltf", doc);
        std::vector<uint8_t> cut = webp_bytes();
        cut.resize(cut.size() / 2);
        doc["images"] = {{{"uri", data_uri("image/webp", cut)}}};
        write("webp_truncated.gltf", doc);
        doc["textures"] = {{{"source", 0}, {"extensions", {{"EXT_texture_webp", {{"source", 1}}}}}}};
        doc["images"] = {{{"uri", png}}, {{"uri", "../validator/VP8L_red.webp"}}};
        doc["extensionsRequired"] = json::array();
        write("webp_optional_png_fallback.gltf", doc);
    }
    {
        json doc = plain_box(textured(0));
        doc["textures"] = {{{"source", 0}, {"extensions", {{"KHR_texture_basisu", {{"source", 1}}}}}}};
        doc["images"] = {{{"uri", png}}, {{"uri", "../gltf-transform/2d_rgba8.ktx2"}, {"mimeType", "image/ktx2"}}};
        doc["extensionsUsed"] = {"KHR_texture_basisu"};
        write("ktx2_with_png_fallback.gltf", doc);
        doc["textures"] = {{{"extensions", {{"KHR_texture_basisu", {{"source", 0}}}}}}};
        doc["images"] = {{{"uri", "../gltf-transform/2d_rgba8.ktx2"}, {"mimeType", "image/ktx2"}}};
        doc["extensionsRequired"] = {"KHR_texture_basisu"};
        write("ktx2_required.gltf", doc);
        json material = textured(0);
        material["normalTexture"] = {{"index", 1}};
        doc = plain_box(material);
        doc["textures"] = {{{"source", 0}}, {{"source", 1}}};
        doc["images"] = {{{"uri", png}}, {{"uri", "../gltf-transform/2d_rgba8.ktx2"}, {"mimeType", "image/ktx2"}}};
        write("ktx2_normal_map_not_drawn.gltf", doc);
        doc = plain_box(textured(0));
        doc["textures"] = {{{"source", 0}}};
        doc["images"] = {{{"uri", "no_such_texture.png"}}};
        write("missing_image_file.gltf", doc);
    }

    // Extensions required and optional that the loader does not implement.
    {
        json doc = plain_box({{"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.6, 0.9, 1.0}}}}}, false);
        doc["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_lights_punctual"};
        write("unknown_optional_extensions.gltf", doc);
        doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
        doc["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
        write("unknown_required_extension.gltf", doc);
    }

    // Attributes: TEXCOORD_1 with a texture transform, COLOR_0 as normalized bytes, sparse
    // positions, quantized attributes without compression.
    {
        const Box b = box();
        testgltf::Builder g;
        std::vector<uint16_t> idx(b.indices.begin(), b.indices.end());
        std::vector<float> uv1;
        for (size_t i = 0; i < b.uvs.size(); ++i) uv1.push_back(b.uvs[i] * 0.5f + 0.25f);
        const int pos = g.accessor(g.view_of(b.positions), 5126, 24, "VEC3");
        json material = {{"pbrMetallicRoughness",
                          {{"baseColorTexture",
                            {{"index", 0}, {"texCoord", 1},
                             {"extensions", {{"KHR_texture_transform", {{"scale", {2.0, 2.0}}, {"rotation", 0.3}}}}}}}}}};
        json doc = g.document({{"POSITION", pos},
                               {"TEXCOORD_0", g.accessor(g.view_of(std::vector<float>(48, 0.0f)), 5126, 24, "VEC2")},
                               {"TEXCOORD_1", g.accessor(g.view_of(uv1), 5126, 24, "VEC2")}},
                              g.accessor(g.view_of(idx), 5123, 36, "SCALAR"), material);
        doc["textures"] = {{{"source", 0}}};
        doc["images"] = {{{"uri", png}}};
        doc["extensionsUsed"] = {"KHR_texture_transform"};
        write("texcoord1_texture_transform.gltf", doc);
    }
    {
        const Box b = box();
        testgltf::Builder g;
        std::vector<uint16_t> idx(b.indices.begin(), b.indices.end());
        std::vector<uint8_t> colors;
        for (size_t i = 0; i < 24; ++i) colors.insert(colors.end(), {uint8_t(i * 10), uint8_t(255 - i * 10), 128, 0});
        const int pos = g.accessor(g.view_of(b.positions), 5126, 24, "VEC3");
        const int color_view = g.view(colors, 4);
        const int color = g.accessor(color_view, 5121, 24, "VEC3", true);
        const int indices = g.accessor(g.view_of(idx), 5123, 36, "SCALAR");
        json doc = g.document({{"POSITION", pos}, {"COLOR_0", color}}, indices);
        write("color0_normalized_bytes.gltf", doc);
    }
    {
        const Box b = box();
        testgltf::Builder g;
        std::vector<uint16_t> idx(b.indices.begin(), b.indices.end());
        std::vector<uint16_t> which;
        for (uint16_t i = 0; i < 24; ++i) which.push_back(i);
        const int pos = g.accessor(-1, 5126, 24, "VEC3"); // zeros, every value substituted
        g.sparse(pos, which, 5123, b.positions);
        g.accessors[size_t(pos)]["min"] = {-0.5, 0.0, -0.5};
        g.accessors[size_t(pos)]["max"] = {0.5, 1.0, 0.5};
        write("sparse_positions_without_view.gltf",
              g.document({{"POSITION", pos}}, g.accessor(g.view_of(idx), 5123, 36, "SCALAR")));
    }
    {
        const Box b = box();
        testgltf::Builder g;
        std::vector<int16_t> q;
        for (float p : b.positions) q.push_back(int16_t(p * 1000.0f));
        std::vector<uint16_t> uvq;
        for (float u : b.uvs) uvq.push_back(uint16_t(u * 65535.0f));
        std::vector<uint16_t> idx(b.indices.begin(), b.indices.end());
        const int pos = g.accessor(g.view(testgltf::strided(q, 3, 8), 8), 5122, 24, "VEC3");
        g.accessors[size_t(pos)]["min"] = {-500, 0, -500};
        g.accessors[size_t(pos)]["max"] = {500, 1000, 500};
        json doc = g.document({{"POSITION", pos}, {"TEXCOORD_0", g.accessor(g.view_of(uvq), 5123, 24, "VEC2", true)}},
                              g.accessor(g.view_of(idx), 5123, 36, "SCALAR"), textured(0),
                              {{"scale", {0.001, 0.001, 0.001}}});
        doc["textures"] = {{{"source", 0}}};
        doc["images"] = {{{"uri", png}}};
        doc["extensionsUsed"] = {"KHR_mesh_quantization"};
        doc["extensionsRequired"] = {"KHR_mesh_quantization"};
        write("quantized_short_positions.gltf", doc);
        doc.erase("extensionsUsed");
        doc.erase("extensionsRequired");
        write("quantized_undeclared.gltf", doc);
    }

    // Primitive modes in one mesh: a strip, a fan, points and lines beside them.
    {
        testgltf::Builder g;
        const std::vector<float> quad = {-1, 0, 0, 1, 0, 0, -1, 2, 0, 1, 2, 0};
        const std::vector<float> fan = {2, 0, 0, 4, 0, 0, 4, 2, 0, 2, 2, 0};
        const int strip_pos = g.accessor(g.view_of(quad), 5126, 4, "VEC3");
        const int fan_pos = g.accessor(g.view_of(fan), 5126, 4, "VEC3");
        json doc = g.document({{"POSITION", strip_pos}});
        doc["meshes"][0]["primitives"] = {{{"attributes", {{"POSITION", strip_pos}}}, {"mode", 5}, {"material", 0}},
                                          {{"attributes", {{"POSITION", fan_pos}}}, {"mode", 6}, {"material", 0}},
                                          {{"attributes", {{"POSITION", fan_pos}}}, {"mode", 0}, {"material", 0}},
                                          {{"attributes", {{"POSITION", strip_pos}}}, {"mode", 3}, {"material", 0}}};
        write("strip_fan_points_lines.gltf", doc);
    }

    // Placement: a box centred on its origin (half below the ground unless placed), and one a
    // thousand kilometres from it.
    {
        json doc = plain_box({{"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.9, 0.2, 1.0}}}}}, false);
        doc["nodes"][0]["translation"] = {0.0, -0.5, 0.0};
        write("placement_centred_on_origin.gltf", doc);
        doc["nodes"][0]["translation"] = {1.0e6, 20.0, -1.0e6};
        write("placement_far_from_origin.gltf", doc);
    }
    return 0;
}

// The sample's glTF loader (no GPU): what it reads from a document, and every way a file can
// be wrong, each refused with a message that names the file and the problem.
#include "scene/scene.h"

#include "../common/gltf_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

bool load(const nlohmann::json& document, scene::Scene* out, std::string* error) {
    const std::string text = document.dump();
    return scene::load_gltf_from_memory(reinterpret_cast<const uint8_t*>(text.data()), text.size(), false, ".",
                                        "test.gltf", out, error);
}

std::string load_error(const nlohmann::json& document) {
    scene::Scene s;
    std::string error;
    EXPECT_FALSE(load(document, &s, &error)) << document.dump().substr(0, 200);
    return error;
}

TEST(Gltf, ReadsMeshesTransformsAndMaterials) {
    nlohmann::json doc = testgltf::quad_document(-1.0, 1.0, 0.0, 2.0, 0.0, {0.5, 0.25, 0.125, 1.0});
    doc["nodes"][0]["translation"] = {1000.0, 10.0, -500.0};
    doc["nodes"][0]["scale"] = {2.0, 2.0, 2.0};
    scene::Scene s;
    std::string error;
    ASSERT_TRUE(load(doc, &s, &error)) << error;
    ASSERT_EQ(s.meshes.size(), 1u);
    const scene::Mesh& m = s.meshes[0];
    EXPECT_EQ(m.origin[0], 1000.0);
    EXPECT_EQ(m.origin[1], 10.0);
    EXPECT_EQ(m.origin[2], -500.0);
    // Vertex 2 is (1, 2, 0) scaled by 2, relative to the origin.
    EXPECT_FLOAT_EQ(m.positions[6], 2.0f);
    EXPECT_FLOAT_EQ(m.positions[7], 4.0f);
    EXPECT_EQ(m.indices.size(), 6u);
    // No NORMAL in the file: the face normal, +Z for this winding.
    EXPECT_NEAR(m.normals[2], 1.0f, 1e-6f);
    ASSERT_EQ(s.materials.size(), 2u); // the default, then the file's
    EXPECT_EQ(m.material, 1u);
    EXPECT_FLOAT_EQ(s.materials[1].base_color[1], 0.25f);
}

TEST(Gltf, TheDefaultSceneHasTerrainAMountainInTheLayerARunwayAndAnAircraft) {
    const scene::Scene s = scene::default_scene();
    ASSERT_GE(s.meshes.size(), 3u);
    float highest = 0.0f;
    for (size_t i = 1; i < s.meshes[0].positions.size(); i += 3) highest = std::max(highest, s.meshes[0].positions[i]);
    EXPECT_GT(highest, 1500.0f) << "the summit reaches into the default layer (1500-4000 m)";
    EXPECT_LT(highest, 4000.0f);
    for (const auto& m : s.meshes) EXPECT_LT(m.material, s.materials.size());
}

// A model centred on its origin (a unit cube from y = -1 to 1) placed by the host: scaled,
// its lowest point on the ground, moved.
TEST(Gltf, APlacedSceneSitsWhereTheHostPutIt) {
    nlohmann::json doc = testgltf::quad_document(-1.0, 1.0, -1.0, 1.0, 0.0); // y from -1 to 1
    scene::Scene s;
    std::string error;
    ASSERT_TRUE(load(doc, &s, &error)) << error;
    scene::place_scene(&s, 10.0, true, {100.0, 5.0, -20.0});
    double lo = 1e30, hi = -1e30, x_lo = 1e30;
    for (const scene::Mesh& m : s.meshes)
        for (size_t i = 0; i < m.positions.size(); i += 3) {
            lo = std::min(lo, m.origin[1] + m.positions[i + 1]);
            hi = std::max(hi, m.origin[1] + m.positions[i + 1]);
            x_lo = std::min(x_lo, m.origin[0] + m.positions[i]);
        }
    EXPECT_NEAR(lo, 5.0, 1e-4) << "on the ground (0), then 5 m up";
    EXPECT_NEAR(hi, 25.0, 1e-4) << "20 m tall after scaling by 10";
    EXPECT_NEAR(x_lo, 90.0, 1e-4);
}

TEST(Gltf, BrokenFilesAreRefusedWithTheirProblem) {
    const nlohmann::json good = testgltf::quad_document(-1.0, 1.0, 0.0, 2.0, 0.0);
    struct Case {
        const char* what;
        nlohmann::json doc;
        const char* expect; // a word the message must contain
    };
    std::vector<Case> cases;
    auto with = [&](auto edit) {
        nlohmann::json d = good;
        edit(d);
        return d;
    };
    cases.push_back({"index past the vertices", with([](nlohmann::json& d) {
                         d["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                                                  testgltf::base64(std::vector<uint8_t>(48 + 12, 0));
                         d["buffers"][0]["byteLength"] = 60;
                         d["bufferViews"][1]["byteLength"] = 12;
                         // uint16 index 0xFFFF in the first index
                         std::vector<uint8_t> b(60, 0);
                         b[48] = 0xFF;
                         b[49] = 0xFF;
                         d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + testgltf::base64(b);
                     }),
                     "index"});
    cases.push_back({"accessor past its buffer", with([](nlohmann::json& d) { d["accessors"][0]["count"] = 1000; }),
                     "past"});
    cases.push_back({"missing external buffer", with([](nlohmann::json& d) { d["buffers"][0]["uri"] = "absent.bin"; }),
                     "absent.bin"});
    cases.push_back({"missing mesh", with([](nlohmann::json& d) { d["nodes"][0]["mesh"] = 7; }), "mesh"});
    {
        // An image no drawn material uses (a normal map the decoder cannot read: bytes that are
        // no PNG) is never decoded: the file loads.
        nlohmann::json d = good;
        d["images"] = {{{"uri", "data:image/png;base64," + testgltf::base64(std::vector<uint8_t>(64, 0x5A))}}};
        d["textures"] = {{{"source", 0}}};
        d["materials"][0]["normalTexture"] = {{"index", 0}};
        scene::Scene unused;
        std::string why;
        EXPECT_TRUE(load(d, &unused, &why)) << why;
    }
    cases.push_back({"missing image file", with([](nlohmann::json& d) {
                         d["images"] = {{{"uri", "absent.png"}}};
                         d["textures"] = {{{"source", 0}}};
                         d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
                     }),
                     "image file 'absent.png' is missing"});
    cases.push_back({"node cycle", with([](nlohmann::json& d) { d["nodes"][0]["children"] = {0}; }), "deeper"});
    cases.push_back({"texture without image", with([](nlohmann::json& d) {
                         d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 3}};
                     }),
                     "texture"});
    cases.push_back({"lines only", with([](nlohmann::json& d) { d["meshes"][0]["primitives"][0]["mode"] = 1; }),
                     "no triangles"});
    cases.push_back({"an undefined mode", with([](nlohmann::json& d) { d["meshes"][0]["primitives"][0]["mode"] = 9; }),
                     "mode"});
    cases.push_back({"positions as integers", with([](nlohmann::json& d) { d["accessors"][0]["componentType"] = 5123; }),
                     "POSITION"});
    cases.push_back({"non-finite transform", with([](nlohmann::json& d) {
                         d["nodes"][0]["matrix"] = {1e308, 0, 0, 0, 0, 1e308, 0, 0, 0, 0, 1e308, 0, 1e308, 0, 0, 1};
                         d["nodes"][0]["children"] = nlohmann::json::array();
                     }),
                     ""});
    for (const Case& c : cases) {
        const std::string error = load_error(c.doc);
        std::printf("%s: %s\n", c.what, error.c_str());
        EXPECT_NE(error.find("test.gltf"), std::string::npos) << c.what << ": " << error;
        EXPECT_NE(error.find(c.expect), std::string::npos) << c.what << ": " << error;
    }
    // Strips and fans become the same two triangles as the list (the quad 0 1 2 3), windings
    // kept; a points primitive beside them is skipped, not fatal.
    for (const auto& [mode, order] : {std::pair<int, std::vector<uint16_t>>{5, {1, 2, 0, 3}},
                                      std::pair<int, std::vector<uint16_t>>{6, {0, 1, 2, 3}}}) {
        const nlohmann::json list = testgltf::quad_document(-1.0, 1.0, 0.0, 2.0, 0.0);
        nlohmann::json d = testgltf::mesh_document(
            {-1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f, 2.0f, 0.0f, -1.0f, 2.0f, 0.0f}, order);
        d["meshes"][0]["primitives"][0]["mode"] = mode;
        nlohmann::json points = d["meshes"][0]["primitives"][0];
        points["mode"] = 0;
        d["meshes"][0]["primitives"].push_back(points);
        scene::Scene strip, reference;
        std::string why;
        ASSERT_TRUE(load(d, &strip, &why)) << why;
        ASSERT_TRUE(load(list, &reference, &why)) << why;
        ASSERT_EQ(strip.meshes.size(), 1u) << "the points are skipped";
        ASSERT_EQ(strip.meshes[0].indices.size(), 6u);
        // Same triangles (as sets of vertex positions) and the same facing (normal sign).
        auto area_z = [](const scene::Mesh& m, size_t t) {
            const float* p = m.positions.data();
            const uint32_t a = m.indices[t * 3], b = m.indices[t * 3 + 1], c = m.indices[t * 3 + 2];
            const float ux = p[b * 3] - p[a * 3], uy = p[b * 3 + 1] - p[a * 3 + 1];
            const float vx = p[c * 3] - p[a * 3], vy = p[c * 3 + 1] - p[a * 3 + 1];
            return ux * vy - uy * vx;
        };
        for (size_t t = 0; t < 2; ++t)
            EXPECT_GT(area_z(strip.meshes[0], t) * area_z(reference.meshes[0], 0), 0.0f)
                << "mode " << mode << " triangle " << t;
    }
    // A required extension the loader does not implement is refused by name (KTX2 images,
    // instancing, other material models), even beside those it implements; optional ones are
    // ignored and the file loads.
    for (const char* extension : {"KHR_texture_basisu", "EXT_mesh_gpu_instancing",
                                  "KHR_materials_pbrSpecularGlossiness", "KHR_meshopt_compression"}) {
        nlohmann::json d = good;
        d["extensionsUsed"] = {extension, "KHR_mesh_quantization"};
        d["extensionsRequired"] = {"KHR_mesh_quantization", extension, "KHR_texture_transform"};
        const std::string refused = load_error(d);
        EXPECT_NE(refused.find(std::string("extension(s) ") + extension + ","), std::string::npos) << refused;
        EXPECT_EQ(refused.find("KHR_mesh_quantization,"), std::string::npos) << "implemented: " << refused;
        EXPECT_NE(refused.find("test.gltf"), std::string::npos) << refused;
        EXPECT_NE(refused.find("requires"), std::string::npos) << refused;
    }
    {
        nlohmann::json d = good;
        d["extensionsUsed"] = {"KHR_mesh_quantization", "KHR_texture_transform", "EXT_meshopt_compression",
                               "KHR_draco_mesh_compression", "EXT_texture_webp"};
        d["extensionsRequired"] = d["extensionsUsed"];
        scene::Scene implemented;
        std::string why;
        EXPECT_TRUE(load(d, &implemented, &why)) << why;
    }
    {
        nlohmann::json d = good;
        d["extensionsUsed"] = {"KHR_materials_emissive_strength"};
        scene::Scene optional;
        std::string why;
        EXPECT_TRUE(load(d, &optional, &why)) << why;
        EXPECT_FALSE(optional.meshes.empty());
    }
    // Not JSON at all, truncated, a .glb header with nothing behind it, a missing file.
    scene::Scene s;
    std::string error;
    const std::string text = good.dump();
    EXPECT_FALSE(scene::load_gltf_from_memory(reinterpret_cast<const uint8_t*>(text.data()), text.size() / 2, false,
                                              ".", "half.gltf", &s, &error));
    EXPECT_NE(error.find("half.gltf"), std::string::npos) << error;
    const uint8_t glb[12] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 200, 0, 0, 0};
    EXPECT_FALSE(scene::load_gltf_from_memory(glb, sizeof glb, true, ".", "short.glb", &s, &error));
    EXPECT_NE(error.find("short.glb"), std::string::npos) << error;
    EXPECT_FALSE(scene::load_gltf("/nonexistent/scene.glb", &s, &error));
    EXPECT_NE(error.find("/nonexistent/scene.glb"), std::string::npos) << error;
}

// Component types (glTF 2.0 3.6.2.2).
constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

scene::Mesh load_one_mesh(const nlohmann::json& doc) {
    scene::Scene s;
    std::string error;
    EXPECT_TRUE(load(doc, &s, &error)) << error;
    if (s.meshes.size() != 1) {
        ADD_FAILURE() << "expected one mesh, got " << s.meshes.size();
        return {};
    }
    return s.meshes[0];
}

// KHR_mesh_quantization: 8- and 16-bit POSITION, NORMAL and TEXCOORD_0, each component
// dequantized as glTF says (normalized: c / 127 clamped to -1, c / 255, c / 32767, c / 65535;
// otherwise the integer itself, which the node's transform scales).
TEST(Gltf, QuantizedAttributesAreDequantized) {
    struct Case {
        int component;
        bool normalized;
        std::vector<int> values; // 3 vertices x 3 components
        double divisor;          // the normalization (1: not normalized)
    };
    const std::vector<Case> cases = {
        {kByte, true, {-128, 0, 0, 127, 0, 0, 0, 64, -64}, 127.0},
        {kByte, false, {-128, 0, 0, 127, 0, 0, 0, 64, -64}, 1.0},
        {kUByte, true, {0, 0, 0, 255, 0, 0, 0, 128, 17}, 255.0},
        {kUByte, false, {0, 0, 0, 255, 0, 0, 0, 128, 17}, 1.0},
        {kShort, true, {-32768, 0, 0, 32767, 0, 0, 0, 1000, -1000}, 32767.0},
        {kShort, false, {-32768, 0, 0, 32767, 0, 0, 0, 1000, -1000}, 1.0},
        {kUShort, true, {0, 0, 0, 65535, 0, 0, 0, 40000, 3}, 65535.0},
        {kUShort, false, {0, 0, 0, 65535, 0, 0, 0, 40000, 3}, 1.0},
    };
    for (const Case& c : cases) {
        testgltf::Builder b;
        const bool bytes = c.component == kByte || c.component == kUByte;
        std::vector<uint8_t> data;
        if (c.component == kByte) data = testgltf::strided(std::vector<int8_t>(c.values.begin(), c.values.end()), 3, 4);
        if (c.component == kUByte) data = testgltf::strided(std::vector<uint8_t>(c.values.begin(), c.values.end()), 3, 4);
        if (c.component == kShort) data = testgltf::strided(std::vector<int16_t>(c.values.begin(), c.values.end()), 3, 8);
        if (c.component == kUShort) data = testgltf::strided(std::vector<uint16_t>(c.values.begin(), c.values.end()), 3, 8);
        const int pos = b.accessor(b.view(data, bytes ? 4 : 8), c.component, 3, "VEC3", c.normalized);
        nlohmann::json doc = b.document({{"POSITION", pos}}, -1, {{"pbrMetallicRoughness", nlohmann::json::object()}},
                                        {{"scale", {0.5, 0.5, 0.5}}});
        doc["extensionsUsed"] = {"KHR_mesh_quantization"};
        doc["extensionsRequired"] = {"KHR_mesh_quantization"};
        const scene::Mesh m = load_one_mesh(doc);
        ASSERT_EQ(m.positions.size(), 9u) << c.component;
        for (size_t i = 0; i < 9; ++i) {
            const double expect = 0.5 * (c.normalized ? std::max(c.values[i] / c.divisor, -1.0) : c.values[i]);
            EXPECT_NEAR(m.positions[i], expect, 1e-6 * std::max(1.0, std::fabs(expect)))
                << "component type " << c.component << (c.normalized ? " normalized" : "") << ", value " << i;
        }
        // Without the extension declared, the same file is refused, naming it.
        doc.erase("extensionsUsed");
        doc.erase("extensionsRequired");
        const std::string refused = load_error(doc);
        EXPECT_NE(refused.find("POSITION accessor"), std::string::npos) << refused;
        EXPECT_NE(refused.find("needs KHR_mesh_quantization"), std::string::npos) << refused;
    }
    // Normals: normalized BYTE and SHORT, renormalized after the normal matrix; uvs: SHORT
    // (as their value) and the core UNSIGNED_BYTE normalized.
    testgltf::Builder b;
    const int pos = b.accessor(b.view_of(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}), kFloat, 3, "VEC3");
    const int nb = b.accessor(b.view(testgltf::strided(std::vector<int8_t>{127, 127, 0, 0, -127, 0, 0, 0, 64}, 3, 4), 4),
                              kByte, 3, "VEC3", true);
    const int ns = b.accessor(b.view(testgltf::strided(std::vector<int16_t>{0, 0, -32767, 3000, 0, 0, 0, 0, 1}, 3, 8), 8),
                              kShort, 3, "VEC3", true);
    const int ts = b.accessor(b.view_of(std::vector<int16_t>{-5, 7, 300, 0, 0, -32768}), kShort, 3, "VEC2");
    const int tb = b.accessor(b.view_of(std::vector<uint8_t>{0, 255, 51, 102, 255, 0, 0, 0}), kUByte, 3, "VEC2", true);
    nlohmann::json doc = b.document({{"POSITION", pos}, {"NORMAL", nb}, {"TEXCOORD_0", ts}});
    doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    scene::Mesh m = load_one_mesh(doc);
    ASSERT_EQ(m.normals.size(), 9u);
    const float r = float(std::sqrt(0.5));
    const std::vector<float> normals_b = {r, r, 0, 0, -1, 0, 0, 0, 1};
    for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(m.normals[i], normals_b[i], 1e-6f) << i;
    const std::vector<float> uvs_s = {-5, 7, 300, 0, 0, -32768};
    for (size_t i = 0; i < 6; ++i) EXPECT_EQ(m.uvs[i], uvs_s[i]) << i;
    doc["meshes"][0]["primitives"][0]["attributes"] = {{"POSITION", pos}, {"NORMAL", ns}, {"TEXCOORD_0", tb}};
    m = load_one_mesh(doc);
    const std::vector<float> normals_s = {0, 0, -1, 1, 0, 0, 0, 0, 1};
    for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(m.normals[i], normals_s[i], 1e-6f) << i;
    const std::vector<float> uvs_b = {0, 1, 0.2f, 0.4f, 1, 0};
    for (size_t i = 0; i < 6; ++i) EXPECT_NEAR(m.uvs[i], uvs_b[i], 1e-7f) << i;
    // UNSIGNED_BYTE normalized uvs are core glTF: no extension needed. Normals of a type the
    // extension does not allow (unsigned, or not normalized) are refused even with it.
    doc.erase("extensionsUsed");
    doc.erase("extensionsRequired");
    doc["meshes"][0]["primitives"][0]["attributes"] = {{"POSITION", pos}, {"TEXCOORD_0", tb}};
    EXPECT_NEAR(load_one_mesh(doc).uvs[1], 1.0f, 1e-7f);
    doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    doc["accessors"][size_t(nb)]["normalized"] = false;
    doc["meshes"][0]["primitives"][0]["attributes"] = {{"POSITION", pos}, {"NORMAL", nb}};
    std::string refused = load_error(doc);
    EXPECT_NE(refused.find("NORMAL accessor has an unsupported component type (BYTE)"), std::string::npos) << refused;
    doc["accessors"][size_t(nb)]["componentType"] = kUByte;
    doc["accessors"][size_t(nb)]["normalized"] = true;
    refused = load_error(doc);
    EXPECT_NE(refused.find("NORMAL accessor has an unsupported component type (normalized UNSIGNED_BYTE)"),
              std::string::npos)
        << refused;
}

// Sparse accessors: the substitution applies over the buffer view's values, or over zeros
// when the accessor has no view, for every attribute and for the indices.
TEST(Gltf, SparseAccessorsSubstituteTheirValues) {
    testgltf::Builder b;
    const std::vector<float> quad = {-1, 0, 0, 1, 0, 0, 1, 2, 0, -1, 2, 0};
    const int pos = b.accessor(b.view_of(quad), kFloat, 4, "VEC3");
    b.sparse(pos, std::vector<uint8_t>{2}, kUByte, std::vector<float>{5, 6, 7});
    const int idx = b.accessor(b.view_of(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), kUShort, 6, "SCALAR");
    b.sparse(idx, std::vector<uint32_t>{1, 5}, kUInt, std::vector<uint16_t>{3, 1});
    // No view: zeros but for vertices 1 and 3.
    const int nrm = b.accessor(-1, kFloat, 4, "VEC3");
    b.sparse(nrm, std::vector<uint16_t>{1, 3}, kUShort, std::vector<float>{0, 0, 2, 0, -3, 0});
    const int uv = b.accessor(-1, kFloat, 4, "VEC2");
    b.sparse(uv, std::vector<uint16_t>{0}, kUShort, std::vector<float>{0.25f, 0.75f});
    const int col = b.accessor(b.view_of(std::vector<uint8_t>(12, 255)), kUByte, 4, "VEC3", true);
    b.sparse(col, std::vector<uint8_t>{3}, kUByte, std::vector<uint8_t>{0, 51, 255, 0});
    nlohmann::json doc = b.document({{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}, {"COLOR_0", col}}, idx);
    const scene::Mesh m = load_one_mesh(doc);
    ASSERT_EQ(m.positions.size(), 12u);
    const std::vector<float> positions = {-1, 0, 0, 1, 0, 0, 5, 6, 7, -1, 2, 0};
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(m.positions[i], positions[i]) << "position " << i;
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 3, 2, 0, 2, 1}));
    // Normals 1 and 3 from the substitution (normalized); 0 and 2 were zeros: computed.
    EXPECT_NEAR(m.normals[1 * 3 + 2], 1.0f, 1e-6f);
    EXPECT_NEAR(m.normals[3 * 3 + 1], -1.0f, 1e-6f);
    EXPECT_EQ(m.uvs, (std::vector<float>{0.25f, 0.75f, 0, 0, 0, 0, 0, 0}));
    ASSERT_EQ(m.colors.size(), 16u);
    EXPECT_EQ(m.colors[0], 1.0f);
    EXPECT_EQ(m.colors[3 * 4 + 0], 0.0f);
    EXPECT_NEAR(m.colors[3 * 4 + 1], 0.2f, 1e-7f);
    EXPECT_EQ(m.colors[3 * 4 + 2], 1.0f);
    EXPECT_EQ(m.colors[3 * 4 + 3], 1.0f) << "RGB colours are opaque";

    // A quantized accessor's substitution is dequantized like its view's values.
    {
        testgltf::Builder q;
        const int p = q.accessor(q.view(testgltf::strided(std::vector<int16_t>{0, 0, 0, 100, 0, 0, 0, 100, 0}, 3, 8), 8),
                                 kShort, 3, "VEC3", true);
        q.sparse(p, std::vector<uint8_t>{1}, kUByte, std::vector<int16_t>{32767, -32767, 0});
        nlohmann::json d = q.document({{"POSITION", p}});
        d["extensionsUsed"] = {"KHR_mesh_quantization"};
        d["extensionsRequired"] = {"KHR_mesh_quantization"};
        const scene::Mesh qm = load_one_mesh(d);
        ASSERT_EQ(qm.positions.size(), 9u);
        EXPECT_EQ(qm.positions[3], 1.0f);
        EXPECT_EQ(qm.positions[4], -1.0f);
        EXPECT_NEAR(qm.positions[7], 100.0f / 32767.0f, 1e-9f);
    }
    // Broken substitutions are refused, naming the accessor and the problem.
    auto broken = [&](auto edit, const char* expect) {
        nlohmann::json d = doc;
        edit(d);
        const std::string e = load_error(d);
        EXPECT_NE(e.find(expect), std::string::npos) << e;
        EXPECT_NE(e.find("test.gltf"), std::string::npos) << e;
    };
    broken([&](nlohmann::json& d) { d["accessors"][size_t(pos)]["sparse"]["count"] = 5; },
           "POSITION accessor's sparse count (5) is not 1 to its count");
    broken(
        [&](nlohmann::json& d) {
            const int view = d["accessors"][size_t(pos)]["sparse"]["indices"]["bufferView"];
            d["bufferViews"][size_t(view)]["byteLength"] = 0;
        },
        "POSITION accessor's sparse indices reaches past its buffer");
    broken([&](nlohmann::json& d) { d["accessors"][size_t(idx)]["sparse"]["indices"]["componentType"] = kShort; },
           "indices accessor's sparse indices are not unsigned integers");
    broken([&](nlohmann::json& d) { d["accessors"][size_t(uv)]["sparse"]["values"]["bufferView"] = 99; },
           "TEXCOORD_0 accessor's sparse values names a missing buffer view");
    {
        // Sparse index 4 of a 4-vertex accessor.
        testgltf::Builder q;
        const int p = q.accessor(q.view_of(quad), kFloat, 4, "VEC3");
        q.sparse(p, std::vector<uint8_t>{4}, kUByte, std::vector<float>{5, 6, 7});
        const std::string e = load_error(q.document({{"POSITION", p}}));
        EXPECT_NE(e.find("POSITION accessor's sparse index 4 is past its count"), std::string::npos) << e;
    }
    // Indices without a buffer view: tinygltf itself refuses them (before the loader sees
    // the sparse substitution); the message names the file.
    broken([&](nlohmann::json& d) { d["accessors"][size_t(idx)].erase("bufferView"); }, "bufferView");
}

// The loader keeps the uv set the base colour texture reads: TEXCOORD_1 for texCoord 1.
TEST(Gltf, TheBaseColourTextureReadsItsTexCoordSet) {
    testgltf::Builder b;
    const int pos = b.accessor(b.view_of(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}), kFloat, 3, "VEC3");
    const int uv0 = b.accessor(b.view_of(std::vector<float>{0, 0, 1, 0, 0, 1}), kFloat, 3, "VEC2");
    const int uv1 = b.accessor(b.view_of(std::vector<float>{0.5f, 0.5f, 0.75f, 0.5f, 0.5f, 0.25f}), kFloat, 3, "VEC2");
    const nlohmann::json textured = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}};
    nlohmann::json doc = b.document({{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}, -1, textured);
    doc["images"] = {{{"uri", testgltf::png_data_uri()}}};
    doc["textures"] = {{{"source", 0}}};
    scene::Scene s;
    std::string error;
    ASSERT_TRUE(load(doc, &s, &error)) << error;
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].rgba[0], 255);
    EXPECT_EQ(s.textures[0].rgba[1], 0);
    EXPECT_EQ(s.meshes[0].uvs, (std::vector<float>{0.5f, 0.5f, 0.75f, 0.5f, 0.5f, 0.25f}));
    // texCoord 0 (the default): TEXCOORD_0.
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].erase("texCoord");
    EXPECT_EQ(load_one_mesh(doc).uvs, (std::vector<float>{0, 0, 1, 0, 0, 1}));
    // A set the primitive does not have leaves the uvs at zero; a broken one is refused by name.
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 2;
    EXPECT_EQ(load_one_mesh(doc).uvs, std::vector<float>(6, 0.0f));
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1;
    doc["accessors"][size_t(uv1)]["count"] = 2;
    EXPECT_NE(load_error(doc).find("TEXCOORD_1 and POSITION counts differ"), std::string::npos);
}

// KHR_texture_transform on the base colour texture, baked into the uvs per primitive:
// translation * rotation * scale, with the texCoord override.
TEST(Gltf, TextureTransformIsBakedIntoTheUvs) {
    testgltf::Builder b;
    const int pos = b.accessor(b.view_of(std::vector<float>{-1, 0, 0, 1, 0, 0, 1, 2, 0, -1, 2, 0}), kFloat, 4, "VEC3");
    const int uv0 = b.accessor(b.view_of(std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}), kFloat, 4, "VEC2");
    // A quantized set: 0..1000 as UNSIGNED_SHORT, dequantized by the transform's scale.
    const int uv1 = b.accessor(b.view_of(std::vector<uint16_t>{0, 0, 1000, 0, 1000, 1000, 0, 1000}), kUShort, 4, "VEC2");
    // The extension's own example: offset (0, 1), rotation pi/2, scale 0.5 uses the lower
    // left quadrant of the image, rotated.
    nlohmann::json transform = {{"offset", {0.0, 1.0}}, {"rotation", 1.57079632679}, {"scale", {0.5, 0.5}}};
    nlohmann::json material = {
        {"pbrMetallicRoughness",
         {{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}}}}};
    nlohmann::json doc = b.document({{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}, -1, material);
    doc["images"] = {{{"uri", testgltf::png_data_uri()}}};
    doc["textures"] = {{{"source", 0}}};
    doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_mesh_quantization"};
    doc["extensionsRequired"] = {"KHR_texture_transform", "KHR_mesh_quantization"};
    scene::Mesh m = load_one_mesh(doc);
    const std::vector<float> expect = {0, 1, 0, 0.5f, 0.5f, 0.5f, 0.5f, 1};
    ASSERT_EQ(m.uvs.size(), 8u);
    for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(m.uvs[i], expect[i], 1e-6f) << "uv " << i;
    // The override picks TEXCOORD_1 (textureInfo.texCoord stays 0); scale 1/1000 dequantizes it,
    // then the offset moves it.
    auto& ext = doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"];
    ext = {{"texCoord", 1}, {"scale", {0.001, 0.002}}, {"offset", {0.25, -1.0}}};
    m = load_one_mesh(doc);
    const std::vector<float> expect1 = {0.25f, -1, 1.25f, -1, 1.25f, 1, 0.25f, 1};
    for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(m.uvs[i], expect1[i], 1e-6f) << "uv " << i;
    // Malformed transforms are refused by name.
    ext = {{"offset", {0.0}}};
    EXPECT_NE(load_error(doc).find("KHR_texture_transform's offset is not two numbers"), std::string::npos);
    ext = {{"rotation", "half"}};
    EXPECT_NE(load_error(doc).find("KHR_texture_transform's rotation is not a number"), std::string::npos);
    ext = {{"texCoord", -1}};
    EXPECT_NE(load_error(doc).find("KHR_texture_transform's texCoord"), std::string::npos);
}

// COLOR_0 (RGB or RGBA; float, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT) is kept per
// vertex as linear RGBA for the renderer to multiply into the base colour; without it the
// mesh has no colours (white).
TEST(Gltf, VertexColoursAreReadAsLinearRgba) {
    testgltf::Builder b;
    const int pos = b.accessor(b.view_of(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}), kFloat, 3, "VEC3");
    const int f3 = b.accessor(b.view_of(std::vector<float>{1, 0.5f, 0.25f, 0, 0, 0, 2, 1, 0}), kFloat, 3, "VEC3");
    const int b4 = b.accessor(b.view_of(std::vector<uint8_t>{255, 128, 0, 51, 0, 0, 0, 0, 255, 255, 255, 255}), kUByte,
                              3, "VEC4", true);
    const int s3 = b.accessor(b.view(testgltf::strided(std::vector<uint16_t>{65535, 0, 13107, 0, 0, 0, 0, 0, 0}, 3, 8), 8),
                              kUShort, 3, "VEC3", true);
    nlohmann::json doc = b.document({{"POSITION", pos}, {"COLOR_0", f3}});
    EXPECT_EQ(load_one_mesh(doc).colors, (std::vector<float>{1, 0.5f, 0.25f, 1, 0, 0, 0, 1, 2, 1, 0, 1}));
    doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = b4;
    scene::Mesh m = load_one_mesh(doc);
    ASSERT_EQ(m.colors.size(), 12u);
    EXPECT_EQ(m.colors[0], 1.0f);
    EXPECT_NEAR(m.colors[1], 128.0f / 255.0f, 1e-7f);
    EXPECT_NEAR(m.colors[3], 0.2f, 1e-7f);
    EXPECT_EQ(m.colors[11], 1.0f);
    doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = s3;
    m = load_one_mesh(doc);
    ASSERT_EQ(m.colors.size(), 12u);
    EXPECT_EQ(m.colors[0], 1.0f);
    EXPECT_NEAR(m.colors[2], 0.2f, 1e-7f);
    EXPECT_EQ(m.colors[3], 1.0f);
    doc["meshes"][0]["primitives"][0]["attributes"].erase("COLOR_0");
    EXPECT_TRUE(load_one_mesh(doc).colors.empty());
    // Not a colour type: refused by name.
    doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = b4;
    doc["accessors"][size_t(b4)]["componentType"] = kByte;
    std::string e = load_error(doc);
    EXPECT_NE(e.find("COLOR_0 accessor has an unsupported component type (normalized BYTE)"), std::string::npos) << e;
    doc["accessors"][size_t(b4)]["componentType"] = kUByte;
    doc["accessors"][size_t(b4)]["type"] = "VEC2";
    e = load_error(doc);
    EXPECT_NE(e.find("COLOR_0 accessor is not VEC3 or VEC4"), std::string::npos) << e;
}

} // namespace

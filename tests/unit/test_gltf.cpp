// The sample's glTF loader (no GPU): what it reads from a document, and every way a file can
// be wrong, each refused with a message that names the file and the problem.
#include "scene/scene.h"

#include "../common/gltf_writer.h"

#include <gtest/gtest.h>

#include <cmath>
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
    // A required extension the loader does not implement is refused by name (compressed and
    // quantised geometry among them); optional ones are ignored and the file loads.
    for (const char* extension : {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization"}) {
        nlohmann::json d = good;
        d["extensionsUsed"] = {extension};
        d["extensionsRequired"] = {extension};
        const std::string refused = load_error(d);
        EXPECT_NE(refused.find(extension), std::string::npos) << refused;
        EXPECT_NE(refused.find("test.gltf"), std::string::npos) << refused;
        EXPECT_NE(refused.find("requires"), std::string::npos) << refused;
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

} // namespace

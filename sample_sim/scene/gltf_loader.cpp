// glTF 2.0 into scene::Scene, through tinygltf (Debian's libtinygltf, linked as
// TinyGLTF::TinyGLTF). tinygltf parses and decodes; everything it leaves to the caller is
// checked here before it is used: accessor types and bounds, index ranges, node cycles,
// image sizes, and the scene's total size.
#include "scene.h"

#include "gltf_compressed.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <fstream>
#include <map>

namespace scene {
namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// Files at least this large print progress lines and a closing note (time, peak memory).
constexpr size_t kProgressBytes = size_t(32) << 20;

// The image a texture draws: its EXT_texture_webp source when it has one (the loader
// decodes WebP), else its core source (which may be another extension's fallback). -1 when
// it names none.
int64_t texture_source(const nlohmann::json& texture) {
    auto index = [](const nlohmann::json& object, const char* key) -> int64_t {
        if (!object.is_object()) return -1;
        const auto it = object.find(key);
        if (it == object.end() || !it->is_number_unsigned()) return -1;
        return int64_t(std::min<uint64_t>(it->get<uint64_t>(), uint64_t(1) << 30));
    };
    if (texture.is_object()) {
        const auto ext = texture.find("extensions");
        if (ext != texture.end() && ext->is_object()) {
            const auto webp = ext->find("EXT_texture_webp");
            if (webp != ext->end() && index(*webp, "source") >= 0) return index(*webp, "source");
        }
    }
    return index(texture, "source");
}

int texture_source(const tinygltf::Texture& texture) {
    const auto webp = texture.extensions.find("EXT_texture_webp");
    if (webp != texture.extensions.end() && webp->second.IsObject() && webp->second.Has("source") &&
        webp->second.Get("source").IsInt() && webp->second.Get("source").GetNumberAsInt() >= 0)
        return webp->second.Get("source").GetNumberAsInt();
    return texture.source;
}

// What the image callback did: the images it decodes (those the drawn materials use) and why
// any of them could not be decoded.
struct ImageLoads {
    std::vector<bool> used;
    std::map<int, std::string> failures;
    const tinygltf::Model* model = nullptr; // the one being read (its buffers and views are)
};

// Where a big file's load stands: progress lines on stderr, and the closing note.
struct Progress {
    bool on = false;
    std::string name;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    static double peak_mib() {
        rusage usage{};
        getrusage(RUSAGE_SELF, &usage);
        return double(usage.ru_maxrss) / 1024.0; // Linux: KiB
    }
    void line(const std::string& what) const {
        if (on) std::fprintf(stderr, "%s: %s (%.1f s, peak memory %.0f MiB)\n", name.c_str(), what.c_str(), seconds(), peak_mib());
    }
};

class Loader {
  public:
    Loader(const tinygltf::Model& model, const std::string& name, const std::string& base_dir,
           const ImageLoads& images, const Progress& progress, Scene* out)
        : m_(model), name_(name), base_dir_(base_dir), images_(images), progress_(progress), out_(*out) {}

    bool run(std::string* error) {
        error_ = error;
        out_ = Scene{};
        out_.materials.push_back(Material{}); // 0: glTF's default material
        uv_sources_.assign(1, UvSource{});
        for (const std::string& e : m_.extensionsUsed) quantization_ |= e == "KHR_mesh_quantization";
        for (const std::string& e : m_.extensionsRequired) quantization_ |= e == "KHR_mesh_quantization";
        for (const tinygltf::Material& material : m_.materials) {
            Material mat;
            const auto& factor = material.pbrMetallicRoughness.baseColorFactor;
            if (factor.size() == 4)
                for (int i = 0; i < 4; ++i) mat.base_color[size_t(i)] = float(factor[size_t(i)]);
            for (float c : mat.base_color)
                if (!std::isfinite(c)) return fail("a material's baseColorFactor is not finite");
            const int texture = material.pbrMetallicRoughness.baseColorTexture.index;
            UvSource uv;
            if (texture >= 0) {
                if (!uv_source(material.pbrMetallicRoughness.baseColorTexture, &uv)) return false;
                int image = -1;
                if (size_t(texture) >= m_.textures.size() || (image = texture_source(m_.textures[size_t(texture)])) < 0 ||
                    size_t(image) >= m_.images.size())
                    return fail("a material names texture " + std::to_string(texture) + ", which has no image");
                if (!load_image(m_.images[size_t(image)], image, &mat.texture)) return false;
            }
            out_.materials.push_back(mat);
            uv_sources_.push_back(uv);
        }
        std::vector<int> roots;
        if (!m_.scenes.empty()) {
            const int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
            if (size_t(s) >= m_.scenes.size()) return fail("the default scene does not exist");
            roots = m_.scenes[size_t(s)].nodes;
        } else {
            std::vector<bool> is_child(m_.nodes.size(), false);
            for (const auto& node : m_.nodes)
                for (int c : node.children)
                    if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = true;
            for (size_t i = 0; i < m_.nodes.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
        }
        for (const auto& mesh : m_.meshes) primitives_total_ += mesh.primitives.size();
        for (int root : roots)
            if (!visit(root, glm::dmat4(1.0), 0)) return false;
        if (skipped_primitives_)
            std::fprintf(stderr, "%s: skipped %zu point or line primitive(s): only triangles are drawn\n",
                         name_.c_str(), skipped_primitives_);
        if (out_.meshes.empty()) return fail("no triangles to draw");
        return true;
    }

  private:
    bool fail(const std::string& message) {
        *error_ = name_ + ": " + message;
        return false;
    }

    bool load_image(const tinygltf::Image& image, int image_index, int* index) {
        // tinygltf leaves an image it could not read empty: say whether its file is missing.
        if (image.image.empty()) {
            const std::string what = !image.uri.empty()    ? "'" + image.uri.substr(0, 200) + "'"
                                     : !image.name.empty() ? "'" + image.name + "'"
                                                           : std::to_string(image_index);
            const bool external = !image.uri.empty() && image.uri.compare(0, 5, "data:") != 0;
            if (external && !std::ifstream(base_dir_ + "/" + image.uri))
                return fail("image file " + what + " is missing");
            const auto why = images_.failures.find(image_index);
            return fail("image " + what + " could not be decoded (" +
                        (why != images_.failures.end() ? why->second + "; " : std::string()) +
                        "PNG, JPEG and WebP images are read)");
        }
        if (image.bits != 8 || image.component < 1 || image.component > 4)
            return fail("image '" + image.name + "' is not 8-bit with 1-4 channels");
        if (image.width <= 0 || image.height <= 0 || uint32_t(image.width) > kMaxTextureSize ||
            uint32_t(image.height) > kMaxTextureSize)
            return fail("image '" + image.name + "' is " + std::to_string(image.width) + "x" +
                        std::to_string(image.height) + " (at most " + std::to_string(kMaxTextureSize) + " a side)");
        const size_t texels = size_t(image.width) * size_t(image.height);
        if (image.image.size() != texels * size_t(image.component)) return fail("image '" + image.name + "' has no pixels");
        Texture t;
        t.width = uint32_t(image.width);
        t.height = uint32_t(image.height);
        t.rgba.resize(texels * 4);
        for (size_t i = 0; i < texels; ++i) {
            const uint8_t* p = &image.image[i * size_t(image.component)];
            const uint8_t grey = p[0];
            t.rgba[i * 4 + 0] = grey;
            t.rgba[i * 4 + 1] = image.component >= 3 ? p[1] : grey;
            t.rgba[i * 4 + 2] = image.component >= 3 ? p[2] : grey;
            t.rgba[i * 4 + 3] = image.component == 4 ? p[3] : image.component == 2 ? p[1] : 255;
        }
        *index = int(out_.textures.size());
        out_.textures.push_back(std::move(t));
        return true;
    }

    static glm::dmat4 local_transform(const tinygltf::Node& node) {
        if (node.matrix.size() == 16) {
            glm::dmat4 m;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(c * 4 + r)];
            return m;
        }
        glm::dmat4 t(1.0), r(1.0), s(1.0);
        if (node.translation.size() == 3) t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
        if (node.rotation.size() == 4)
            r = glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
        if (node.scale.size() == 3) {
            s[0][0] = node.scale[0];
            s[1][1] = node.scale[1];
            s[2][2] = node.scale[2];
        }
        return t * r * s;
    }

    bool visit(int index, const glm::dmat4& parent, int depth) {
        if (index < 0 || size_t(index) >= m_.nodes.size()) return fail("node " + std::to_string(index) + " does not exist");
        if (depth > kMaxNodeDepth)
            return fail("nodes nest deeper than " + std::to_string(kMaxNodeDepth) + " (a cycle?)");
        const tinygltf::Node& node = m_.nodes[size_t(index)];
        const glm::dmat4 world = parent * local_transform(node);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!std::isfinite(world[c][r])) return fail("node " + std::to_string(index) + "'s transform is not finite");
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= m_.meshes.size()) return fail("node " + std::to_string(index) + " names a missing mesh");
            for (const tinygltf::Primitive& p : m_.meshes[size_t(node.mesh)].primitives) {
                if (!add_primitive(p, world)) return false;
                report_progress();
            }
        }
        for (int child : node.children)
            if (!visit(child, world, depth + 1)) return false;
        return true;
    }

    // Where a primitive's uvs come from: the TEXCOORD set the base colour texture names (its
    // textureInfo.texCoord, or KHR_texture_transform's texCoord override) and that texture's
    // KHR_texture_transform as an affine map, u' = m[0] u + m[1] v + m[2], v' = m[3] u + m[4] v
    // + m[5]. The loader keeps one uv set per vertex, so the transform is baked into the uvs
    // of every mesh primitive drawn with the material (exact: a primitive has one material).
    struct UvSource {
        int set = 0;
        std::array<double, 6> m{1.0, 0.0, 0.0, 0.0, 1.0, 0.0};
    };

    bool uv_source(const tinygltf::TextureInfo& info, UvSource* out) {
        if (info.texCoord < 0) return fail("a base colour texture's texCoord is negative");
        out->set = info.texCoord;
        const auto ext = info.extensions.find("KHR_texture_transform");
        if (ext == info.extensions.end()) return true;
        const tinygltf::Value& t = ext->second;
        if (!t.IsObject()) return fail("a KHR_texture_transform is not an object");
        double offset[2] = {0.0, 0.0}, scale[2] = {1.0, 1.0}, rotation = 0.0;
        auto pair = [&](const char* key, double* v) {
            if (!t.Has(key)) return true;
            const tinygltf::Value& a = t.Get(key);
            if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber()) return false;
            v[0] = a.Get(0).GetNumberAsDouble();
            v[1] = a.Get(1).GetNumberAsDouble();
            return true;
        };
        if (!pair("offset", offset)) return fail("KHR_texture_transform's offset is not two numbers");
        if (!pair("scale", scale)) return fail("KHR_texture_transform's scale is not two numbers");
        if (t.Has("rotation")) {
            if (!t.Get("rotation").IsNumber()) return fail("KHR_texture_transform's rotation is not a number");
            rotation = t.Get("rotation").GetNumberAsDouble();
        }
        if (t.Has("texCoord")) {
            const tinygltf::Value& c = t.Get("texCoord");
            if (!c.IsInt() || c.GetNumberAsInt() < 0)
                return fail("KHR_texture_transform's texCoord is not a non-negative integer");
            out->set = c.GetNumberAsInt();
        }
        for (double v : {offset[0], offset[1], scale[0], scale[1], rotation})
            if (!std::isfinite(v)) return fail("a KHR_texture_transform value is not finite");
        // translation * rotation * scale, the rotation as the extension's reference
        // implementations apply it (u' = u cos + v sin, v' = -u sin + v cos: its example maps
        // the unit square to the lower left quadrant, rotated).
        const double c = std::cos(rotation), s = std::sin(rotation);
        out->m = {c * scale[0], s * scale[1], offset[0], -s * scale[0], c * scale[1], offset[1]};
        return true;
    }

    static const char* component_name(int component) {
        switch (component) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
        case kFloat: return "FLOAT";
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
        default: return "unknown";
        }
    }

    // Whether an attribute accessor of `name` may have these types: core glTF 2.0 (3.7.2.1),
    // widened by KHR_mesh_quantization (8- and 16-bit POSITION and TEXCOORD_n, normalized or
    // not, signed or not; normalized BYTE or SHORT NORMAL) when the file declares it. ""
    // when allowed, else the reason.
    std::string attribute_format(const std::string& name, const tinygltf::Accessor& a) const {
        const int c = a.componentType;
        const bool n = a.normalized;
        const bool byte_or_short = c == TINYGLTF_COMPONENT_TYPE_BYTE || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                   c == TINYGLTF_COMPONENT_TYPE_SHORT || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        const bool unsigned_normalized =
            n && (c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
        bool core = false, quantized = false;
        if (name == "POSITION") {
            if (a.type != TINYGLTF_TYPE_VEC3) return "is not VEC3";
            core = c == kFloat && !n;
            quantized = byte_or_short;
        } else if (name == "NORMAL") {
            if (a.type != TINYGLTF_TYPE_VEC3) return "is not VEC3";
            core = c == kFloat && !n;
            quantized = n && (c == TINYGLTF_COMPONENT_TYPE_BYTE || c == TINYGLTF_COMPONENT_TYPE_SHORT);
        } else if (name.compare(0, 9, "TEXCOORD_") == 0) {
            if (a.type != TINYGLTF_TYPE_VEC2) return "is not VEC2";
            core = (c == kFloat && !n) || unsigned_normalized;
            quantized = byte_or_short;
        } else { // COLOR_0
            if (a.type != TINYGLTF_TYPE_VEC3 && a.type != TINYGLTF_TYPE_VEC4) return "is not VEC3 or VEC4";
            core = (c == kFloat && !n) || unsigned_normalized;
        }
        if (core || (quantized && quantization_)) return "";
        const std::string format = std::string(n ? "normalized " : "") + component_name(c);
        if (quantized) return "is " + format + ", which needs KHR_mesh_quantization (the file does not declare it)";
        return "has an unsupported component type (" + format + ")";
    }

    // One component as a number: a normalized integer mapped as glTF 2.0 (3.11) says
    // (max(c / 127, -1), c / 255, max(c / 32767, -1), c / 65535), other integers as their value.
    static double component_value(const uint8_t* p, int component, bool normalized) {
        switch (component) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : double(p[0]);
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return double(v);
        }
        default: { // FLOAT (the callers allow no other type)
            float v;
            std::memcpy(&v, p, 4);
            return double(v);
        }
        }
    }

    // `count` elements of `element` bytes, `stride` apart, from `offset` in buffer view `index`:
    // their first byte, or nullptr after fail() when they do not fit in the view and its
    // buffer. Overflow-safe: nothing is added or multiplied before it is bounded.
    const uint8_t* view_bytes(int index, size_t offset, size_t count, size_t stride, size_t element,
                              const std::string& what) {
        if (index < 0 || size_t(index) >= m_.bufferViews.size()) {
            fail(what + " names a missing buffer view");
            return nullptr;
        }
        const tinygltf::BufferView& view = m_.bufferViews[size_t(index)];
        if (view.buffer < 0 || size_t(view.buffer) >= m_.buffers.size()) {
            fail(what + "'s buffer is missing");
            return nullptr;
        }
        const std::vector<unsigned char>& buffer = m_.buffers[size_t(view.buffer)].data;
        const size_t length = view.byteLength;
        if (view.byteOffset > buffer.size() || length > buffer.size() - view.byteOffset || offset > length ||
            element > length - offset || (count > 0 && count - 1 > (length - offset - element) / stride)) {
            fail(what + " reaches past its buffer");
            return nullptr;
        }
        return buffer.data() + view.byteOffset + offset;
    }

    // Accessor `index` as `count` elements of `components` numbers (out: count * components),
    // read through component_value, checked to be inside its buffer view and buffer, with the
    // accessor's sparse substitution applied on top of the view's values (or of zeros, when it
    // has no view, as glTF 2.0 3.6.2.3 says). `max_count` bounds the count before anything is
    // allocated. The caller has checked the type and component type.
    template <typename T>
    bool read_accessor(int index, const std::string& what, size_t max_count, std::vector<T>* out) {
        const tinygltf::Accessor& a = m_.accessors[size_t(index)];
        const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
        const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        if (csize <= 0 || ncomp <= 0) return fail(what + " accessor has an unknown type");
        const size_t components = size_t(ncomp), element = size_t(csize) * components;
        if (a.count == 0) return fail(what + " accessor is empty");
        if (a.count > max_count)
            return fail(what + " accessor has " + std::to_string(a.count) + " elements, more than the " +
                        std::to_string(max_count) + " the loader still accepts for this file");
        out->assign(a.count * components, T(0));
        if (a.bufferView >= 0) {
            size_t stride = element;
            if (size_t(a.bufferView) < m_.bufferViews.size() && m_.bufferViews[size_t(a.bufferView)].byteStride)
                stride = m_.bufferViews[size_t(a.bufferView)].byteStride;
            if (stride < element) return fail(what + " accessor's stride is smaller than its element");
            const uint8_t* data = view_bytes(a.bufferView, a.byteOffset, a.count, stride, element, what + " accessor");
            if (!data) return false;
            for (size_t i = 0; i < a.count; ++i)
                for (size_t c = 0; c < components; ++c)
                    (*out)[i * components + c] =
                        T(component_value(data + i * stride + c * size_t(csize), a.componentType, a.normalized));
        }
        if (!a.sparse.isSparse) return true;
        const auto& sparse = a.sparse;
        if (sparse.count <= 0 || size_t(sparse.count) > a.count)
            return fail(what + " accessor's sparse count (" + std::to_string(sparse.count) + ") is not 1 to its count");
        const int icomp = sparse.indices.componentType;
        if (icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            return fail(what + " accessor's sparse indices are not unsigned integers");
        if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
            return fail(what + " accessor's sparse byteOffset is negative");
        const size_t n = size_t(sparse.count), isize = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(icomp)));
        // Both are tightly packed (glTF 2.0 3.6.2.3).
        const uint8_t* indices = view_bytes(sparse.indices.bufferView, size_t(sparse.indices.byteOffset), n, isize,
                                            isize, what + " accessor's sparse indices");
        if (!indices) return false;
        const uint8_t* values = view_bytes(sparse.values.bufferView, size_t(sparse.values.byteOffset), n, element,
                                           element, what + " accessor's sparse values");
        if (!values) return false;
        for (size_t k = 0; k < n; ++k) {
            const double target = component_value(indices + k * isize, icomp, false);
            if (!(target < double(a.count)))
                return fail(what + " accessor's sparse index " + std::to_string(uint64_t(target)) +
                            " is past its count");
            for (size_t c = 0; c < components; ++c)
                (*out)[size_t(target) * components + c] =
                    T(component_value(values + k * element + c * size_t(csize), a.componentType, a.normalized));
        }
        return true;
    }

    // Attribute `name` of `p` as floats (out: count * components). false after fail(); true
    // with *found false when the primitive has no such attribute. `count`: the vertices it must
    // have (0: any, up to `max_count`).
    bool attribute(const tinygltf::Primitive& p, const std::string& name, size_t count, size_t max_count,
                   std::vector<float>* out, size_t* components, bool* found) {
        *found = false;
        const auto it = p.attributes.find(name);
        if (it == p.attributes.end()) return true;
        *found = true;
        if (it->second < 0 || size_t(it->second) >= m_.accessors.size()) return fail(name + " accessor is missing");
        const tinygltf::Accessor& a = m_.accessors[size_t(it->second)];
        const std::string format = attribute_format(name, a);
        if (!format.empty()) return fail(name + " accessor " + format);
        if (count && a.count != count) return fail(name + " and POSITION counts differ");
        *components = size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
        return read_accessor(it->second, name, count ? count : max_count, out);
    }

    bool add_primitive(const tinygltf::Primitive& p, const glm::dmat4& world) {
        const int mode = p.mode == -1 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
            mode == TINYGLTF_MODE_LINE_STRIP) {
            skipped_primitives_ += 1; // a note at the end; the file's triangles are drawn
            return true;
        }
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN)
            return fail("a primitive of mode " + std::to_string(p.mode) + ", which glTF does not define");
        std::vector<float> values;
        size_t components = 0;
        bool found = false;
        if (!attribute(p, "POSITION", 0, kMaxVertices - total_vertices_, &values, &components, &found)) return false;
        if (!found) return fail("a primitive has no POSITION");
        const size_t vertices = values.size() / 3;
        total_vertices_ += vertices;

        Mesh mesh;
        mesh.material = p.material >= 0 ? uint32_t(p.material) + 1 : 0;
        if (mesh.material >= out_.materials.size()) return fail("a primitive names a missing material");
        const glm::dvec3 origin(world[3]);
        mesh.origin = {origin.x, origin.y, origin.z};
        const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(world)));
        mesh.positions.resize(vertices * 3);
        // Quantized positions (KHR_mesh_quantization) are dequantized by the node transform.
        for (size_t i = 0; i < vertices; ++i) {
            const float* v = &values[i * 3];
            const glm::dvec3 w = glm::dvec3(world * glm::dvec4(v[0], v[1], v[2], 1.0)) - origin;
            if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z))
                return fail("a POSITION is not finite");
            mesh.positions[i * 3 + 0] = float(w.x);
            mesh.positions[i * 3 + 1] = float(w.y);
            mesh.positions[i * 3 + 2] = float(w.z);
        }

        if (p.indices >= 0) {
            if (size_t(p.indices) >= m_.accessors.size()) return fail("indices accessor is missing");
            const tinygltf::Accessor& a = m_.accessors[size_t(p.indices)];
            if (a.type != TINYGLTF_TYPE_SCALAR) return fail("indices accessor has the wrong type");
            if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                return fail(std::string("indices accessor has an unsupported component type (") +
                            component_name(a.componentType) + ")");
            if (a.normalized) return fail("indices accessor is normalized");
            if (!read_accessor(p.indices, "indices", kMaxIndices - total_indices_, &mesh.indices)) return false;
            total_indices_ += mesh.indices.size();
            for (uint32_t v : mesh.indices)
                if (v >= vertices) return fail("an index (" + std::to_string(v) + ") is past the vertices");
        } else {
            mesh.indices.resize(vertices);
            for (size_t i = 0; i < vertices; ++i) mesh.indices[i] = uint32_t(i);
        }
        if (mode != TINYGLTF_MODE_TRIANGLES) mesh.indices = triangle_list(mesh.indices, mode);
        mesh.indices.resize(mesh.indices.size() / 3 * 3);
        if (mesh.indices.empty()) return true; // nothing to draw

        mesh.normals.assign(vertices * 3, 0.0f);
        if (!attribute(p, "NORMAL", vertices, vertices, &values, &components, &found)) return false;
        if (found) {
            for (size_t i = 0; i < vertices; ++i) {
                const float* v = &values[i * 3];
                const glm::dvec3 w = normal_matrix * glm::dvec3(v[0], v[1], v[2]);
                const double len = glm::length(w);
                if (!(len > 0.0) || !std::isfinite(len)) continue; // left 0: computed below
                for (int k = 0; k < 3; ++k) mesh.normals[i * 3 + size_t(k)] = float(w[k] / len);
            }
        }
        // Vertices without a usable normal get the mean of their faces' normals.
        std::vector<double> sums(vertices * 3, 0.0);
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::dvec3 v[3];
            for (int k = 0; k < 3; ++k) {
                const float* q = &mesh.positions[size_t(mesh.indices[t + size_t(k)]) * 3];
                v[k] = glm::dvec3(q[0], q[1], q[2]);
            }
            const glm::dvec3 face = glm::cross(v[1] - v[0], v[2] - v[0]);
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c) sums[size_t(mesh.indices[t + size_t(k)]) * 3 + size_t(c)] += face[c];
        }
        for (size_t i = 0; i < vertices; ++i) {
            float* n = &mesh.normals[i * 3];
            if (n[0] != 0.0f || n[1] != 0.0f || n[2] != 0.0f) continue;
            const glm::dvec3 s(sums[i * 3], sums[i * 3 + 1], sums[i * 3 + 2]);
            const double len = glm::length(s);
            const glm::dvec3 u = len > 0.0 ? s / len : glm::dvec3(0.0, 1.0, 0.0);
            for (int k = 0; k < 3; ++k) n[k] = float(u[k]);
        }

        // One uv set: the one the base colour texture reads, through its KHR_texture_transform
        // (baked here, per primitive); TEXCOORD_0 as it is for an untextured material.
        const UvSource& uv = uv_sources_[mesh.material];
        mesh.uvs.assign(vertices * 2, 0.0f);
        if (!attribute(p, "TEXCOORD_" + std::to_string(uv.set), vertices, vertices, &values, &components, &found))
            return false;
        if (found) {
            const auto& m = uv.m;
            for (size_t i = 0; i < vertices; ++i) {
                const double u0 = values[i * 2], v0 = values[i * 2 + 1];
                const double u = m[0] * u0 + m[1] * v0 + m[2], v = m[3] * u0 + m[4] * v0 + m[5];
                mesh.uvs[i * 2] = std::isfinite(float(u)) ? float(u) : 0.0f;
                mesh.uvs[i * 2 + 1] = std::isfinite(float(v)) ? float(v) : 0.0f;
            }
        }

        // COLOR_0 multiplies the base colour (linear RGB or RGBA; alpha 1 for RGB).
        if (!attribute(p, "COLOR_0", vertices, vertices, &values, &components, &found)) return false;
        if (found) {
            mesh.colors.assign(vertices * 4, 1.0f);
            for (size_t i = 0; i < vertices; ++i)
                for (size_t k = 0; k < components; ++k) {
                    const float c = values[i * components + k];
                    if (!std::isfinite(c)) return fail("a COLOR_0 is not finite");
                    mesh.colors[i * 4 + k] = c;
                }
        }
        out_.meshes.push_back(std::move(mesh));
        return true;
    }

    // A strip's or fan's vertex order as a triangle list, keeping every triangle's winding
    // (a strip's odd triangles swap their first two vertices).
    static std::vector<uint32_t> triangle_list(const std::vector<uint32_t>& order, int mode) {
        std::vector<uint32_t> list;
        if (order.size() < 3) return list;
        list.reserve((order.size() - 2) * 3);
        for (size_t i = 0; i + 2 < order.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN) list.insert(list.end(), {order[0], order[i + 1], order[i + 2]});
            else if (i % 2 == 0) list.insert(list.end(), {order[i], order[i + 1], order[i + 2]});
            else list.insert(list.end(), {order[i + 1], order[i], order[i + 2]});
        }
        return list;
    }

    // A progress line for a big file every tenth of its primitives (or more rarely: at most
    // one a second), counting primitives drawn; instanced meshes count each time.
    void report_progress() {
        primitives_done_ += 1;
        if (!progress_.on || primitives_total_ == 0) return;
        const double now = progress_.seconds();
        const size_t tenth = std::min<size_t>(10, primitives_done_ * 10 / primitives_total_);
        if (tenth <= last_tenth_ || now - last_line_s_ < 1.0) return;
        last_tenth_ = tenth;
        last_line_s_ = now;
        progress_.line("meshes " + std::to_string(std::min<size_t>(100, tenth * 10)) + "% (" +
                       std::to_string(total_vertices_) + " vertices, " + std::to_string(total_indices_ / 3) +
                       " triangles so far)");
    }

    const tinygltf::Model& m_;
    std::string name_;
    std::string base_dir_; // where external images and buffers are looked for
    const ImageLoads& images_;
    const Progress& progress_;
    size_t primitives_total_ = 0, primitives_done_ = 0, last_tenth_ = 0;
    double last_line_s_ = 0.0;
    Scene& out_;
    std::string* error_ = nullptr;
    size_t total_vertices_ = 0, total_indices_ = 0;
    size_t skipped_primitives_ = 0;
    bool quantization_ = false;         // the file declares KHR_mesh_quantization
    std::vector<UvSource> uv_sources_;  // per Scene material (0: the default material)
};

// The document's JSON: the whole text of a .gltf, the first chunk of a .glb ("" when the
// container is malformed: tinygltf then says why).
std::string json_text(const uint8_t* data, size_t size, bool binary) {
    if (!binary) return std::string(reinterpret_cast<const char*>(data), size);
    if (size < 20) return {};
    uint32_t length = 0, type = 0;
    std::memcpy(&length, data + 12, 4);
    std::memcpy(&type, data + 16, 4);
    if (type != 0x4E4F534Au || length > size - 20) return {}; // "JSON", little-endian
    return std::string(reinterpret_cast<const char*>(data) + 20, length);
}

// The glTF extensions the loader implements: KHR_mesh_quantization (8- and 16-bit
// attributes), KHR_texture_transform (on the base colour texture), EXT_meshopt_compression and
// KHR_draco_mesh_compression (decoded before the geometry is read: gltf_compressed.cpp) and
// EXT_texture_webp. A file that requires any other is refused by name before tinygltf reads
// it: other compressed or required content would otherwise fail with a message about its
// accessors that never names the cause, or render wrong. Other extensions used but not
// required are ignored, with one line on stderr naming them.
bool implemented(const std::string& extension) {
    return extension == "KHR_mesh_quantization" || extension == "KHR_texture_transform" ||
           extension == "EXT_meshopt_compression" || extension == "KHR_draco_mesh_compression" ||
           extension == "EXT_texture_webp";
}

bool check_extensions(const nlohmann::json& doc, const std::string& name, std::string* error) {
    if (!doc.is_object()) return true; // not JSON: tinygltf's message says so
    auto names = [&](const char* key) {
        std::vector<std::string> out;
        const auto it = doc.find(key);
        if (it != doc.end() && it->is_array())
            for (const auto& e : *it)
                if (e.is_string()) out.push_back(e.get<std::string>());
        return out;
    };
    const std::vector<std::string> required = names("extensionsRequired");
    std::string missing;
    for (const std::string& e : required)
        if (!implemented(e)) missing += (missing.empty() ? "" : ", ") + e;
    if (!missing.empty()) {
        *error = name + ": requires the glTF extension(s) " + missing +
                 ", which this loader does not implement (it reads core glTF 2.0 with KHR_mesh_quantization and "
                 "KHR_texture_transform, geometry compressed by EXT_meshopt_compression or "
                 "KHR_draco_mesh_compression, and PNG, JPEG and WebP (EXT_texture_webp) images)";
        return false;
    }
    std::string ignored;
    for (const std::string& e : names("extensionsUsed"))
        if (!implemented(e)) ignored += (ignored.empty() ? "" : ", ") + e;
    if (!ignored.empty()) std::fprintf(stderr, "%s: ignoring optional glTF extension(s) %s\n", name.c_str(), ignored.c_str());
    return true;
}

// Which images the drawn materials use: their base colour textures' sources (the texture's
// EXT_texture_webp source, else the `source` a texture falls back to when it names another
// extension's image). Only those are decoded, so that an image the loader cannot read (a
// KTX2 normal map, a KTX2 with a PNG fallback) does not refuse a file it can draw.
std::vector<bool> drawn_images(const nlohmann::json& doc) {
    std::vector<bool> used;
    if (!doc.is_object()) return used;
    const auto images = doc.find("images"), textures = doc.find("textures"), materials = doc.find("materials");
    if (images == doc.end() || !images->is_array() || textures == doc.end() || !textures->is_array() ||
        materials == doc.end() || !materials->is_array())
        return used;
    // An index, or -1 where the member is missing or not a non-negative integer (tinygltf
    // reports malformed files; nothing here may throw).
    auto index = [](const nlohmann::json& object, const char* key) -> int64_t {
        if (!object.is_object()) return -1;
        const auto it = object.find(key);
        if (it == object.end() || !it->is_number_unsigned()) return -1;
        return int64_t(std::min<uint64_t>(it->get<uint64_t>(), uint64_t(1) << 30));
    };
    used.assign(images->size(), false);
    for (const auto& material : *materials) {
        if (!material.is_object()) continue;
        const auto pbr = material.find("pbrMetallicRoughness");
        if (pbr == material.end() || !pbr->is_object()) continue;
        const auto base = pbr->find("baseColorTexture");
        if (base == pbr->end()) continue;
        const int64_t texture = index(*base, "index");
        if (texture < 0 || size_t(texture) >= textures->size()) continue;
        const int64_t source = texture_source((*textures)[size_t(texture)]);
        if (source >= 0 && size_t(source) < used.size()) used[size_t(source)] = true;
    }
    return used;
}

// tinygltf's image callback: WebP through libwebp and the others through tinygltf's stb
// decoder, for the drawn images; nothing for the others (left empty: never read). It never
// fails the load: an image it cannot decode is left empty with the reason, for the loader to
// report when a material draws it.
bool load_drawn_image(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int width,
                      int height, const unsigned char* bytes, int size, void* user) {
    auto& loads = *static_cast<ImageLoads*>(user);
    if (index < 0 || size_t(index) >= loads.used.size() || !loads.used[size_t(index)]) return true;
    std::string why;
    // tinygltf 2.7 passes an image's buffer view as it is, unchecked against its buffer (found
    // by fuzz_gltf: a heap overflow reading a .glb whose image view reaches past the BIN chunk).
    if (image->bufferView >= 0) {
        const tinygltf::Model* m = loads.model;
        bool inside = m && size_t(image->bufferView) < m->bufferViews.size() && size >= 0;
        if (inside) {
            const tinygltf::BufferView& view = m->bufferViews[size_t(image->bufferView)];
            inside = view.buffer >= 0 && size_t(view.buffer) < m->buffers.size() &&
                     view.byteOffset <= m->buffers[size_t(view.buffer)].data.size() &&
                     view.byteLength <= m->buffers[size_t(view.buffer)].data.size() - view.byteOffset &&
                     size_t(size) == view.byteLength;
        }
        if (!inside) {
            loads.failures[index] = "its bufferView reaches past its buffer";
            return true;
        }
    }
    if (gltf::is_webp(bytes, size_t(std::max(size, 0)))) {
        if (!gltf::decode_webp(bytes, size_t(size), kMaxTextureSize, image, &why)) loads.failures[index] = why;
        return true;
    }
    if (!tinygltf::LoadImageData(image, index, &why, warn, width, height, bytes, size, nullptr)) {
        while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
        loads.failures[index] = why.substr(0, 300);
        image->image.clear();
    }
    (void)err;
    return true;
}

// The .glb container again around a new JSON chunk (the BIN chunk and what follows kept).
std::string rebuild_glb(const uint8_t* data, size_t size, std::string json) {
    uint32_t length = 0;
    std::memcpy(&length, data + 12, 4);
    while (json.size() % 4) json.push_back(' ');
    const size_t rest = 20 + size_t(length);
    std::string out(20, '\0');
    std::memcpy(&out[0], data, 8); // magic, version
    const uint32_t json_length = uint32_t(json.size()), json_type = 0x4E4F534Au;
    std::memcpy(&out[12], &json_length, 4);
    std::memcpy(&out[16], &json_type, 4);
    out += json;
    out.append(reinterpret_cast<const char*>(data) + rest, size - rest);
    const uint32_t total = uint32_t(out.size());
    std::memcpy(&out[8], &total, 4);
    return out;
}

bool parse(tinygltf::TinyGLTF& gltf, tinygltf::Model* model, const uint8_t* data, size_t size, bool binary,
           const std::string& base_dir, const std::string& name, ImageLoads* images, std::string* error) {
    if (size > (size_t(1) << 31)) {
        *error = name + ": larger than 2 GiB";
        return false;
    }
    nlohmann::json doc = nlohmann::json::parse(json_text(data, size, binary), nullptr, false);
    if (!check_extensions(doc, name, error)) return false;
    images->used = drawn_images(doc);
    gltf.SetImageLoader(&load_drawn_image, images);
    // Compressed geometry: the document as tinygltf reads it (see gltf::Rewrites).
    gltf::Rewrites rewrites;
    gltf::prepare_compressed(&doc, &rewrites);
    std::string rewritten;
    if (rewrites.changed) {
        rewritten = doc.dump();
        if (binary) rewritten = rebuild_glb(data, size, std::move(rewritten));
        data = reinterpret_cast<const uint8_t*>(rewritten.data());
        size = rewritten.size();
    }
    doc = nlohmann::json();
    std::string err, warn;
    bool ok = false;
    // tinygltf reports most problems in `err`, but some malformed files make it throw (found
    // by fuzz_gltf: std::out_of_range from a .glb whose scene lists are inconsistent).
    try {
        ok = binary ? gltf.LoadBinaryFromMemory(model, &err, &warn, data, unsigned(size), base_dir)
                    : gltf.LoadASCIIFromString(model, &err, &warn, reinterpret_cast<const char*>(data), unsigned(size),
                                               base_dir);
    } catch (const std::exception& e) {
        *error = name + ": malformed (" + e.what() + ")";
        return false;
    }
    if (!ok) {
        *error = name + ": " + (err.empty() ? "not a glTF 2.0 file" : err);
        while (!error->empty() && (error->back() == '\n' || error->back() == ' ')) error->pop_back();
        return false;
    }
    return gltf::decode_compressed(model, name, error);
}

// Loads from bytes; `owned`, when given, holds them and is released once tinygltf has copied
// what it needs (a big file is then not held twice while its meshes are built).
// `start`: when the load began (before the file was read, for load_gltf).
bool load(std::string* owned, const uint8_t* data, size_t size, bool binary, const std::string& base_dir,
          const std::string& name, std::chrono::steady_clock::time_point start, Scene* out, std::string* error) {
    Progress progress;
    progress.on = size >= kProgressBytes;
    progress.name = name;
    progress.start = start;
    progress.line("read " + std::to_string(size >> 20) + " MiB");
    tinygltf::TinyGLTF gltf;
    tinygltf::Model model;
    ImageLoads images;
    images.model = &model;
    if (!parse(gltf, &model, data, size, binary, base_dir, name, &images, error)) return false;
    if (owned) std::string().swap(*owned);
    size_t primitives = 0;
    for (const auto& mesh : model.meshes) primitives += mesh.primitives.size();
    progress.line("parsed: " + std::to_string(model.meshes.size()) + " meshes, " + std::to_string(primitives) +
                  " primitives, " + std::to_string(model.accessors.size()) + " accessors");
    if (!Loader(model, name, base_dir, images, progress, out).run(error)) return false;
    if (progress.on) {
        size_t vertices = 0, triangles = 0;
        for (const Mesh& m : out->meshes) {
            vertices += m.positions.size() / 3;
            triangles += m.indices.size() / 3;
        }
        progress.line("loaded " + std::to_string(size >> 20) + " MiB: " + std::to_string(out->meshes.size()) +
                      " meshes, " + std::to_string(vertices) + " vertices, " + std::to_string(triangles) + " triangles");
    }
    return true;
}

} // namespace

bool load_gltf_from_memory(const uint8_t* data, size_t size, bool binary, const std::string& base_dir,
                           const std::string& name, Scene* out, std::string* error) {
    return load(nullptr, data, size, binary, base_dir, name, std::chrono::steady_clock::now(), out, error);
}

void place_scene(Scene* scene, double scale, bool on_ground, const std::array<double, 3>& offset) {
    double lowest = std::numeric_limits<double>::infinity();
    for (Mesh& mesh : scene->meshes) {
        if (mesh.vehicle) continue;
        for (double& o : mesh.origin) o *= scale;
        for (float& p : mesh.positions) p = float(double(p) * scale);
        for (size_t i = 1; i < mesh.positions.size(); i += 3)
            lowest = std::min(lowest, mesh.origin[1] + double(mesh.positions[i]));
    }
    const double lift = on_ground && std::isfinite(lowest) ? -lowest : 0.0;
    for (Mesh& mesh : scene->meshes) {
        if (mesh.vehicle) continue;
        mesh.origin[0] += offset[0];
        mesh.origin[1] += offset[1] + lift;
        mesh.origin[2] += offset[2];
    }
}

bool load_gltf(const std::string& path, Scene* out, std::string* error) {
    const auto start = std::chrono::steady_clock::now();
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    if (!file) {
        *error = path + ": cannot be opened";
        return false;
    }
    const std::streamoff length = file.tellg();
    if (length < 0 || uint64_t(length) > (uint64_t(1) << 31)) {
        *error = path + (length < 0 ? ": cannot be read" : ": larger than 2 GiB");
        return false;
    }
    std::string content(size_t(length), '\0');
    file.seekg(0);
    if (!file.read(content.data(), length)) {
        *error = path + ": cannot be read";
        return false;
    }
    const bool binary = content.size() >= 4 && content.compare(0, 4, "glTF") == 0;
    const size_t slash = path.find_last_of('/');
    const std::string base_dir = slash == std::string::npos ? "." : path.substr(0, slash);
    const uint8_t* data = reinterpret_cast<const uint8_t*>(content.data());
    const size_t size = content.size();
    return load(&content, data, size, binary, base_dir, path, start, out, error);
}

} // namespace scene

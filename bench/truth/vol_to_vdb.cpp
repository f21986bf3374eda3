// cloudsky-vol-to-vdb: the density grid that cloudsky-sim --export-density writes (Mitsuba
// 3's .vol: "VOL", version 3, float32, x/y/z resolution, one channel, the box, values x
// fastest) as an OpenVDB file for other renderers (Houdini, Blender, pbrt-v4...): one float
// grid "density" whose voxel (i, j, k) holds .vol voxel (i, j, k), with a transform that
// places voxel centres at the box's voxel centres in world metres (Y up). Zero voxels are
// left inactive (the background), so the sparse file is small.
//   cloudsky-vol-to-vdb IN.vol OUT.vdb
//   cloudsky-vol-to-vdb --check IN.vol IN.vdb   (exit 0 when every voxel matches)
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Volume {
    int32_t n[3] = {0, 0, 0};
    float box[6] = {};
    std::vector<float> values;
    float at(int x, int y, int z) const { return values[(size_t(z) * n[1] + y) * n[0] + x]; }
};

bool read_vol(const char* path, Volume* v, std::string* error) {
    std::ifstream f(path, std::ios::binary);
    char magic[4];
    int32_t encoding = 0, channels = 0;
    if (!f.read(magic, 4) || std::memcmp(magic, "VOL\x03", 4) != 0) {
        *error = std::string(path) + ": not a version-3 .vol file";
        return false;
    }
    f.read(reinterpret_cast<char*>(&encoding), 4);
    f.read(reinterpret_cast<char*>(v->n), 12);
    f.read(reinterpret_cast<char*>(&channels), 4);
    f.read(reinterpret_cast<char*>(v->box), 24);
    if (!f || encoding != 1 || channels != 1 || v->n[0] <= 0 || v->n[1] <= 0 || v->n[2] <= 0) {
        *error = std::string(path) + ": expected one float32 channel and a positive resolution";
        return false;
    }
    v->values.resize(size_t(v->n[0]) * v->n[1] * v->n[2]);
    if (!f.read(reinterpret_cast<char*>(v->values.data()), std::streamsize(v->values.size() * sizeof(float)))) {
        *error = std::string(path) + ": shorter than its resolution says";
        return false;
    }
    return true;
}

// Voxel (i, j, k) -> world: the box's minimum plus (index + 0.5) voxel sizes. OpenVDB's
// index space puts voxel centres at integer coordinates.
openvdb::math::Transform::Ptr box_transform(const Volume& v) {
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    for (int k = 0; k < 3; ++k) {
        const double size = (double(v.box[k + 3]) - v.box[k]) / v.n[k];
        m(k, k) = size;
        m(3, k) = double(v.box[k]) + 0.5 * size;
    }
    return openvdb::math::Transform::createLinearTransform(m);
}

} // namespace

int main(int argc, char** argv) {
    const bool check = argc == 4 && std::string(argv[1]) == "--check";
    if (argc != 3 && !check) {
        std::fprintf(stderr, "usage: cloudsky-vol-to-vdb IN.vol OUT.vdb | --check IN.vol IN.vdb\n");
        return 2;
    }
    const char* vol_path = argv[check ? 2 : 1];
    const char* vdb_path = argv[check ? 3 : 2];
    Volume v;
    std::string error;
    if (!read_vol(vol_path, &v, &error)) {
        std::fprintf(stderr, "cloudsky-vol-to-vdb: %s\n", error.c_str());
        return 2;
    }
    openvdb::initialize();
    try {
        if (!check) {
            openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
            grid->setName("density");
            grid->setGridClass(openvdb::GRID_FOG_VOLUME);
            grid->setTransform(box_transform(v));
            openvdb::FloatGrid::Accessor access = grid->getAccessor();
            size_t active = 0;
            for (int z = 0; z < v.n[2]; ++z)
                for (int y = 0; y < v.n[1]; ++y)
                    for (int x = 0; x < v.n[0]; ++x)
                        if (const float d = v.at(x, y, z); d != 0.0f) {
                            access.setValue(openvdb::Coord(x, y, z), d);
                            ++active;
                        }
            openvdb::io::File file(vdb_path);
            file.write({grid});
            file.close();
            std::printf("%s: %dx%dx%d voxels, %zu active -> %s\n", vol_path, v.n[0], v.n[1], v.n[2], active, vdb_path);
            return 0;
        }
        openvdb::io::File file(vdb_path);
        file.open();
        openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
        file.close();
        if (!grid) {
            std::fprintf(stderr, "cloudsky-vol-to-vdb: %s has no float grid \"density\"\n", vdb_path);
            return 1;
        }
        openvdb::FloatGrid::ConstAccessor access = grid->getConstAccessor();
        size_t mismatches = 0;
        for (int z = 0; z < v.n[2]; ++z)
            for (int y = 0; y < v.n[1]; ++y)
                for (int x = 0; x < v.n[0]; ++x)
                    if (access.getValue(openvdb::Coord(x, y, z)) != v.at(x, y, z)) ++mismatches;
        // The transform: the first and last voxels' centres in world metres.
        const openvdb::Vec3d first = grid->indexToWorld(openvdb::Vec3d(0, 0, 0));
        const openvdb::Vec3d last = grid->indexToWorld(openvdb::Vec3d(v.n[0] - 1, v.n[1] - 1, v.n[2] - 1));
        double worst = 0.0;
        for (int k = 0; k < 3; ++k) {
            const double size = (double(v.box[k + 3]) - v.box[k]) / v.n[k];
            worst = std::fmax(worst, std::fabs(first[k] - (v.box[k] + 0.5 * size)));
            worst = std::fmax(worst, std::fabs(last[k] - (v.box[k + 3] - 0.5 * size)));
        }
        std::printf("%s vs %s: %zu voxel mismatches, voxel centres off by %.3g m at most\n", vol_path, vdb_path,
                    mismatches, worst);
        return mismatches == 0 && worst < 1e-3 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "cloudsky-vol-to-vdb: %s\n", e.what());
        return 1;
    }
}

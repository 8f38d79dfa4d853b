// Scene loading (every glTF sample of ../shared/data/gltf), scene analysis, bad scenes.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>

#include "nearfield/error.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/renderer/scene.h"
#include "support/reader_corpus.h"

using namespace nearfield;

namespace {

const std::string kData = std::string(NEARFIELD_SOURCE_DIR) + "/../shared/data/gltf/";

void check_bounds(const Scene& s, std::array<double, 6> expect, double tol) {
    const auto b = s.bounds();
    for (int i = 0; i < 6; ++i)
        CHECK(b[std::size_t(i)] == Approx(expect[std::size_t(i)]).margin(tol));
}

}  // namespace

TEST_CASE("gltf: every sample scene loads with its world-space bounds", "[renderer][gltf]") {
    // Expected bounds from each file's accessor min/max and node transforms (README there):
    // float32 positions, so 1e-6 relative.
    struct Case {
        const char* file;
        std::size_t triangles;
        std::array<double, 6> bounds;
    };
    const Case cases[] = {
        {"Box/glTF/Box.gltf",
         12,
         {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},  // matrix node (y↔z) on a unit cube
        {"Box/glTF-Binary/Box.glb", 12, {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},
        {"BoxInterleaved/glTF/BoxInterleaved.gltf",
         12,
         {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},  // stride 24
        {"BoxInterleaved/glTF-Binary/BoxInterleaved.glb", 12, {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},
        {"BoxVertexColors/glTF/BoxVertexColors.gltf",
         12,
         {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},  // identity TRS chain
        {"BoxVertexColors/glTF-Binary/BoxVertexColors.glb",
         12,
         {{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5}}},
        {"Triangle/glTF/Triangle.gltf", 1, {{0, 0, 0, 1, 1, 0}}},
        {"TriangleWithoutIndices/glTF/TriangleWithoutIndices.gltf",
         1,
         {{0, 0, 0, 1, 1, 0}}},  // no indices, no scene
        {"SimpleMeshes/glTF/SimpleMeshes.gltf",
         2,
         {{0, 0, 0, 2, 1, 0}}},  // one mesh, two nodes, one moved by +1 in x
        // The unit quad rotated by −45° about x (quaternion (−0.383, 0, 0, 0.924)).
        {"Cameras/glTF/Cameras.gltf", 2, {{0, 0, -std::sin(M_PI / 4), 1, std::cos(M_PI / 4), 0}}},
        // 3 of 14 positions replaced by the sparse accessor: the accessor's max is (6, 4, 0).
        {"SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf", 12, {{0, 0, 0, 6, 4, 0}}},
    };
    for (const Case& c : cases) {
        INFO(c.file);
        const Scene s = load_gltf(kData + c.file);
        CHECK(s.triangles.size() == c.triangles);
        check_bounds(s, c.bounds, 2e-3);  // Cameras' quaternion is given to 3 digits
        CHECK_FALSE(s.has_luminaire);
    }
    // The Cornell room, in millimetres: about 556 × 549 × 559, loaded in metres.
    const Scene cornell = load_gltf(kData + "CornellBox_bevy/glTF-Binary/CornellBox.glb", 0.001);
    check_bounds(cornell, {{-0.556, 0.0, -0.5592, 0.0, 0.5488, 0.0}}, 1e-6);
    CHECK(cornell.surfaces.size() == 6);
    // Materials: Box's "Red" is (0.8, 0, 0) diffuse; the default material is white.
    const Scene box = load_gltf(kData + "Box/glTF/Box.gltf");
    CHECK(box.materials[std::size_t(box.triangles[0].material)].albedo[0] ==
          Approx(0.8).epsilon(1e-6));
    CHECK_FALSE(box.materials[std::size_t(box.triangles[0].material)].mirror);
}

TEST_CASE("gltf: bad scenes give a clear error", "[renderer][gltf][bad-data]") {
    CHECK_THROWS_WITH(load_gltf("/nonexistent/scene.gltf"),
                      Catch::Contains("cannot load glTF scene"));
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/";
    // A triangle with a repeated corner, and one with a NaN vertex, as data URIs.
    auto write = [&](const std::string& name, const float* pos) {
        std::string b64;
        const unsigned char* bytes = reinterpret_cast<const unsigned char*>(pos);
        static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        for (int i = 0; i < 36; i += 3) {
            const unsigned v =
                unsigned(bytes[i]) << 16 | unsigned(bytes[i + 1]) << 8 | bytes[i + 2];
            b64 += tbl[(v >> 18) & 63], b64 += tbl[(v >> 12) & 63], b64 += tbl[(v >> 6) & 63],
                b64 += tbl[v & 63];
        }
        std::ofstream(dir + name)
            << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[{"mesh":0,"name":"tri"}],)"
            << R"("meshes":[{"name":"bad","primitives":[{"attributes":{"POSITION":0}}]}],)"
            << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
            << R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
            << R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" << b64
            << R"("}]})";
    };
    const float degenerate[9] = {0, 0, 0, 1, 0, 0, 1, 0, 0};
    write("degenerate.gltf", degenerate);
    CHECK_THROWS_WITH(
        load_gltf(dir + "degenerate.gltf"),
        Catch::Contains("field 'meshes[0] 'bad' primitive 0 triangle 0': degenerate triangle"));
    const float nan[9] = {0, 0, 0, 1, 0, 0, NAN, 1, 0};
    write("nan.gltf", nan);
    CHECK_THROWS_WITH(
        load_gltf(dir + "nan.gltf"),
        Catch::Contains("meshes[0] 'bad' primitive 0 vertex 2': vertex is not finite"));
}

TEST_CASE(
    "gltf: hostile accessors, views and materials are refused by name, never read past a buffer",
    "[renderer][gltf][bad-data][hard]") {
    // One valid triangle (36 bytes of positions, 12 of uint32 indices) and, per case, one
    // field made hostile. Each once crashed: counts and offsets near 2^64 wrapped the bound
    // check (SIGSEGV), a MAT4 accessor as indices or positions wrote 16 doubles into one
    // (stack overflow), a material index past the end was used unchecked.
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/";
    // positions (0,0,0) (1,0,0) (0,1,0) and indices 0 1 2, base64 of the 48 bytes.
    const std::string b64 = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAEAAAACAAAA";
    auto scene = [&](const std::string& name, const std::string& pos_acc,
                     const std::string& idx_acc, const std::string& prim_extra,
                     const std::string& views) {
        std::ofstream(dir + name)
            << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[{"mesh":0,"name":"tri"}],)"
            << R"("meshes":[{"name":"m","primitives":[{"attributes":{"POSITION":0},"indices":1)"
            << prim_extra << "}]}],"
            << R"("accessors":[)" << pos_acc << "," << idx_acc << "],"
            << R"("bufferViews":)" << views << ","
            << R"("buffers":[{"byteLength":48,"uri":"data:application/octet-stream;base64,)" << b64
            << R"("}]})";
        return dir + name;
    };
    const std::string pos = R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"})";
    const std::string idx = R"({"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"})";
    const std::string views =
        R"([{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12}])";
    const Scene ok = load_gltf(scene("ok.gltf", pos, idx, "", views));
    CHECK(ok.triangles.size() == 1u);
    CHECK_THROWS_WITH(
        load_gltf(scene(
            "count.gltf",
            R"({"bufferView":0,"componentType":5126,"count":4611686018427387904,"type":"VEC3"})",
            idx, "", views)),
        Catch::Contains("past the end of its buffer") &&
            Catch::Contains("4611686018427387904 elements"));
    CHECK_THROWS_WITH(
        load_gltf(scene(
            "offset.gltf",
            R"({"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":3,"type":"VEC3"})",
            idx, "", views)),
        Catch::Contains("past the end of its buffer") &&
            Catch::Contains("offset 18446744073709551600"));
    CHECK_THROWS_WITH(
        load_gltf(scene("mat4idx.gltf", pos,
                        R"({"bufferView":1,"componentType":5125,"count":1,"type":"MAT4"})", "",
                        views)),
        Catch::Contains("accessor has the wrong type") && Catch::Contains("16 components"));
    CHECK_THROWS_WITH(
        load_gltf(scene("mat4pos.gltf",
                        R"({"bufferView":0,"componentType":5126,"count":1,"type":"MAT4"})", idx, "",
                        views)),
        Catch::Contains("accessor has the wrong type") && Catch::Contains("3 components"));
    CHECK_THROWS_WITH(load_gltf(scene("material.gltf", pos, idx, R"(,"material":5)", views)),
                      Catch::Contains("material index out of range") && Catch::Contains("found 5"));
    CHECK_THROWS_WITH(
        load_gltf(scene(
            "view.gltf", pos, idx, "",
            R"([{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":40,"byteLength":12}])")),
        Catch::Contains("past the end of its buffer") && Catch::Contains("3 elements of 4 bytes"));
}

TEST_CASE(
    "plan: a lone wall needs direct light only, mirrors bring specular paths, a room interreflects",
    "[renderer][plan]") {
    const RenderPlan wall = analyse_scene(wall_scene(1.2), 6.0);
    CHECK_FALSE(wall.interreflection);
    CHECK_FALSE(wall.specular);
    CHECK(wall.near_field);
    CHECK_FALSE(analyse_scene(wall_scene(10.0), 6.0).near_field);  // beyond the far-field distance
    const Scene cornell = load_gltf(kData + "CornellBox_bevy/glTF-Binary/CornellBox.glb", 0.001);
    CHECK(analyse_scene(cornell, 6.0).interreflection);
    CHECK_FALSE(analyse_scene(cornell, 6.0).specular);
    Scene mirrored = wall_scene(1.2);
    mirrored.materials[0].mirror = true;
    CHECK(analyse_scene(mirrored, 6.0).specular);
    CHECK(wall.describe().find("direct light only") != std::string::npos);
    // The distance to a surface is to its nearest point, not its nearest vertex: a wall of
    // two triangles 20 m wide at 0.52 m has its corners 10 m away (once planned as far
    // field beyond 6 m).
    Scene big;
    big.materials = wall_scene(1.0).materials;
    const Vec3 A{-10, -10, 0.52}, B{10, -10, 0.52}, C{10, 10, 0.52}, D{-10, 10, 0.52};
    big.triangles = {{A, B, C, 0, 0}, {A, C, D, 0, 0}};
    big.surfaces = {{"big wall", 0}};
    CHECK(analyse_scene(big, 6.0).near_field);
    big.triangles = {{A + Vec3{0, 0, 20}, B + Vec3{0, 0, 20}, C + Vec3{0, 0, 20}, 0, 0}};
    CHECK_FALSE(analyse_scene(big, 6.0).near_field);
}

TEST_CASE("corpus: every corrupt glTF scene is refused by name", "[corpus]") {
    // tests/data/corrupt/gltf/: counts and offsets near 2^64, MAT4 positions and indices,
    // indices past the end, a buffer naming /dev/zero, truncated GLB (issue 15).
    nearfield_test::check_reader_corpus("gltf",
                                        [](const std::string& p) { nearfield::load_gltf(p); });
}

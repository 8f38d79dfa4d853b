#include "nearfield/renderer/scene.h"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "nearfield/error.h"
#include "nearfield/input_file.h"

namespace nearfield {

std::array<double, 6> Scene::bounds() const {
    std::array<double, 6> b{{HUGE_VAL, HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
    for (const Triangle& t : triangles)
        for (const Vec3& p : {t.a, t.b, t.c}) {
            b[0] = std::min(b[0], p.x), b[1] = std::min(b[1], p.y), b[2] = std::min(b[2], p.z);
            b[3] = std::max(b[3], p.x), b[4] = std::max(b[4], p.y), b[5] = std::max(b[5], p.z);
        }
    return b;
}

namespace {

// Read element i of an accessor as doubles (n components), honouring byte stride,
// normalisation of integer types, and sparse substitution.
class AccessorReader {
  public:
    /// `components`: what the caller reads per element (3 for POSITION, 1 for indices); an
    /// accessor of another type (a MAT4 as indices wrote 16 doubles into one) is refused.
    AccessorReader(const tinygltf::Model& m, int index, const std::string& file, int components)
        : m_model(m), m_file(file) {
        if (index < 0 || index >= int(m.accessors.size()))
            throw Error("accessor index out of range", file, "accessors",
                        "< " + std::to_string(m.accessors.size()), std::to_string(index));
        m_acc = &m.accessors[std::size_t(index)];
        m_label = "accessors[" + std::to_string(index) + "]" +
                  (m_acc->name.empty() ? "" : " '" + m_acc->name + "'");
        m_components = tinygltf::GetNumComponentsInType(std::uint32_t(m_acc->type));
        if (m_components != components)
            throw Error("accessor has the wrong type", file, m_label,
                        std::to_string(components) + " component" +
                            (components == 1 ? " (SCALAR)" : "s (VEC3)"),
                        std::to_string(m_components) + " components");
        if (tinygltf::GetComponentSizeInBytes(std::uint32_t(m_acc->componentType)) <= 0)
            throw Error("unsupported accessor component type", file, m_label, "float or integer",
                        std::to_string(m_acc->componentType));
        if (m_acc->sparse.isSparse && tinygltf::GetComponentSizeInBytes(
                                          std::uint32_t(m_acc->sparse.indices.componentType)) <= 0)
            throw Error("unsupported sparse index type", file, m_label, "an unsigned integer type",
                        std::to_string(m_acc->sparse.indices.componentType));
        if (m_acc->sparse.isSparse &&
            (m_acc->sparse.count < 0 || std::size_t(m_acc->sparse.count) > m_acc->count))
            throw Error("sparse count out of range", file, m_label,
                        "0 … count = " + std::to_string(m_acc->count),
                        std::to_string(m_acc->sparse.count));
        const int comp = tinygltf::GetComponentSizeInBytes(std::uint32_t(m_acc->componentType));
        if (m_acc->bufferView >= 0)
            m_base = view(m_acc->bufferView, m_acc->byteOffset, comp * m_components, m_acc->count,
                          m_stride);
        // Without a buffer view the elements are zeros (glTF 2.0 §3.6.2.3) and nothing in the
        // file bounds their count: 2^64 − 1 of them asked for a vector past max_size()
        // (found by fuzz_gltf_scene). A zero accessor longer than the file's own sparse
        // substitutions can only be degenerate: at most 2^20 elements.
        else if (m_acc->count > (std::size_t(1) << 20))
            throw Error("an accessor without a buffer view is too long", file, m_label,
                        "at most 1048576 elements (they are all zeros)",
                        std::to_string(m_acc->count));
        if (m_acc->sparse.isSparse) {
            int s = 0;
            const std::size_t n = std::size_t(std::max(0, m_acc->sparse.count));
            const unsigned char* idx = view(m_acc->sparse.indices.bufferView,
                                            std::size_t(m_acc->sparse.indices.byteOffset),
                                            tinygltf::GetComponentSizeInBytes(
                                                std::uint32_t(m_acc->sparse.indices.componentType)),
                                            n, s);
            int vs = 0;
            const unsigned char* val =
                view(m_acc->sparse.values.bufferView, std::size_t(m_acc->sparse.values.byteOffset),
                     comp * m_components, n, vs);
            const int comp_size =
                tinygltf::GetComponentSizeInBytes(std::uint32_t(m_acc->componentType));
            for (int i = 0; i < m_acc->sparse.count; ++i) {
                const std::size_t at = std::size_t(read_int(
                    idx + std::size_t(i) * std::size_t(tinygltf::GetComponentSizeInBytes(
                                               std::uint32_t(m_acc->sparse.indices.componentType))),
                    m_acc->sparse.indices.componentType));
                std::vector<double> v(static_cast<std::size_t>(m_components));
                for (int c = 0; c < m_components; ++c)
                    v[std::size_t(c)] = read_component(
                        val + (std::size_t(i) * std::size_t(m_components) + std::size_t(c)) *
                                  std::size_t(comp_size));
                m_sparse.emplace_back(at, v);
            }
        }
    }
    std::size_t count() const { return m_acc->count; }
    int components() const { return m_components; }
    void get(std::size_t i, double* out) const {
        for (auto it = m_sparse.rbegin(); it != m_sparse.rend(); ++it)
            if (it->first == i) {
                std::copy(it->second.begin(), it->second.end(), out);
                return;
            }
        const int comp_size =
            tinygltf::GetComponentSizeInBytes(std::uint32_t(m_acc->componentType));
        for (int c = 0; c < m_components; ++c)
            out[c] = m_base ? read_component(m_base + i * std::size_t(m_stride) +
                                             std::size_t(c) * std::size_t(comp_size))
                            : 0.0;
    }
    std::uint32_t get_index(std::size_t i) const {
        double v;
        get(i, &v);
        // An index is a whole number in [0, 2^32): a float accessor used as indices held
        // -16640 (found by fuzz_gltf_scene), and converting it was undefined behaviour.
        if (!(v >= 0 && v < 4294967296.0) || v != std::floor(v))
            throw Error("an index is not a vertex index", m_file,
                        m_label + " element " + std::to_string(i), "a whole number in [0, 2^32)",
                        message_number(v));
        return std::uint32_t(v);
    }

  private:
    // Pointer to `count` elements of `elem` bytes at `offset` in buffer view `bv`, checked
    // against the buffer's size.
    // Every step is compared against what is left, never summed first: a count or offset
    // near 2^64 wrapped the sum into a small number and passed (heap overflow).
    const unsigned char* view(int bv, std::size_t offset, int elem, std::size_t count,
                              int& stride) const {
        if (bv < 0 || bv >= int(m_model.bufferViews.size()))
            throw Error("buffer view out of range", m_file, "bufferViews",
                        "< " + std::to_string(m_model.bufferViews.size()), std::to_string(bv));
        const tinygltf::BufferView& v = m_model.bufferViews[std::size_t(bv)];
        if (v.buffer < 0 || std::size_t(v.buffer) >= m_model.buffers.size())
            throw Error("buffer out of range", m_file,
                        "bufferViews[" + std::to_string(bv) + "].buffer",
                        "< " + std::to_string(m_model.buffers.size()), std::to_string(v.buffer));
        const tinygltf::Buffer& b = m_model.buffers[std::size_t(v.buffer)];
        stride = v.byteStride ? int(v.byteStride) : elem;
        const std::size_t size = b.data.size();
        auto past_end = [&](const std::string& what) {
            return Error("accessor reads past the end of its buffer", m_file, m_label,
                         std::to_string(size) + " bytes", what);
        };
        if (stride < elem)
            throw Error("buffer view stride shorter than an element", m_file,
                        "bufferViews[" + std::to_string(bv) + "].byteStride",
                        "at least " + std::to_string(elem) + " bytes", std::to_string(stride));
        if (v.byteOffset > size || offset > size - v.byteOffset)
            throw past_end("view offset " + std::to_string(v.byteOffset) + " + accessor offset " +
                           std::to_string(offset));
        const std::size_t left = size - v.byteOffset - offset;
        if (count && (std::size_t(elem) > left ||
                      count - 1 > (left - std::size_t(elem)) / std::size_t(stride)))
            throw past_end(std::to_string(count) + " elements of " + std::to_string(elem) +
                           " bytes, stride " + std::to_string(stride));
        return b.data.data() + v.byteOffset + offset;
    }
    static double read_int(const unsigned char* p, int type) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return *p;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                return v;
            }
            default:
                return 0;
        }
    }
    double read_component(const unsigned char* p) const {
        switch (m_acc->componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float v;
                std::memcpy(&v, p, 4);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return m_acc->normalized ? *p / 255.0 : *p;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                return m_acc->normalized ? v / 65535.0 : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                std::int8_t v;
                std::memcpy(&v, p, 1);
                return m_acc->normalized ? std::max(v / 127.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t v;
                std::memcpy(&v, p, 2);
                return m_acc->normalized ? std::max(v / 32767.0, -1.0) : v;
            }
            default:
                throw Error("unsupported accessor component type", m_file, m_label,
                            "float or integer", std::to_string(m_acc->componentType));
        }
    }
    const tinygltf::Model& m_model;
    std::string m_file;
    const tinygltf::Accessor* m_acc = nullptr;
    std::string m_label;  // "accessors[3] 'name'", for messages
    const unsigned char* m_base = nullptr;
    int m_stride = 0, m_components = 0;
    std::vector<std::pair<std::size_t, std::vector<double>>> m_sparse;
};

glm::dmat4 local_transform(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());  // column-major, as glTF
    glm::dmat4 t(1.0);
    if (n.translation.size() == 3)
        t = glm::translate(t, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4)
        t = t *
            glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (n.scale.size() == 3) t = glm::scale(t, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return t;
}

// The files a glTF scene may pull in (itself, its .bin buffers): regular files only (a FIFO
// or /dev/stdin named by a buffer's uri would block, /dev/zero never end) of at most this
// many bytes, checked on the file's size before anything is read or allocated.
constexpr std::uint64_t kMaxGltfFileBytes = 1ull << 30;

// tinygltf's file-system callbacks, replaced: its defaults open a file to test that it exists
// (blocking on a FIFO), expand paths with wordexp and read a file of any size. Both go
// through the project's one rule for outside files (input_file.h).
bool gltf_file_exists(const std::string& path, void*) {
    try {
        input_file_size(path, "glTF file", kMaxGltfFileBytes);
        return true;
    } catch (const Error&) {
        return false;
    }
}

std::string gltf_expand_path(const std::string& path, void*) { return path; }

bool gltf_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                    void*) {
    try {
        const std::string text = read_input_file(path, "glTF file", kMaxGltfFileBytes);
        out->assign(text.begin(), text.end());
        return true;
    } catch (const Error& e) {
        if (err) *err += e.what();
        return false;
    }
}

bool gltf_no_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "the scene loader writes no files";
    return false;
}

}  // namespace

Scene load_gltf(const std::string& path, double unit_scale) {
    try {
        input_file_size(path, "glTF scene", kMaxGltfFileBytes);
    } catch (const Error& e) {
        // The reason without its "file '…': " prefix, under the loader's own heading.
        std::string why = e.what();
        const std::string prefix = "file '" + path + "': ";
        if (why.compare(0, prefix.size(), prefix) == 0) why.erase(0, prefix.size());
        throw Error("cannot load glTF scene: " + why, path);
    }
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(
        {&gltf_file_exists, &gltf_expand_path, &gltf_read_file, &gltf_no_write, nullptr});
    tinygltf::Model model;
    std::string err, warn;
    const bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    if (!ok) {
        // tinygltf ends each of its messages with a line break: one line, parts joined.
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        for (char& c : err)
            if (c == '\n') c = ';';
        throw Error("cannot load glTF scene: " + (err.empty() ? std::string("unknown error") : err),
                    path);
    }
    Scene scene;
    // Materials: glTF's default material is used when a primitive names none.
    Material def;
    def.name = "glTF default";
    def.albedo = {1, 1, 1};
    scene.materials.push_back(def);
    for (const auto& m : model.materials) {
        Material mat;
        mat.name = m.name;
        const auto& pbr = m.pbrMetallicRoughness;
        for (int c = 0; c < 3; ++c)
            mat.albedo[std::size_t(c)] = std::clamp(pbr.baseColorFactor[std::size_t(c)], 0.0, 1.0);
        mat.mirror = pbr.metallicFactor >= 0.9 && pbr.roughnessFactor <= 0.1;
        scene.materials.push_back(mat);
    }
    std::vector<int> roots;
    if (model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size())) {
        roots = model.scenes[std::size_t(model.defaultScene)].nodes;
    } else if (!model.scenes.empty()) {
        for (const auto& s : model.scenes)
            roots.insert(roots.end(), s.nodes.begin(), s.nodes.end());
    } else {
        // No scenes at all: every node that is nobody's child.
        std::vector<bool> child(model.nodes.size(), false);
        for (const auto& n : model.nodes)
            for (int c : n.children) {
                if (c < 0 || c >= int(model.nodes.size()))
                    throw Error("node index out of range", path, "nodes[].children",
                                "< " + std::to_string(model.nodes.size()), std::to_string(c));
                child[std::size_t(c)] = true;
            }
        for (std::size_t i = 0; i < model.nodes.size(); ++i)
            if (!child[i]) roots.push_back(int(i));
    }
    std::vector<std::pair<int, glm::dmat4>> stack;
    for (int r : roots) stack.emplace_back(r, glm::dmat4(1.0));
    // glTF's nodes form a forest (glTF 2.0 §3.5.3: no cycles, one parent per node): a node
    // reached twice is refused (a cycle once looped a million times, copying its mesh).
    std::vector<char> visited(model.nodes.size(), 0);
    while (!stack.empty()) {
        const auto [ni, parent] = stack.back();
        stack.pop_back();
        if (ni < 0 || ni >= int(model.nodes.size()))
            throw Error("node index out of range", path, "nodes",
                        "< " + std::to_string(model.nodes.size()), std::to_string(ni));
        if (visited[std::size_t(ni)]++)
            throw Error("the node hierarchy is not a tree", path,
                        "nodes[" + std::to_string(ni) + "]",
                        "each node reached once (no cycles, one parent)", "reached twice");
        const tinygltf::Node& node = model.nodes[std::size_t(ni)];
        const glm::dmat4 world = parent * local_transform(node);
        if (node.extras.Has("nearfield")) {
            const auto& nf = node.extras.Get("nearfield");
            if (scene.has_luminaire)
                throw Error(
                    "more than one node places a luminaire; one luminaire per scene is supported",
                    path, "nodes[" + std::to_string(ni) + "].extras.nearfield", "one such node",
                    "a second one");
            scene.has_luminaire = true;
            if (nf.Has("file")) {
                if (!nf.Get("file").IsString())
                    throw Error("the luminaire's file must be a string", path,
                                "nodes[" + std::to_string(ni) + "].extras.nearfield.file",
                                "a path to a .nfl file", "another JSON type");
                std::string f = nf.Get("file").Get<std::string>();
                // A relative path is relative to the glTF file, as glTF's own URIs are.
                const auto slash = path.find_last_of('/');
                if (!f.empty() && f[0] != '/' && slash != std::string::npos)
                    f = path.substr(0, slash + 1) + f;
                scene.luminaire_file = f;
            }
            // The light field is in metres: the node's rotation and translation place it, a
            // scale in the hierarchy does not resize the luminaire.
            glm::dmat4 w = world;
            for (int c = 0; c < 3; ++c) {
                const double len = glm::length(glm::dvec3(w[c]));
                if (!(len > 0) || !std::isfinite(len))
                    throw Error("the luminaire node's transform is singular", path,
                                "nodes[" + std::to_string(ni) + "]");
                w[c] = glm::dvec4(glm::dvec3(w[c]) / len, 0.0);
            }
            w[3] = glm::dvec4(glm::dvec3(w[3]) * unit_scale, 1.0);
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    scene.luminaire_to_world[std::size_t(r * 4 + c)] = w[c][r];
        }
        if (node.mesh >= 0) {
            if (node.mesh >= int(model.meshes.size()))
                throw Error("mesh index out of range", path,
                            "nodes[" + std::to_string(ni) + "].mesh",
                            "< " + std::to_string(model.meshes.size()), std::to_string(node.mesh));
            const tinygltf::Mesh& mesh = model.meshes[std::size_t(node.mesh)];
            for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
                const tinygltf::Primitive& prim = mesh.primitives[pi];
                const std::string where = "meshes[" + std::to_string(node.mesh) + "]" +
                                          (mesh.name.empty() ? "" : " '" + mesh.name + "'") +
                                          " primitive " + std::to_string(pi);
                if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
                    throw Error("only triangle primitives are supported", path, where,
                                "mode 4 (TRIANGLES)", std::to_string(prim.mode));
                auto pos_it = prim.attributes.find("POSITION");
                if (pos_it == prim.attributes.end())
                    throw Error("primitive has no POSITION", path, where);
                const AccessorReader pos(model, pos_it->second, path, 3);
                std::vector<Vec3> v(pos.count());
                for (std::size_t i = 0; i < v.size(); ++i) {
                    double p[4] = {0, 0, 0, 0};
                    pos.get(i, p);
                    const glm::dvec4 w = world * glm::dvec4(p[0], p[1], p[2], 1.0);
                    v[i] = {w.x * unit_scale, w.y * unit_scale, w.z * unit_scale};
                    if (!std::isfinite(v[i].x) || !std::isfinite(v[i].y) || !std::isfinite(v[i].z))
                        throw Error("vertex is not finite", path,
                                    where + " vertex " + std::to_string(i), "finite coordinates",
                                    message_number(p[0]) + ", " + message_number(p[1]) + ", " +
                                        message_number(p[2]));
                }
                std::vector<std::uint32_t> idx;
                if (prim.indices >= 0) {
                    const AccessorReader ir(model, prim.indices, path, 1);
                    // glTF 2.0 §3.7.2.1: indices are unsigned bytes, shorts or ints.
                    const int ct = model.accessors[std::size_t(prim.indices)].componentType;
                    if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                        throw Error("indices must be unsigned integers", path, where + " indices",
                                    "component type 5121, 5123 or 5125", std::to_string(ct));
                    for (std::size_t i = 0; i < ir.count(); ++i) idx.push_back(ir.get_index(i));
                } else {
                    for (std::size_t i = 0; i < v.size(); ++i) idx.push_back(std::uint32_t(i));
                }
                const int surface = int(scene.surfaces.size());
                if (prim.material >= int(model.materials.size()))
                    throw Error("material index out of range", path, where + " material",
                                std::to_string(model.materials.size()) +
                                    " materials in the file (indices from 0)",
                                std::to_string(prim.material));
                const int mat = prim.material >= 0 ? prim.material + 1 : 0;
                scene.surfaces.push_back({node.name.empty() ? mesh.name : node.name, mat});
                for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
                    for (int k = 0; k < 3; ++k)
                        if (idx[t + std::size_t(k)] >= v.size())
                            throw Error("index out of range", path,
                                        where + " triangle " + std::to_string(t / 3),
                                        "< " + std::to_string(v.size()),
                                        std::to_string(idx[t + std::size_t(k)]));
                    Triangle tri{v[idx[t]], v[idx[t + 1]], v[idx[t + 2]], mat, surface};
                    const Vec3 e1 = tri.b - tri.a, e2 = tri.c - tri.a;
                    const Vec3 n{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z,
                                 e1.x * e2.y - e1.y * e2.x};
                    const double scale = std::max(dot(e1, e1), dot(e2, e2));
                    if (!(dot(n, n) > 1e-24 * scale * scale))
                        throw Error("degenerate triangle (zero area)", path,
                                    where + " triangle " + std::to_string(t / 3),
                                    "three distinct, non-collinear corners", "zero area");
                    scene.triangles.push_back(tri);
                }
            }
        }
        for (int c : node.children) stack.emplace_back(c, world);
    }
    return scene;
}

Scene wall_scene(double d, double half_angle_deg) {
    if (!(d > 0) || !std::isfinite(d))
        throw InvalidArgument("wall distance", "a finite distance > 0 m", std::to_string(d));
    Scene s;
    Material wall;
    wall.name = "wall";
    wall.albedo = {1, 1, 1};
    s.materials = {wall};
    s.surfaces = {{"wall", 0}};
    const double h = d * std::tan(half_angle_deg * M_PI / 180.0);
    const Vec3 a{-h, -h, d}, b{h, -h, d}, c{h, h, d}, e{-h, h, d};
    s.triangles = {{a, b, c, 0, 0}, {a, c, e, 0, 0}};
    s.has_luminaire = true;
    return s;
}

}  // namespace nearfield

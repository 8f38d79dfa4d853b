#pragma once
// Private: a Scene's triangles in an Embree 3 scene, and the first hit along a ray. One
// device per instance; its errors are exceptions (plugins/common/embree_device.h).
#include <embree3/rtcore.h>

#include <cmath>
#include <string>

#include "embree_device.h"
#include "nearfield/error.h"
#include "nearfield/renderer/scene.h"

namespace nearfield::detail {

class EmbreeScene {
  public:
    explicit EmbreeScene(const Scene& scene) : m_device(nullptr) {
        if (scene.triangles.empty()) throw Error("the scene has no triangles", {}, "scene");
        m_scene = rtcNewScene(m_device.get());
        m_device.check("creating the Embree scene");
        try {
            add_triangles(scene);
            rtcCommitScene(m_scene);
            m_device.check("building the Embree scene (" + std::to_string(scene.triangles.size()) +
                           " triangles)");
        } catch (...) {
            rtcReleaseScene(m_scene);
            throw;
        }
    }
    ~EmbreeScene() { rtcReleaseScene(m_scene); }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// Throws the first error Embree reported while tracing (the traversal itself cannot
    /// throw: callers check after a pass).
    void check(const std::string& step) const { m_device.check(step); }

    /// Whether Embree takes the ray: origin and direction within ±1.8e18 as floats (its
    /// ray.valid(): FLT_LARGE = 1.844e18). Embree asserts (aborts the process) on any
    /// other; such a ray hits nothing here instead, whatever upstream let it through (a
    /// luminaire placed at 1.8e19 m aborted `render --scene`).
    static bool takes(Vec3 o, Vec3 d) noexcept {
        constexpr float kLarge = 1.8e18f;
        const float v[6] = {float(o.x), float(o.y), float(o.z), float(d.x), float(d.y), float(d.z)};
        for (float x : v)
            if (!(std::fabs(x) <= kLarge)) return false;
        return true;
    }

    /// First triangle hit along o + t·d, t > tnear: its index and t; false for a miss.
    bool intersect(Vec3 o, Vec3 d, float tnear, unsigned& triangle, double& t) const noexcept {
        if (!takes(o, d)) return false;
        RTCRayHit rh;
        rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
        rh.ray.dir_x = float(d.x), rh.ray.dir_y = float(d.y), rh.ray.dir_z = float(d.z);
        rh.ray.tnear = tnear, rh.ray.tfar = 1e30f, rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0,
        rh.ray.time = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(m_scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
        triangle = rh.hit.primID;
        t = double(rh.ray.tfar);
        return true;
    }

    /// Eight rays at once (rtcIntersect8, SoA packet aligned to 32 bytes as Embree asks):
    /// for each active lane, hit[k] and if so its triangle and t; inactive lanes untouched
    /// but hit[k] = false.
    void intersect8(const Vec3* o, const Vec3* d, const float* tnear, const bool* active,
                    unsigned* triangle, double* t, bool* hit) const noexcept {
        alignas(32) RTCRayHit8 rh;
        alignas(32) int valid[8];
        for (int k = 0; k < 8; ++k) {
            valid[k] = active[k] && takes(o[k], d[k]) ? -1 : 0;
            rh.ray.org_x[k] = float(o[k].x), rh.ray.org_y[k] = float(o[k].y),
            rh.ray.org_z[k] = float(o[k].z);
            rh.ray.dir_x[k] = float(d[k].x), rh.ray.dir_y[k] = float(d[k].y),
            rh.ray.dir_z[k] = float(d[k].z);
            rh.ray.tnear[k] = tnear[k], rh.ray.tfar[k] = 1e30f, rh.ray.mask[k] = 0xFFFFFFFFu,
            rh.ray.flags[k] = 0, rh.ray.time[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        rtcIntersect8(valid, m_scene, &ctx, &rh);
        for (int k = 0; k < 8; ++k) {
            hit[k] = valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            if (hit[k]) triangle[k] = rh.hit.primID[k], t[k] = double(rh.ray.tfar[k]);
        }
    }

  private:
    void add_triangles(const Scene& scene) {
        RTCGeometry g = rtcNewGeometry(m_device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
        m_device.check("creating the Embree triangle geometry");
        const std::size_t nt = scene.triangles.size();
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * nt));
        auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
        if (!v || !ix) {
            rtcReleaseGeometry(g);
            m_device.check("allocating the buffers of " + std::to_string(nt) + " triangles");
            throw Error("Embree gave no buffer", {}, "triangles", "vertex and index buffers",
                        std::to_string(nt) + " triangles");
        }
        for (std::size_t t = 0; t < nt; ++t) {
            const Vec3 p[3] = {scene.triangles[t].a, scene.triangles[t].b, scene.triangles[t].c};
            for (std::size_t k = 0; k < 3; ++k) {
                v[9 * t + 3 * k] = float(p[k].x);
                v[9 * t + 3 * k + 1] = float(p[k].y);
                v[9 * t + 3 * k + 2] = float(p[k].z);
                ix[3 * t + k] = unsigned(3 * t + k);
            }
        }
        rtcCommitGeometry(g);
        rtcAttachGeometry(m_scene, g);
        rtcReleaseGeometry(g);
    }

    mutable EmbreeDevice m_device;
    RTCScene m_scene = nullptr;
};

}  // namespace nearfield::detail

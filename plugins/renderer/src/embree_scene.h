#pragma once
// Private: a Scene's triangles in an Embree 3 scene, and the first hit along a ray. One
// device per instance, its error callback registered once.
#include <embree3/rtcore.h>

#include <cstdio>

#include "nearfield/error.h"
#include "nearfield/renderer/scene.h"

namespace nearfield::detail {

class EmbreeScene {
  public:
    explicit EmbreeScene(const Scene& scene) {
        if (scene.triangles.empty()) throw Error("the scene has no triangles", {}, "scene");
        m_device = rtcNewDevice(nullptr);
        if (!m_device) throw Error("cannot create an Embree device");
        rtcSetDeviceErrorFunction(
            m_device,
            [](void*, RTCError code, const char* str) {
                std::fprintf(stderr, "nearfield: Embree error %d: %s\n", int(code), str ? str : "");
            },
            nullptr);
        m_scene = rtcNewScene(m_device);
        RTCGeometry g = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
        const std::size_t nt = scene.triangles.size();
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * nt));
        auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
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
        rtcCommitScene(m_scene);
    }
    ~EmbreeScene() {
        rtcReleaseScene(m_scene);
        rtcReleaseDevice(m_device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// First triangle hit along o + t·d, t > tnear: its index and t; false for a miss.
    bool intersect(Vec3 o, Vec3 d, float tnear, unsigned& triangle, double& t) const noexcept {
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
            valid[k] = active[k] ? -1 : 0;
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
            hit[k] = active[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            if (hit[k]) triangle[k] = rh.hit.primID[k], t[k] = double(rh.ray.tfar[k]);
        }
    }

  private:
    RTCDevice m_device = nullptr;
    RTCScene m_scene = nullptr;
};

}  // namespace nearfield::detail

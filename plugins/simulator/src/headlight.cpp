// The procedural low-beam headlight: filament, shield and a parabolic mirror traced with
// Embree 3. Geometry in metres, luminaire frame (filament near the origin, beam along +z).
#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "embree_device.h"
#include "nearfield/error.h"
#include "nearfield/simulator/luminaire.h"

namespace nearfield {

namespace {

constexpr double kFocal = 0.020;  // paraboloid z = r²/(4f) − f, focus at the origin
constexpr double kRim = 0.080;    // aperture radius
constexpr double kHole = 0.012;   // bulb hole at the vertex
constexpr double kFilamentZ0 = 0.001, kFilamentZ1 = 0.006;  // axial filament in front of the focus
constexpr double kFilamentR = 0.0007;
constexpr double kShieldR = 0.0025, kShieldZ0 = -0.002, kShieldZ1 = 0.008;
// The shield covers azimuths [kShieldA0, kShieldA1] (below the filament, y < 0), minus a
// 15° wedge on the +x side where the cut-off rises.
constexpr double kShieldA0 = M_PI, kShieldA1 = 2 * M_PI - 15.0 * M_PI / 180.0;

class Headlight : public Luminaire {
  public:
    explicit Headlight(double flux)
        : m_flux(flux), m_device("threads=1") {  // the rig runs its own threads
        m_scene = rtcNewScene(m_device.get());
        m_device.check("creating the headlight's Embree scene");
        try {
            m_mirror = add_mesh(mirror_mesh());
            m_shield = add_mesh(shield_mesh());
            rtcCommitScene(m_scene);
            m_device.check("building the headlight's Embree scene");
        } catch (...) {
            rtcReleaseScene(m_scene);
            throw;
        }
    }
    ~Headlight() override { rtcReleaseScene(m_scene); }
    double flux() const override { return m_flux; }
    int dimensions() const override { return 4; }
    double radius() const override { return std::hypot(kRim, kRim * kRim / (4 * kFocal) - kFocal); }
    bool has_direct_irradiance() const override { return false; }
    double wall_irradiance(Vec3) const override {
        throw Error("the headlight has no closed form: its ground truth is traced");
    }
    std::string describe_json() const override {
        return "{\"type\":\"headlight\",\"flux_w\":" + std::to_string(m_flux) +
               ",\"focal_m\":0.02,\"aperture_radius_m\":0.08,\"filament\":\"axial, z 1-6 mm, r 0.7 "
               "mm\","
               "\"shield\":\"below the filament, 15 deg wedge open below +x\"}";
    }

    bool emit(const double* u, Ray& out) const override {
        // Lambertian point on the filament's lateral surface.
        const double z = kFilamentZ0 + u[0] * (kFilamentZ1 - kFilamentZ0), a = 2 * M_PI * u[1];
        const Vec3 n{std::cos(a), std::sin(a), 0};
        const Vec3 t1{-std::sin(a), std::cos(a), 0}, t2{0, 0, 1};
        const double s = std::sqrt(u[2]), b = 2 * M_PI * u[3], c = std::sqrt(1 - u[2]);
        Vec3 d = c * n + (s * std::cos(b)) * t1 + (s * std::sin(b)) * t2;
        Vec3 o{kFilamentR * n.x, kFilamentR * n.y, z};
        bool reflected = false;
        for (int bounce = 0; bounce < 4; ++bounce) {
            RTCRayHit rh = ray_hit(o, d);
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            rtcIntersect1(m_scene, &ctx, &rh);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
                if (!reflected) return false;  // direct light: stopped by the bulb cap
                out = {o, d};
                return true;
            }
            if (rh.hit.geomID == m_shield) return false;
            // Mirror: reflect about the paraboloid's analytic normal at the hit point (the
            // facets only locate the hit; their flat normals would facet the beam).
            const Vec3 p = o + double(rh.ray.tfar) * d;
            const Vec3 nn = normalize(Vec3{-p.x / (2 * kFocal), -p.y / (2 * kFocal), 1.0});
            d = d - (2 * dot(d, nn)) * nn;
            o = p;
            reflected = true;
        }
        return false;
    }

    bool has_radiance() const override { return true; }
    // The camera's ray traced back: its first hit must be the mirror (the light that leaves
    // without a reflection is stopped by the bulb cap, and the shield absorbs), then, after
    // each reflection, the filament's lateral surface before anything else: the filament's
    // radiance, that of a uniform Lambertian surface, Φ / (π · 2π r (z1 − z0)); the mirror
    // reflects all (as emit()). At most emit()'s 4 bounces.
    double radiance_seen(Vec3 eye, Vec3 view) const override {
        Vec3 o = eye, d = normalize(view);
        for (int bounce = 0; bounce < 4; ++bounce) {
            RTCRayHit rh = ray_hit(o, d);
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            rtcIntersect1(m_scene, &ctx, &rh);
            const double t_scene = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID
                                       ? std::numeric_limits<double>::infinity()
                                       : double(rh.ray.tfar);
            if (bounce > 0 && filament_hit(o, d) < t_scene) return filament_radiance();
            if (rh.hit.geomID != m_mirror) return 0.0;  // shield, or out of the lamp
            const Vec3 p = o + t_scene * d;
            const Vec3 nn = normalize(Vec3{-p.x / (2 * kFocal), -p.y / (2 * kFocal), 1.0});
            d = d - (2 * dot(d, nn)) * nn;
            o = p;
        }
        return 0.0;
    }

  private:
    double filament_radiance() const {
        return m_flux / (M_PI * 2 * M_PI * kFilamentR * (kFilamentZ1 - kFilamentZ0));
    }
    // The distance along o + t·d (d unit) to the filament's lateral surface, hit from
    // outside (t > 1e-6), or infinity.
    static double filament_hit(Vec3 o, Vec3 d) {
        const double a = d.x * d.x + d.y * d.y;
        if (a < 1e-300) return std::numeric_limits<double>::infinity();
        const double b = o.x * d.x + o.y * d.y, c = o.x * o.x + o.y * o.y - kFilamentR * kFilamentR;
        const double disc = b * b - a * c;
        if (c <= 0 || disc < 0) return std::numeric_limits<double>::infinity();
        const double t = (-b - std::sqrt(disc)) / a;
        const double z = o.z + t * d.z;
        return t > 1e-6 && z >= kFilamentZ0 && z <= kFilamentZ1
                   ? t
                   : std::numeric_limits<double>::infinity();
    }
    static RTCRayHit ray_hit(Vec3 o, Vec3 d) {
        RTCRayHit rh;
        rh.ray.org_x = float(o.x);
        rh.ray.org_y = float(o.y);
        rh.ray.org_z = float(o.z);
        rh.ray.dir_x = float(d.x);
        rh.ray.dir_y = float(d.y);
        rh.ray.dir_z = float(d.z);
        rh.ray.tnear = 1e-6f;
        rh.ray.tfar = 1e3f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.flags = 0;
        rh.ray.time = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        return rh;
    }

    struct Mesh {
        std::vector<float> v;
        std::vector<unsigned> i;
    };

    static Mesh mirror_mesh() {
        Mesh m;
        const int rings = 96, seg = 384;
        for (int r = 0; r <= rings; ++r) {
            const double rad = kHole + (kRim - kHole) * r / rings;
            for (int s = 0; s < seg; ++s) {
                const double a = 2 * M_PI * s / seg;
                m.v.insert(m.v.end(), {float(rad * std::cos(a)), float(rad * std::sin(a)),
                                       float(rad * rad / (4 * kFocal) - kFocal)});
            }
        }
        for (int r = 0; r < rings; ++r)
            for (int s = 0; s < seg; ++s) {
                const unsigned a = unsigned(r * seg + s), b = unsigned(r * seg + (s + 1) % seg);
                m.i.insert(m.i.end(), {a, b, a + seg, b, b + seg, a + seg});
            }
        return m;
    }

    static Mesh shield_mesh() {
        Mesh m;
        const int seg = 64, rows = 8;
        for (int r = 0; r <= rows; ++r)
            for (int s = 0; s <= seg; ++s) {
                const double a = kShieldA0 + (kShieldA1 - kShieldA0) * s / seg;
                const double z = kShieldZ0 + (kShieldZ1 - kShieldZ0) * r / rows;
                m.v.insert(m.v.end(), {float(kShieldR * std::cos(a)), float(kShieldR * std::sin(a)),
                                       float(z)});
            }
        for (int r = 0; r < rows; ++r)
            for (int s = 0; s < seg; ++s) {
                const unsigned a = unsigned(r * (seg + 1) + s), b = a + 1;
                m.i.insert(m.i.end(), {a, b, a + seg + 1, b, b + seg + 1, a + seg + 1});
            }
        return m;
    }

    unsigned add_mesh(const Mesh& mesh) {
        RTCGeometry g = rtcNewGeometry(m_device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
        m_device.check("creating a headlight mesh");
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.v.size() / 3));
        auto* i = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), mesh.i.size() / 3));
        if (!v || !i) {
            rtcReleaseGeometry(g);
            m_device.check("allocating a headlight mesh's buffers");
            throw Error("Embree gave no buffer for a headlight mesh");
        }
        std::copy(mesh.v.begin(), mesh.v.end(), v);
        std::copy(mesh.i.begin(), mesh.i.end(), i);
        rtcCommitGeometry(g);
        const unsigned id = rtcAttachGeometry(m_scene, g);
        rtcReleaseGeometry(g);
        return id;
    }

    double m_flux;
    detail::EmbreeDevice m_device;
    RTCScene m_scene = nullptr;
    unsigned m_mirror = 0, m_shield = 0;
};

}  // namespace

std::unique_ptr<Luminaire> make_headlight(double flux_w) {
    if (!(flux_w > 0) || !std::isfinite(flux_w))
        throw InvalidArgument("flux", "finite value > 0 W", std::to_string(flux_w));
    return std::make_unique<Headlight>(flux_w);
}

}  // namespace nearfield

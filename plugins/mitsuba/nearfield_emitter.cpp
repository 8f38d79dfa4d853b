/// \file nearfield_emitter.cpp
/// The Mitsuba 3 emitter ``nearfield`` for the scalar variants, in C++: the same light as
/// python/nearfield/mitsuba.py's emitter (whose comment documents the parameters and the
/// emitting surface), without a Python round trip per sample (~100 µs, issue 29).
///
/// Built against the Mitsuba wheel's own headers and libraries (plugins/mitsuba/
/// CMakeLists.txt) and registered with Mitsuba's plugin manager at run time by
/// nearfield.mitsuba.register(), which loads this library with ctypes and calls
/// nearfield_mitsuba_register(variant). Vectorized variants keep the Python emitter: it
/// makes one batched SDK call a wavefront, which costs what this one costs a sample.
///
/// Mitsuba's scalar types are floats; the SDK computes in doubles: points and directions
/// are converted at the boundary, nothing else is.

#include <mitsuba/core/plugin.h>
#include <mitsuba/core/properties.h>
#include <mitsuba/core/transform.h>
#include <mitsuba/render/emitter.h>
#include <mitsuba/render/interaction.h>
#include <mitsuba/render/records.h>

#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "nearfield/light_field.h"
#include "nearfield/light_source.h"
#include "nearfield/transform.h"

#ifndef NEARFIELD_MITSUBA_VERSION
#error "NEARFIELD_MITSUBA_VERSION (the Mitsuba version compiled against) is set by CMake"
#endif

NAMESPACE_BEGIN(mitsuba)

template <typename Float, typename Spectrum>
class NearfieldEmitter final : public Emitter<Float, Spectrum> {
  public:
    MI_IMPORT_BASE(Emitter, m_flags)
    MI_IMPORT_TYPES()

    explicit NearfieldEmitter(const Properties& props) : Base(props) {
        if (!props.has_property("filename"))
            Throw("nearfield emitter: the parameter 'filename' (a .nfl file) is required");
        m_filename = std::string(props.get<std::string_view>("filename"));
        const std::string sampler(props.get<std::string_view>("sampler", "exact"));
        m_surface = props.get<bool>("surface", false);
        std::array<double, 16> matrix{};
        for (int i = 0; i < 4; ++i) matrix[std::size_t(5 * i)] = 1;
        if (props.has_property("to_world")) {
            ScalarAffineTransform4f t = props.get<ScalarAffineTransform4f>("to_world");
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) matrix[std::size_t(4 * r + c)] = double(t.matrix(r, c));
        }
        try {
            auto lf = std::make_shared<const nearfield::LightField>(
                nearfield::LightField::load(m_filename));
            if (lf->channels() != 1)
                Throw(
                    "nearfield emitter: %s: %d channels; this plugin renders single-channel files "
                    "only",
                    m_filename, lf->channels());
            if (!lf->nonnegative())
                Log(Warn,
                    "nearfield emitter: %s is a signed light field (the exact dual): its negative "
                    "radiance "
                    "makes every estimate noisy (~1e4 x a non-negative file's variance); convert "
                    "it with "
                    "--nonnegative for rendering",
                    m_filename);
            nearfield::LiSamplerSettings li;
            li.method = nearfield::li_sampling(sampler);
            m_ls = std::make_unique<nearfield::LightSource>(
                std::move(lf), 0, nearfield::LuminaireTransform::from_matrix(matrix), li);
        } catch (const std::exception& e) {
            Throw("nearfield emitter: %s", e.what());
        }
        m_flags = +(m_surface ? EmitterFlags::Surface : EmitterFlags::DeltaPosition);
        m_area = m_ls->surface().area();
        const std::array<double, 6> b = m_ls->bounds();
        m_bbox = ScalarBoundingBox3f(ScalarPoint3f(float(b[0]), float(b[1]), float(b[2])),
                                     ScalarPoint3f(float(b[3]), float(b[4]), float(b[5])));
    }

    // -- next-event estimation -----------------------------------------------------------

    std::pair<DirectionSample3f, Spectrum> sample_direction(const Interaction3f& it,
                                                            const Point2f& sample,
                                                            Mask active) const override {
        DirectionSample3f ds = dr::zeros<DirectionSample3f>();
        ds.time = it.time;
        ds.emitter = this;
        ds.delta = !m_surface;
        if (!active) return {ds, Spectrum(0.f)};
        const double u[2] = {double(sample.x()), double(sample.y())};
        const nearfield::LiSample q = m_ls->sample_li(vec(it.p), u);
        if (!(q.pdf > 0)) return {ds, Spectrum(0.f)};
        ds.p = point(q.point);
        ds.n = normal();
        ds.d = vector(q.wi);
        ds.dist = Float(q.distance);
        ds.pdf = Float(q.pdf);
        return {ds, Spectrum(Float(q.radiance / q.pdf))};
    }

    Float pdf_direction(const Interaction3f& it, const DirectionSample3f& ds,
                        Mask active) const override {
        return active ? Float(m_ls->pdf_li(vec(it.p), vec(ds.d))) : Float(0.f);
    }

    Spectrum eval_direction(const Interaction3f& it, const DirectionSample3f& ds,
                            Mask active) const override {
        return active ? Spectrum(Float(m_ls->li(vec(it.p), vec(ds.d)))) : Spectrum(0.f);
    }

    // -- the emitting surface ------------------------------------------------------------

    /// The radiance a ray sees where it hits the surface: the light leaving si.p towards
    /// the ray's origin (si.wi, local).
    Spectrum eval(const SurfaceInteraction3f& si, Mask active) const override {
        if (!m_surface || !active) return Spectrum(0.f);
        return Spectrum(Float(leaving(vec(si.p), vec(si.to_world(si.wi)))));
    }

    /// A point of S, uniform by area (the particle tracer's visible-emitter step).
    std::pair<PositionSample3f, Float> sample_position(Float time, const Point2f& sample,
                                                       Mask active) const override {
        const nearfield::EmittingSurface s = m_ls->surface();
        PositionSample3f ps = dr::zeros<PositionSample3f>();
        ps.p = point(s.corner + double(sample.x()) * s.edge_u + double(sample.y()) * s.edge_v);
        ps.n = normal();
        ps.uv = sample;
        ps.time = time;
        ps.delta = false;
        const bool on = active && m_surface;
        ps.pdf = on ? Float(1 / m_area) : Float(0.f);
        return {ps, on ? Float(m_area) : Float(0.f)};
    }

    Float pdf_position(const PositionSample3f& /*ps*/, Mask active) const override {
        return active && m_surface ? Float(1 / m_area) : Float(0.f);
    }

    /// No wavelengths to draw in an RGB variant; the weight is the radiance
    /// leaving si.p towards si.wi (world, as the particle tracer sets it).
    std::pair<Wavelength, Spectrum> sample_wavelengths(const SurfaceInteraction3f& si,
                                                       Float /*sample*/,
                                                       Mask active) const override {
        const bool on = active && m_surface;
        return {Wavelength(), on ? Spectrum(Float(leaving(vec(si.p), vec(si.wi)))) : Spectrum(0.f)};
    }

    // -- light tracing -------------------------------------------------------------------

    std::pair<Ray3f, Spectrum> sample_ray(Float time, Float sample1, const Point2f& sample2,
                                          const Point2f& sample3, Mask active) const override {
        const double u[5] = {double(sample1), double(sample2.x()), double(sample2.y()),
                             double(sample3.x()), double(sample3.y())};
        nearfield::LeSample e;
        m_ls->sample_le(u, 1, &e);
        // The origin lies on S; the ray starts a hair beyond it so that it does not hit
        // the emitting surface itself (the lamp's shape in nearfield.mitsuba.lamp()).
        const nearfield::Vec3 o = e.ray.origin + 1e-6 * e.ray.direction;
        Ray3f ray(point(o), vector(e.ray.direction), time, Wavelength());
        return {ray, active ? Spectrum(Float(e.weight)) : Spectrum(0.f)};
    }

    ScalarBoundingBox3f bbox() const override { return m_bbox; }

    std::string to_string() const override {
        return "NearfieldEmitter[filename='" + m_filename +
               "', power=" + std::to_string(m_ls->power()) + ", native]";
    }

    MI_DECLARE_CLASS(NearfieldEmitter)

  private:
    static nearfield::Vec3 vec(const Point3f& p) {
        return {double(p.x()), double(p.y()), double(p.z())};
    }
    static nearfield::Vec3 vec(const Vector3f& v) {
        return {double(v.x()), double(v.y()), double(v.z())};
    }
    static Point3f point(nearfield::Vec3 p) { return Point3f(Float(p.x), Float(p.y), Float(p.z)); }
    static Vector3f vector(nearfield::Vec3 v) {
        return Vector3f(Float(v.x), Float(v.y), Float(v.z));
    }
    Normal3f normal() const {
        const nearfield::Vec3 n = m_ls->surface().normal;
        return Normal3f(Float(n.x), Float(n.y), Float(n.z));
    }
    /// li of the light leaving point p of S in direction d.
    double leaving(nearfield::Vec3 p, nearfield::Vec3 d) const {
        return m_ls->li(p + 0.01 * d, -1.0 * d);
    }

    std::string m_filename;
    std::unique_ptr<nearfield::LightSource> m_ls;
    bool m_surface = false;
    double m_area = 0;
    ScalarBoundingBox3f m_bbox;
};

NAMESPACE_END(mitsuba)

namespace {

template <typename Spectrum>
mitsuba::ref<mitsuba::Object> instantiate(void*, const mitsuba::Properties& props) {
    return new mitsuba::NearfieldEmitter<float, Spectrum>(props);
}

void release(void*) {}

std::string g_error;  // the last entry point's error (nearfield_mitsuba_error)

/// Mitsuba's own point light (at the origin), created by Mitsuba's plugin code and sampled
/// from here: true when the record it fills reads back right in this library's layout of it.
/// Dr.Jit's scalar vectors are packets whose padding depends on compile flags
/// (CMakeLists.txt): a library compiled without Mitsuba's reads every field shifted. No
/// property is set (a Properties::set of a double vector in a wrong layout crashes).
template <typename Spectrum>
bool layout_probe(const std::string& variant) {
    using Float = float;
    using Emitter = mitsuba::Emitter<Float, Spectrum>;
    using Interaction3f = mitsuba::Interaction<Float, Spectrum>;
    mitsuba::ref<mitsuba::Object> obj = mitsuba::PluginManager::instance()->create_object(
        mitsuba::Properties("point"), variant, mitsuba::ObjectType::Emitter);
    const auto* em = dynamic_cast<const Emitter*>(obj.get());
    if (!em) return false;
    Interaction3f it = drjit::zeros<Interaction3f>();
    it.p = mitsuba::Point<Float, 3>(1, 2, 2);  // 3 m from the light
    const auto [ds, weight] = em->sample_direction(it, mitsuba::Point<Float, 2>(0.5f, 0.5f), true);
    (void)weight;
    const auto near = [](float a, float b) { return std::abs(a - b) < 1e-5f; };
    return near(ds.p.x(), 0) && near(ds.p.y(), 0) && near(ds.p.z(), 0) &&
           near(ds.d.x(), -1.f / 3) && near(ds.d.y(), -2.f / 3) && near(ds.d.z(), -2.f / 3) &&
           near(ds.dist, 3) && near(ds.pdf, 1) && bool(ds.delta);
}

}  // namespace

// The entry points nearfield.mitsuba calls through ctypes (C linkage, exported).
#define NEARFIELD_MITSUBA_API extern "C" __attribute__((visibility("default")))

/// The Mitsuba version this library was compiled against ("3.9.1"): it is bound to that
/// version's ABI.
NEARFIELD_MITSUBA_API const char* nearfield_mitsuba_version() { return NEARFIELD_MITSUBA_VERSION; }

/// The last entry point's error message, "" when none.
NEARFIELD_MITSUBA_API const char* nearfield_mitsuba_error() { return g_error.c_str(); }

/// 0 when Mitsuba's own records read back right in this library's layout (layout_probe) in
/// `variant`, 1 when they do not or the variant is not this library's (do not register
/// it), 2 when the probe threw (nearfield_mitsuba_error()).
NEARFIELD_MITSUBA_API int nearfield_mitsuba_probe(const char* variant) {
    try {
        g_error.clear();
        const std::string v = variant ? variant : "";
        if (v == "scalar_rgb") return layout_probe<mitsuba::Color<float, 3>>(v) ? 0 : 1;
        return 1;
    } catch (const std::exception& e) {
        g_error = e.what();
        return 2;
    }
}

/// Registers the emitter ``nearfield`` in `variant` with Mitsuba's plugin manager:
/// "scalar_rgb", the wheel's one scalar variant that is not spectral (the spectral ones keep
/// the Python emitter). Returns 0, 1 for a variant this library does not provide, 2 when
/// registration threw (nearfield_mitsuba_error()).
NEARFIELD_MITSUBA_API int nearfield_mitsuba_register(const char* variant) {
    try {
        g_error.clear();
        const std::string v = variant ? variant : "";
        if (v != "scalar_rgb") return 1;
        mitsuba::PluginManager::instance()->register_plugin(
            "nearfield", v, mitsuba::ObjectType::Emitter, &instantiate<mitsuba::Color<float, 3>>,
            &release, nullptr);
        return 0;
    } catch (const std::exception& e) {
        g_error = e.what();
        return 2;
    }
}

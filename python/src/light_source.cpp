// LightSource (light_source.h) and LuminaireTransform (transform.h): next-event estimation,
// emitted rays, bounds and the luminaire's placement in a renderer's world. Batched calls
// take (N, 3) and (N, k) arrays and return result classes of arrays.
#include "nearfield/light_source.h"

#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "bindings.h"
#include "nearfield/threads.h"
#include "nearfield/transform.h"

namespace nearfield::python {

namespace {

// N samples of sample_li as arrays (the fields of LiSample, one row each).
struct LiSamples {
    py::array_t<double> point, wi, distance, radiance, pdf;
};

// N samples of sample_le as arrays (the fields of LeSample, one row each).
struct LeSamples {
    py::array_t<double> origin, direction, radiance, pdf_pos, pdf_dir, weight;
};

LiSamples sample_li(const LightSource& ls, const py::object& x_in, const py::object& u_in,
                    int threads) {
    thread_count(threads);  // refused before any work
    const auto x = vectors(x_in, "x");
    const Array u = rows(u_in, LightSource::kLiDimensions, "u");
    const std::size_t n = std::size_t(u.shape(0));
    if (x.size() != 1 && x.size() != n)
        throw InvalidArgument("x", "1 row or as many rows as u (" + std::to_string(n) + ")",
                              std::to_string(x.size()));
    std::vector<LiSample> q(n);
    {
        py::gil_scoped_release release;
        if (x.size() == 1)
            ls.sample_li(x[0], u.data(), n, q.data());
        else
            ls.sample_li(x.data(), u.data(), n, q.data(), threads);
    }
    const auto N = py::ssize_t(n);
    LiSamples r{new_array({N, 3}), new_array({N, 3}), new_array({N}), new_array({N}),
                new_array({N})};
    for (std::size_t i = 0; i < n; ++i) {
        put(r.point.mutable_data(), i, q[i].point);
        put(r.wi.mutable_data(), i, q[i].wi);
        r.distance.mutable_data()[i] = q[i].distance;
        r.radiance.mutable_data()[i] = q[i].radiance;
        r.pdf.mutable_data()[i] = q[i].pdf;
    }
    return r;
}

LeSamples sample_le(const LightSource& ls, const py::object& u_in, int threads) {
    thread_count(threads);  // refused before any work
    const Array u = rows(u_in, LightSource::kLeDimensions, "u");
    const std::size_t n = std::size_t(u.shape(0));
    std::vector<LeSample> q(n);
    {
        py::gil_scoped_release release;
        ls.sample_le(u.data(), n, q.data(), threads);
    }
    const auto N = py::ssize_t(n);
    LeSamples r{new_array({N, 3}), new_array({N, 3}), new_array({N}),
                new_array({N}),    new_array({N}),    new_array({N})};
    for (std::size_t i = 0; i < n; ++i) {
        put(r.origin.mutable_data(), i, q[i].ray.origin);
        put(r.direction.mutable_data(), i, q[i].ray.direction);
        r.radiance.mutable_data()[i] = q[i].radiance;
        r.pdf_pos.mutable_data()[i] = q[i].pdf_pos;
        r.pdf_dir.mutable_data()[i] = q[i].pdf_dir;
        r.weight.mutable_data()[i] = q[i].weight;
    }
    return r;
}

// A batched LightSource call over points x and directions wi, both (N, 3): (N,) out.
using DirectionCall = void (LightSource::*)(const Vec3*, const Vec3*, std::size_t, double*,
                                            int) const;
auto per_direction(DirectionCall f) {
    return [f](const LightSource& ls, const py::object& x_in, const py::object& wi_in,
               const Out& out, int threads) {
        thread_count(threads);  // refused before any work
        const auto [x, wi] = paired_vectors(x_in, "x", wi_in, "wi");
        py::array_t<double> result = output(out, {py::ssize_t(x.size())});
        double* p = result.mutable_data();
        py::gil_scoped_release release;
        (ls.*f)(x.data(), wi.data(), x.size(), p, threads);
        return result;
    };
}

py::array_t<double> pdf_le(const LightSource& ls, const py::object& o_in, const py::object& d_in,
                           const Out& out) {
    const auto [o, d] = paired_vectors(o_in, "origins", d_in, "directions");
    py::array_t<double> result = output(out, {py::ssize_t(o.size()), 2});
    double* p = result.mutable_data();
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < o.size(); ++i) {
        const auto q = ls.pdf_le({o[i], d[i]});
        p[2 * i] = q[0], p[2 * i + 1] = q[1];
    }
    return result;
}

std::array<double, 3> triple(Vec3 v) { return {{v.x, v.y, v.z}}; }

void bind_samples(py::module_& m) {
    py::class_<LiSamples>(m, "LiSamples", doc(DOC(LiSample), "Python: N of them, as arrays."))
        .def_readonly("point", &LiSamples::point, doc(DOC(LiSample, point), "(N, 3)"))
        .def_readonly("wi", &LiSamples::wi, doc(DOC(LiSample, wi), "(N, 3)"))
        .def_readonly("distance", &LiSamples::distance, doc(DOC(LiSample, distance), "(N,)"))
        .def_readonly("radiance", &LiSamples::radiance, doc(DOC(LiSample, radiance), "(N,)"))
        .def_readonly("pdf", &LiSamples::pdf, doc(DOC(LiSample, pdf), "(N,)"))
        .def("__len__", [](const LiSamples& s) { return s.pdf.shape(0); });
    py::class_<LeSamples>(m, "LeSamples", doc(DOC(LeSample), "Python: N of them, as arrays."))
        .def_readonly("origin", &LeSamples::origin, doc(DOC(LeSample, ray), "origin (N, 3)"))
        .def_readonly("direction", &LeSamples::direction,
                      doc(DOC(LeSample, ray), "unit direction (N, 3)"))
        .def_readonly("radiance", &LeSamples::radiance, doc(DOC(LeSample, radiance), "(N,)"))
        .def_readonly("pdf_pos", &LeSamples::pdf_pos, doc(DOC(LeSample, pdf_pos), "(N,)"))
        .def_readonly("pdf_dir", &LeSamples::pdf_dir, doc(DOC(LeSample, pdf_dir), "(N,)"))
        .def_readonly("weight", &LeSamples::weight, doc(DOC(LeSample, weight), "(N,)"))
        .def("__len__", [](const LeSamples& s) { return s.weight.shape(0); });
    py::class_<EmittingSurface>(m, "EmittingSurface", DOC(EmittingSurface))
        .def_property_readonly(
            "corner", [](const EmittingSurface& s) { return triple(s.corner); }, "(world, m)")
        .def_property_readonly(
            "edge_u", [](const EmittingSurface& s) { return triple(s.edge_u); }, "(world, m)")
        .def_property_readonly(
            "edge_v", [](const EmittingSurface& s) { return triple(s.edge_v); }, "(world, m)")
        .def_property_readonly(
            "normal", [](const EmittingSurface& s) { return triple(s.normal); },
            "the side it emits towards (world, unit)")
        .def_property_readonly("area", &EmittingSurface::area, "(m²)");
}

LightSource make_light_source(std::shared_ptr<LightField> lf, int channel,
                              const std::optional<Array>& to_world,
                              const std::optional<LiSamplerSettings>& li) {
    LuminaireTransform t;
    if (to_world) {
        const Array& a = *to_world;
        if (a.size() != 16)
            throw InvalidArgument("to_world", "a 4x4 matrix", std::to_string(a.size()) + " values");
        std::array<double, 16> mtx;
        for (std::size_t i = 0; i < 16; ++i) mtx[i] = a.data()[i];
        t = LuminaireTransform::from_matrix(mtx);
    }
    return LightSource(std::move(lf), channel, t, li.value_or(LiSamplerSettings{}));
}

}  // namespace

void bind_li_sampler(py::module_& m) {
    Struct<LiSamplerSettings>(m, "LiSamplerSettings", DOC(LiSamplerSettings))
        .get_set(
            "method", [](const LiSamplerSettings& s) { return std::string(to_string(s.method)); },
            [](LiSamplerSettings& s, const std::string& v) { s.method = li_sampling(v); },
            DOC(li_sampling))
        .rw("cell", &LiSamplerSettings::cell, DOC(LiSamplerSettings, cell))
        .rw("defensive", &LiSamplerSettings::defensive, DOC(LiSamplerSettings, defensive))
        .rw("max_cache_bytes", &LiSamplerSettings::max_cache_bytes,
            DOC(LiSamplerSettings, max_cache_bytes))
        .keyword_init()
        .repr();
    Struct<LiCacheStats>(m, "LiCacheStats", DOC(LiCacheStats))
        .ro("nodes", &LiCacheStats::nodes, DOC(LiCacheStats, nodes))
        .ro("lit_nodes", &LiCacheStats::lit_nodes, DOC(LiCacheStats, lit_nodes))
        .ro("bytes", &LiCacheStats::bytes, DOC(LiCacheStats, bytes))
        .ro("transient", &LiCacheStats::transient, DOC(LiCacheStats, transient))
        .repr();
}

void bind_light_source(py::module_& m) {
    bind_samples(m);
    bind_li_sampler(m);
    py::class_<LightSource>(m, "LightSource", doc(DOC(LightSource), R"(Python: positions and
directions in the world frame of `to_world` (a 4x4 rigid matrix; None: the luminaire frame);
batched calls take (N, 3) arrays and uniforms (N, k), float64 or float32.)"))
        .def(py::init(&make_light_source), py::arg("light_field"), py::arg("channel") = 0,
             py::arg("to_world") = py::none(), py::arg("li") = py::none(),
             doc(DOC(LightSource, LightSource), "Python: li None is LiSamplerSettings()."))
        .def_property_readonly("li_settings", &LightSource::li_settings,
                               DOC(LightSource, li_settings))
        .def("cache_stats", &LightSource::cache_stats, DOC(LightSource, cache_stats))
        .def("sample_li", &sample_li, py::arg("x"), py::arg("u"), py::arg("threads") = 0,
             doc(DOC(LightSource, sample_li),
                 "Python: x (N, 3), or (1, 3) for N samples at one point, and uniforms u (N, 2) "
                 "give LiSamples; N points on `threads` threads (0: all cores; the results do "
                 "not depend on it)."))
        .def("pdf_li", per_direction(&LightSource::pdf_li), py::arg("x"), py::arg("wi"),
             py::arg("out") = py::none(), py::arg("threads") = 0,
             doc(DOC(LightSource, pdf_li),
                 "Python: x and wi (N, 3) give (N,); threads as sample_li."))
        .def("li", per_direction(&LightSource::li), py::arg("x"), py::arg("wi"),
             py::arg("out") = py::none(), py::arg("threads") = 0,
             doc(DOC(LightSource, li), "Python: x and wi (N, 3) give (N,); threads as sample_li."))
        .def("sample_le", &sample_le, py::arg("u"), py::arg("threads") = 0,
             doc(DOC(LightSource, sample_le),
                 "Python: uniforms u (N, 5) give LeSamples; threads as sample_li."))
        .def("pdf_le", &pdf_le, py::arg("origins"), py::arg("directions"),
             py::arg("out") = py::none(),
             doc(DOC(LightSource, pdf_le),
                 "Python: origins and directions (N, 3) give (N, 2): pdf_pos, pdf_dir."))
        .def("power", &LightSource::power, DOC(LightSource, power))
        .def("bounds", &LightSource::bounds, DOC(LightSource, bounds))
        .def("surface", &LightSource::surface, DOC(LightSource, surface))
        .def(
            "covers",
            [](const LightSource& ls, const py::object& dirs) {
                return each_direction(dirs, [&](Vec3 d) { return ls.covers(d); });
            },
            py::arg("directions"),
            doc(DOC(LightSource, covers), "Python: directions (N, 3) give bools (N,)."));
}

void bind_transform(py::module_& m) {
    py::class_<LuminaireTransform> cls(m, "LuminaireTransform", DOC(LuminaireTransform));
    cls.def(py::init<>(), "The identity.")
        .def_static("from_matrix", &LuminaireTransform::from_matrix, py::arg("matrix"),
                    DOC(LuminaireTransform, from_matrix))
        .def_static(
            "look_at",
            [](std::array<double, 3> position, std::array<double, 3> axis) {
                return LuminaireTransform::look_at({position[0], position[1], position[2]},
                                                   {axis[0], axis[1], axis[2]});
            },
            py::arg("position"), py::arg("axis"), DOC(LuminaireTransform, look_at))
        .def("matrix", &LuminaireTransform::matrix, DOC(LuminaireTransform, matrix));
    // Points and directions, both ways: (N, 3) arrays in and out.
    struct Mapping {
        const char* name;
        const char* arg;
        Vec3 (LuminaireTransform::*f)(Vec3) const noexcept;
        const char* doc;
    };
    for (const Mapping& mp :
         {Mapping{"to_world_points", "points", &LuminaireTransform::to_world_point,
                  DOC(LuminaireTransform, to_world_point)},
          Mapping{"to_world_directions", "directions", &LuminaireTransform::to_world_dir,
                  DOC(LuminaireTransform, to_world_dir)},
          Mapping{"to_luminaire_points", "points", &LuminaireTransform::to_luminaire_point,
                  DOC(LuminaireTransform, to_luminaire_point)},
          Mapping{"to_luminaire_directions", "directions", &LuminaireTransform::to_luminaire_dir,
                  DOC(LuminaireTransform, to_luminaire_dir)}})
        cls.def(
            mp.name,
            [mp](const LuminaireTransform& t, const py::object& a, const Out& out) {
                const auto v = finite_vectors(a, mp.arg);
                py::array_t<double> result = output(out, {py::ssize_t(v.size()), 3});
                for (std::size_t i = 0; i < v.size(); ++i)
                    put(result.mutable_data(), i, (t.*mp.f)(v[i]));
                return result;
            },
            py::arg(mp.arg), py::arg("out") = py::none(),
            doc(mp.doc, "Python: (N, 3) in and out; rows that are not finite are refused."));
}

}  // namespace nearfield::python

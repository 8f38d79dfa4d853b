// LightField: reading, evaluation, walls, far field, photons and the interchange exports
// (light_field.h, emission.h, ies.h, eulumdat.h, tm25.h). Docstrings from the headers.
#include "nearfield/light_field.h"

#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "bindings.h"
#include "nearfield/emission.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/rng.h"
#include "nearfield/size_limit.h"

namespace nearfield::python {

namespace {

// A wall method of LightField as a Python function of (distance, xs, ys, channel, out)
// returning a (len(ys), len(xs)) array, computed without the GIL.
using WallMethod = std::vector<double> (LightField::*)(double, const std::vector<double>&,
                                                       const std::vector<double>&, int) const;
auto wall(WallMethod method) {
    return [method](const LightField& lf, double distance, const py::object& xs,
                    const py::object& ys, int channel, const Out& out) {
        lf.check_channel(channel);
        const auto x = values(xs, "xs"), y = values(ys, "ys");
        py::array_t<double> o = output(out, {py::ssize_t(y.size()), py::ssize_t(x.size())});
        std::vector<double> v;
        {
            py::gil_scoped_release release;
            v = (lf.*method)(distance, x, y, channel);
        }
        std::copy(v.begin(), v.end(), o.mutable_data());
        return o;
    };
}

// The radiance of rays: (N, 3) origins and directions give (N,); one (3,) origin and
// direction a 0-d array, from the scalar C++ call (which the batch equals bit for bit).
py::array_t<double> radiance(const LightField& lf, const py::object& origins_in,
                             const py::object& directions_in, int channel, const Out& out) {
    lf.check_channel(channel);  // the C++ call gives 0 for a channel the file lacks
    const py::array origins = as_array(origins_in, "origins");
    const py::array directions = as_array(directions_in, "directions");
    if (origins.ndim() == 1 || directions.ndim() == 1) {
        const auto o = values(origins, "origins"), d = values(directions, "directions");
        if (o.size() != 3 || d.size() != 3)
            throw InvalidArgument("origins, directions", "shape (3,) each, or (N, 3)",
                                  shape_of(origins) + ", " + shape_of(directions));
        py::array_t<double> result = output(out, {});
        *result.mutable_data() = lf.radiance(Ray{{o[0], o[1], o[2]}, {d[0], d[1], d[2]}}, channel);
        return result;
    }
    const auto [o, d] = paired_vectors(origins, "origins", directions, "directions");
    py::array_t<double> result = output(out, {py::ssize_t(o.size())});
    double* p = result.mutable_data();
    {
        py::gil_scoped_release release;
        std::vector<Ray> rays(o.size());
        for (std::size_t i = 0; i < o.size(); ++i) rays[i] = {o[i], d[i]};
        lf.radiance(rays.data(), rays.size(), p, channel);
    }
    return result;
}

// The coefficients of a channel as a read-only float32 view of the runtime's buffer.
py::array coefficients(py::object self, int channel) {
    const LightField& lf = self.cast<const LightField&>();
    lf.check_channel(channel);
    const std::vector<py::ssize_t> shape = {
        py::ssize_t(lf.basis(0).count()), py::ssize_t(lf.basis(1).count()),
        py::ssize_t(lf.basis(2).count()), py::ssize_t(lf.basis(3).count())};
    std::vector<py::ssize_t> strides(4, py::ssize_t(sizeof(float)));
    for (int a = 2; a >= 0; --a)
        strides[std::size_t(a)] = strides[std::size_t(a + 1)] * shape[std::size_t(a + 1)];
    // The runtime's buffer itself; `self` is the array's base, so it lives as long as the
    // array; read-only, since the runtime's flux tables depend on it.
    py::array a(py::dtype::of<float>(), shape, strides, lf.coefficient_data(channel), self);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

// n signed photons from the emission sampler, as (origins, directions, power).
py::tuple sample_photons(const LightField& lf, std::uint64_t n, std::uint64_t seed) {
    // 7 doubles a photon, sized before numpy allocates (2^64 - 1 gave numpy's "negative
    // dimensions are not allowed").
    check_array_size("n", n, 7 * sizeof(double), "photons");
    py::array_t<double> origins = new_array({py::ssize_t(n), 3}),
                        dirs = new_array({py::ssize_t(n), 3});
    py::array_t<double> power = new_array({py::ssize_t(n)});
    double *o = origins.mutable_data(), *d = dirs.mutable_data(), *w = power.mutable_data();
    {
        py::gil_scoped_release release;
        const EmissionSampler es(lf);
        Rng rng(seed);
        for (std::size_t i = 0; i < n; ++i) {
            const Photon ph = es.sample(rng);
            put(o, i, ph.origin);
            put(d, i, ph.direction);
            w[i] = ph.power;
        }
    }
    return py::make_tuple(origins, dirs, power);
}

// A batched per-point call: f(point, normal) for each row.
py::array_t<double> irradiance(const LightField& lf, const py::object& points,
                               const py::object& normals, int channel, const Out& out) {
    lf.check_channel(channel);
    const auto [x, n] = paired_vectors(points, "points", normals, "normals");
    py::array_t<double> result = output(out, {py::ssize_t(x.size())});
    double* p = result.mutable_data();
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < x.size(); ++i) p[i] = lf.irradiance(x[i], n[i], channel);
    return result;
}

py::array_t<double> intensity(const LightField& lf, const py::object& directions, int channel,
                              const Out& out) {
    lf.check_channel(channel);
    const auto d = vectors(directions, "directions");
    py::array_t<double> result = output(out, {py::ssize_t(d.size())});
    double* p = result.mutable_data();
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < d.size(); ++i) p[i] = lf.intensity(d[i], channel);
    return result;
}

constexpr const char* kExportCancel =
    "Python: reports progress (the intensity table, per C plane); Ctrl-C stops it "
    "(KeyboardInterrupt; nothing is written).";

void bind_exports(py::class_<LightField, std::shared_ptr<LightField>>& cls) {
    cls.def(
           "export_ies",
           [](const LightField& lf, const std::string& path, const IesExportOptions& opt) {
               return interruptible([&] { return export_ies(lf, path, opt); });
           },
           py::arg("path"), py::arg("options") = IesExportOptions{},
           doc(DOC(export_ies), kExportCancel))
        .def(
            "export_eulumdat",
            [](const LightField& lf, const std::string& path, const EulumdatExportOptions& opt) {
                return interruptible([&] { return export_eulumdat(lf, path, opt); });
            },
            py::arg("path"), py::arg("options") = EulumdatExportOptions{},
            doc(DOC(export_eulumdat), kExportCancel))
        .def(
            "export_tm25",
            [](const LightField& lf, const std::string& path, std::uint64_t n, std::uint64_t seed,
               const std::string& name, bool allow_signed) {
                return interruptible(
                    [&] { return export_tm25(lf, path, n, seed, name, allow_signed).n_rays; });
            },
            py::arg("path"), py::arg("rays"), py::arg("seed") = kExportTm25Seed,
            py::arg("name") = "nearfield light field", py::arg("allow_signed").noconvert() = false,
            doc(DOC(export_tm25),
                "Returns the number of rays written. Ctrl-C stops it (KeyboardInterrupt; nothing "
                "is written)."));
}

// The signed emission sampler driven by the caller's uniforms (emission.h): photons from
// (N, dimensions()) uniforms, and the density of (u, v, s, t) points.
void bind_emission_sampler(py::module_& m) {
    py::class_<EmissionSampler>(m, "EmissionSampler", DOC(EmissionSampler, EmissionSampler))
        // The sampler refers to the light field: keep_alive ties the file's lifetime to it.
        .def(py::init([](const std::shared_ptr<LightField>& lf, int channel) {
                 lf->check_channel(channel);
                 return std::make_unique<EmissionSampler>(*lf, channel);
             }),
             py::arg("light_field"), py::arg("channel") = 0, py::keep_alive<1, 2>())
        .def("dimensions", &EmissionSampler::dimensions, DOC(EmissionSampler, dimensions))
        .def("abs_flux", &EmissionSampler::abs_flux, DOC(EmissionSampler, abs_flux))
        .def("flux", &EmissionSampler::flux, DOC(EmissionSampler, flux))
        .def(
            "sample",
            [](const EmissionSampler& es, const py::object& u_in) {
                const Array u = rows(u_in, es.dimensions(), "u");
                const std::size_t n = std::size_t(u.shape(0));
                std::vector<Photon> ph(n);
                {
                    py::gil_scoped_release release;
                    es.sample(u.data(), std::size_t(es.dimensions()), n, ph.data());
                }
                py::array_t<double> o = new_array({py::ssize_t(n), 3}),
                                    d = new_array({py::ssize_t(n), 3}),
                                    w = new_array({py::ssize_t(n)});
                for (std::size_t i = 0; i < n; ++i) {
                    put(o.mutable_data(), i, ph[i].origin);
                    put(d.mutable_data(), i, ph[i].direction);
                    w.mutable_data()[i] = ph[i].power;
                }
                return py::make_tuple(o, d, w);
            },
            py::arg("u"),
            doc(DOC(EmissionSampler, sample_2),
                "Python: uniforms u (N, dimensions()) give (origins (N, 3), directions (N, 3), "
                "power (N,)), photon i from row i."))
        .def(
            "pdf",
            [](const EmissionSampler& es, const py::object& uvst_in) {
                const Array q = rows(uvst_in, 4, "uvst");
                const std::size_t n = std::size_t(q.shape(0));
                py::array_t<double> out = new_array({py::ssize_t(n)});
                const double* p = q.data();
                for (std::size_t i = 0; i < n; ++i)
                    out.mutable_data()[i] =
                        es.pdf(p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]);
                return out;
            },
            py::arg("uvst"),
            doc(DOC(EmissionSampler, pdf),
                "Python: points (N, 4) of (u, v, s, t) in m give (N,)."));
}

}  // namespace

void bind_light_field(py::module_& m) {
    // Held by shared_ptr: a LightSource shares the file with the Python object (light_source.h).
    py::class_<LightField, std::shared_ptr<LightField>> cls(m, "LightField", DOC(LightField));
    cls.def(py::init([](const std::string& path) {
                py::gil_scoped_release release;
                return std::make_shared<LightField>(LightField::load(path));
            }),
            py::arg("path"), DOC(read_nfl))
        .def_property_readonly(
            "header", [](const LightField& lf) { return lf.header(); }, DOC(NflHeader))
        .def_property_readonly(
            "configuration",
            [](const LightField& lf) { return std::string(to_string(lf.header().configuration)); },
            DOC(to_string))
        .def_property_readonly(
            "channels", [](const LightField& lf) { return lf.header().channels; },
            DOC(NflHeader, channels))
        .def_property_readonly(
            "counts",
            [](const LightField& lf) {
                return py::make_tuple(lf.basis(0).count(), lf.basis(1).count(), lf.basis(2).count(),
                                      lf.basis(3).count());
            },
            "(nS,u, nS,v, nM,s, nM,t): the basis functions per axis.")
        .def("coefficients", &coefficients, py::arg("channel") = 0,
             doc(DOC(LightField, coefficient_data),
                 "Python: a read-only float32 view of that buffer, shape counts, no copy."))
        .def(
            "flux",
            [](const LightField& lf, int channel) {
                lf.check_channel(channel);
                return lf.flux(channel);
            },
            py::arg("channel") = 0,
            doc(DOC(LightField, flux), "Python: raises for a channel the file lacks."))
        .def("min_coefficient", &LightField::min_coefficient, DOC(LightField, min_coefficient))
        .def("abs_flux_ratio", &LightField::abs_flux_ratio, DOC(LightField, abs_flux_ratio))
        .def(
            "radiance",
            [](const LightField& lf, std::array<double, 3> o, std::array<double, 3> d,
               int channel) {
                lf.check_channel(channel);
                return lf.radiance(Ray{{o[0], o[1], o[2]}, {d[0], d[1], d[2]}}, channel);
            },
            py::arg("origin"), py::arg("direction"), py::arg("channel") = 0,
            doc(DOC(LightField, radiance), "Python: one ray, (x, y, z) each, gives a float."))
        .def("radiance", &radiance, py::arg("origins"), py::arg("directions"),
             py::arg("channel") = 0, py::arg("out") = py::none(),
             doc(DOC(LightField, radiance_2),
                 "Python: origins and directions (N, 3), float64 or float32, give (N,) (into "
                 "`out` when given: float64, C-contiguous; a 0-d array for (3,) each). Raises "
                 "for a channel the file lacks."))
        .def("wall_irradiance", wall(&LightField::wall_irradiance), py::arg("distance"),
             py::arg("xs"), py::arg("ys"), py::arg("channel") = 0, py::arg("out") = py::none(),
             doc(DOC(LightField, wall_irradiance),
                 "Python: an array (len(ys), len(xs)), into `out` when given."))
        .def("far_field_wall", wall(&LightField::far_field_wall), py::arg("distance"),
             py::arg("xs"), py::arg("ys"), py::arg("channel") = 0, py::arg("out") = py::none(),
             DOC(LightField, far_field_wall))
        .def("irradiance", &irradiance, py::arg("points"), py::arg("normals"),
             py::arg("channel") = 0, py::arg("out") = py::none(),
             doc(DOC(LightField, irradiance),
                 "Python: points and normals (N, 3) give (N,), into `out` when given."))
        .def_property_readonly("s_distance", &LightField::s_distance, DOC(LightField, s_distance))
        .def(
            "extent_on_s", [](const LightField& lf) { return lf.extent_on_s(); },
            doc(DOC(LightField, extent_on_s), "Python: (xmin, ymin, xmax, ymax)."))
        .def("support_on_s", &LightField::support_on_s, py::arg("share_left_out") = 1e-3,
             DOC(LightField, support_on_s))
        .def(
            "covers_direction",
            [](const LightField& lf, const py::object& directions) {
                return each_direction(directions, [&](Vec3 d) { return lf.covers_direction(d); });
            },
            py::arg("directions"),
            doc(DOC(LightField, covers_direction), "Python: directions (N, 3) give bools (N,)."))
        .def("intensity", &intensity, py::arg("directions"), py::arg("channel") = 0,
             py::arg("out") = py::none(),
             doc(DOC(LightField, intensity), "Python: directions (N, 3) give (N,)."))
        .def("sample_photons", &sample_photons, py::arg("n"), py::arg("seed") = 1,
             doc(DOC(EmissionSampler, sample),
                 "Python: n signed photons as (origins (n, 3), unit directions (n, 3), power "
                 "(n,) in W or lm), drawn from Rng(seed); their mean power is the flux."));
    bind_exports(cls);
    bind_emission_sampler(m);
}

}  // namespace nearfield::python

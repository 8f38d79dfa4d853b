// The Python bindings: nearfield._nearfield, re-exported by the package nearfield. Each
// function calls the library (no step is implemented here); arrays are numpy, and the
// coefficients are a read-only view of the runtime's own buffer, not a copy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "nearfield/converter.h"
#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/light_field.h"
#include "nearfield/light_source.h"
#include "nearfield/progress.h"
#include "nearfield/ray_projection.h"
#include "nearfield/rng.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/luminaire_factory.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/simulator/rig_knobs.h"
#include "nearfield/threads.h"
#include "nearfield/transform.h"

namespace py = pybind11;
using namespace nearfield;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (N, 3) array as Vec3s, with the name of the argument in the error.
std::vector<Vec3> vectors(const Array& a, const char* name) {
    if (a.ndim() != 2 || a.shape(1) != 3)
        throw InvalidArgument(name, "an array of shape (N, 3)", "ndim " + std::to_string(a.ndim()));
    std::vector<Vec3> v(std::size_t(a.shape(0)));
    auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < a.shape(0); ++i) v[std::size_t(i)] = {r(i, 0), r(i, 1), r(i, 2)};
    return v;
}

// Two (N, 3) arrays that go together (points and their directions or normals): the second
// must have as many rows as the first.
std::pair<std::vector<Vec3>, std::vector<Vec3>> paired_vectors(const Array& a, const char* a_name,
                                                               const Array& b, const char* b_name) {
    auto va = vectors(a, a_name), vb = vectors(b, b_name);
    if (va.size() != vb.size())
        throw InvalidArgument(b_name, std::to_string(va.size()) + " rows, as " + a_name,
                              std::to_string(vb.size()));
    return {std::move(va), std::move(vb)};
}

// A new C-contiguous double array. (pybind11 2.10's array_t(count) can leave the stride 0,
// which numpy then reads as one value repeated: measured; shapes and strides are explicit.)
py::array_t<double> new_array(std::vector<py::ssize_t> shape) {
    std::vector<py::ssize_t> strides(shape.size(), py::ssize_t(sizeof(double)));
    for (std::size_t a = shape.size(); a-- > 1;) strides[a - 1] = strides[a] * shape[a];
    return py::array_t<double>(shape, strides);
}

// f(direction) for each row of an (N, 3) array, as a boolean array (N,).
template <typename F>
py::array_t<bool> each_direction(const Array& directions, F f) {
    const auto d = vectors(directions, "directions");
    py::array_t<bool> out({py::ssize_t(d.size())}, {py::ssize_t(sizeof(bool))});
    for (std::size_t i = 0; i < d.size(); ++i) out.mutable_data()[i] = f(d[i]);
    return out;
}

std::vector<double> values(const Array& a, const char* name) {
    if (a.ndim() != 1)
        throw InvalidArgument(name, "a 1-D array", "ndim " + std::to_string(a.ndim()));
    return std::vector<double>(a.data(), a.data() + a.shape(0));
}

// A wall method of LightField as a Python function of (distance, xs, ys, channel) returning
// a (len(ys), len(xs)) array, computed without the GIL.
using WallMethod = std::vector<double> (LightField::*)(double, const std::vector<double>&,
                                                       const std::vector<double>&, int) const;
auto wall(WallMethod method) {
    return [method](const LightField& lf, double distance, const Array& xs, const Array& ys,
                    int channel) {
        const auto x = values(xs, "xs"), y = values(ys, "ys");
        std::vector<double> v;
        {
            py::gil_scoped_release release;
            v = (lf.*method)(distance, x, y, channel);
        }
        py::array_t<double> out = new_array({py::ssize_t(y.size()), py::ssize_t(x.size())});
        std::copy(v.begin(), v.end(), out.mutable_data());
        return out;
    };
}

py::dict basis_dict(const BasisInfo& b) {
    py::dict d;
    d["degree"] = b.degree;
    d["spacing_m"] = py::make_tuple(b.spacing_m[0], b.spacing_m[1]);
    d["origin_m"] = py::make_tuple(b.origin_m[0], b.origin_m[1]);
    d["count"] = py::make_tuple(b.count[0], b.count[1]);
    return d;
}

py::dict header_dict(const NflHeader& h) {
    py::dict d;
    d["format_version"] = h.version;
    d["configuration"] = std::string(to_string(h.configuration));
    d["channels"] = h.channels;
    d["units"] = std::string(to_string(h.units));
    d["flux"] = h.flux;
    d["basis_s"] = basis_dict(h.basis_s);
    d["basis_m"] = basis_dict(h.basis_m);
    if (h.configuration == Configuration::Planar) {
        d["plane_s_z_m"] = h.planar.s_z_m;
        d["plane_m_z_m"] = h.planar.m_z_m;
    } else {
        d["radius_s_m"] = h.cylindrical.radius_s_m;
        d["radius_m_m"] = h.cylindrical.radius_m_m;
    }
    d["dual_method"] = h.provenance.dual_method;
    d["checksum"] = h.checksum;
    d["nonnegative"] = h.provenance.nonnegative;
    d["min_coefficient"] = h.min_coefficient;  // NaN for files written before the attribute
    d["abs_flux_ratio"] = h.abs_flux_ratio;
    return d;
}

// `size` and `strength` (0: the library's default) as LuminaireSpec's fields of the kind.
std::unique_ptr<Luminaire> luminaire(const std::string& kind, double size, double strength) {
    LuminaireSpec spec;
    spec.kind = kind;
    if (size > 0) spec.disk_radius_m = size;
    if (strength > 0) spec.radiance = spec.intensity_w_sr = spec.headlight_flux_w = strength;
    if (kind == "tm25")
        throw InvalidArgument("luminaire", "'disk', 'point' or 'headlight'", "'" + kind + "'");
    return make_luminaire(spec);
}

}  // namespace

namespace {

// Rows of an (N, k) array, checked: the name of the argument in the error.
py::array_t<double> rows(const Array& a, py::ssize_t k, const char* name) {
    if (a.ndim() != 2 || a.shape(1) != k)
        throw InvalidArgument(
            name, "an array of shape (N, " + std::to_string(k) + ")",
            "ndim " + std::to_string(a.ndim()) +
                (a.ndim() == 2 ? ", " + std::to_string(a.shape(1)) + " columns" : ""));
    return a;
}

void put(double* p, std::size_t i, Vec3 v) {
    p[3 * i] = v.x, p[3 * i + 1] = v.y, p[3 * i + 2] = v.z;
}

// A batched LightSource call over points x and directions wi, both (N, 3): (N,) out.
using DirectionCall = void (LightSource::*)(const Vec3*, const Vec3*, std::size_t,
                                            double*) const noexcept;
auto per_direction(DirectionCall f) {
    return [f](const LightSource& ls, const Array& x_in, const Array& wi_in) {
        const auto [x, wi] = paired_vectors(x_in, "x", wi_in, "wi");
        py::array_t<double> out = new_array({py::ssize_t(x.size())});
        double* p = out.mutable_data();
        py::gil_scoped_release release;
        (ls.*f)(x.data(), wi.data(), x.size(), p);
        return out;
    };
}

void bind_light_source(py::module_& m) {
    py::class_<LightSource>(m, "LightSource",
                            R"(A light field as a path tracer's light source (light_source.h).

Next-event estimation whose density follows the light arriving at each point (zero variance
on a non-negative file for a receiver facing the lamp, unbiased on signed files), emitted
rays with their densities, power and bounds. Positions and directions in the world frame of
`to_world` (a 4x4 rigid matrix; None: the luminaire frame). Thread-safe; planar files only.
pdf: per unit solid angle at x (1/sr); pdf_pos per m^2 of S, pdf_dir per sr.)")
        .def(py::init([](std::shared_ptr<LightField> lf, int channel, py::object to_world) {
                 LuminaireTransform t;
                 if (!to_world.is_none()) {
                     const Array a = py::cast<Array>(to_world);
                     if (a.size() != 16)
                         throw InvalidArgument("to_world", "a 4x4 matrix",
                                               std::to_string(a.size()) + " values");
                     std::array<double, 16> mtx;
                     for (std::size_t i = 0; i < 16; ++i) mtx[i] = a.data()[i];
                     t = LuminaireTransform::from_matrix(mtx);
                 }
                 return LightSource(std::move(lf), channel, t);
             }),
             py::arg("light_field"), py::arg("channel") = 0, py::arg("to_world") = py::none())
        .def(
            "sample_li",
            [](const LightSource& ls, const Array& x_in, const Array& u_in) {
                const auto x = vectors(x_in, "x");
                const auto u = rows(u_in, 2, "u");
                const std::size_t n = std::size_t(u.shape(0));
                if (x.size() != 1 && x.size() != n)
                    throw InvalidArgument("x",
                                          "1 row or as many rows as u (" + std::to_string(n) + ")",
                                          std::to_string(x.size()));
                std::vector<LiSample> q(n);
                {
                    py::gil_scoped_release release;
                    if (x.size() == 1)
                        ls.sample_li(x[0], u.data(), n, q.data());
                    else
                        ls.sample_li(x.data(), u.data(), n, q.data());
                }
                py::array_t<double> point = new_array({py::ssize_t(n), 3}),
                                    wi = new_array({py::ssize_t(n), 3});
                py::array_t<double> dist = new_array({py::ssize_t(n)}),
                                    rad = new_array({py::ssize_t(n)}),
                                    pdf = new_array({py::ssize_t(n)});
                for (std::size_t i = 0; i < n; ++i) {
                    put(point.mutable_data(), i, q[i].point);
                    put(wi.mutable_data(), i, q[i].wi);
                    dist.mutable_data()[i] = q[i].distance;
                    rad.mutable_data()[i] = q[i].radiance;
                    pdf.mutable_data()[i] = q[i].pdf;
                }
                py::dict d;
                d["point"] = point, d["wi"] = wi, d["distance"] = dist, d["radiance"] = rad,
                d["pdf"] = pdf;
                return d;
            },
            py::arg("x"), py::arg("u"),
            "Points of the luminaire seen from x ((N, 3), or (1, 3) for N samples at one point) "
            "from uniforms u (N, 2): "
            "dict of point, wi, distance, radiance, pdf (1/sr; 0: no light reaches x).")
        .def("pdf_li", per_direction(&LightSource::pdf_li), py::arg("x"), py::arg("wi"),
             "sample_li's density (1/sr) of directions wi (N, 3) at points x (N, 3).")
        .def("li", per_direction(&LightSource::li), py::arg("x"), py::arg("wi"),
             "Radiance arriving at x (N, 3) from directions wi (N, 3).")
        .def(
            "sample_le",
            [](const LightSource& ls, const Array& u_in) {
                const auto u = rows(u_in, LightSource::kLeDimensions, "u");
                const std::size_t n = std::size_t(u.shape(0));
                std::vector<LeSample> q(n);
                {
                    py::gil_scoped_release release;
                    ls.sample_le(u.data(), n, q.data());
                }
                py::array_t<double> o = new_array({py::ssize_t(n), 3}),
                                    dir = new_array({py::ssize_t(n), 3});
                py::array_t<double> rad = new_array({py::ssize_t(n)}),
                                    pp = new_array({py::ssize_t(n)}),
                                    pd = new_array({py::ssize_t(n)}),
                                    w = new_array({py::ssize_t(n)});
                for (std::size_t i = 0; i < n; ++i) {
                    put(o.mutable_data(), i, q[i].ray.origin);
                    put(dir.mutable_data(), i, q[i].ray.direction);
                    rad.mutable_data()[i] = q[i].radiance;
                    pp.mutable_data()[i] = q[i].pdf_pos;
                    pd.mutable_data()[i] = q[i].pdf_dir;
                    w.mutable_data()[i] = q[i].weight;
                }
                py::dict d;
                d["origin"] = o, d["direction"] = dir, d["radiance"] = rad, d["pdf_pos"] = pp,
                d["pdf_dir"] = pd, d["weight"] = w;
                return d;
            },
            py::arg("u"),
            "Emitted rays from uniforms u (N, 5): dict of origin, direction, radiance, pdf_pos "
            "(1/m^2), pdf_dir (1/sr), weight (W).")
        .def(
            "pdf_le",
            [](const LightSource& ls, const Array& o_in, const Array& d_in) {
                const auto [o, d] = paired_vectors(o_in, "origins", d_in, "directions");
                py::array_t<double> out = new_array({py::ssize_t(o.size()), 2});
                for (std::size_t i = 0; i < o.size(); ++i) {
                    const auto p = ls.pdf_le({o[i], d[i]});
                    out.mutable_data()[2 * i] = p[0], out.mutable_data()[2 * i + 1] = p[1];
                }
                return out;
            },
            py::arg("origins"), py::arg("directions"),
            "sample_le's densities (N, 2): pdf_pos (1/m^2), pdf_dir (1/sr).")
        .def("power", &LightSource::power, "The file's flux in this channel (W or lm).")
        .def("bounds", &LightSource::bounds,
             "World box (xmin, ymin, zmin, xmax, ymax, zmax) of the emitting surface.")
        .def(
            "surface",
            [](const LightSource& ls) {
                const EmittingSurface s = ls.surface();
                py::dict d;
                d["corner"] = std::array<double, 3>{{s.corner.x, s.corner.y, s.corner.z}};
                d["edge_u"] = std::array<double, 3>{{s.edge_u.x, s.edge_u.y, s.edge_u.z}};
                d["edge_v"] = std::array<double, 3>{{s.edge_v.x, s.edge_v.y, s.edge_v.z}};
                d["normal"] = std::array<double, 3>{{s.normal.x, s.normal.y, s.normal.z}};
                d["area"] = s.area();
                return d;
            },
            "The emitting rectangle (world): corner, edge_u, edge_v, normal, area.")
        .def(
            "covers",
            [](const LightSource& ls, const Array& dirs) {
                return each_direction(dirs, [&](Vec3 d) { return ls.covers(d); });
            },
            py::arg("directions"),
            "Whether the file measured light leaving in each direction (N, 3).");
}

// set_progress_handler(callable or None): the library's progress reports to a Python
// callable. The callable is called with the GIL taken, from whichever thread advances the
// work (the long calls release the GIL); it is released under the GIL too, and cleared at
// interpreter exit, before Python's objects go.
void bind_progress(py::module_& m) {
    py::class_<ProgressReport>(m, "ProgressReport",
                               "One report of a long call's progress (progress.h).")
        .def_readonly("what", &ProgressReport::what, "the call: simulate, convert, photons, ...")
        .def_readonly("unit", &ProgressReport::unit, "what it counts: rays, images, photons")
        .def_readonly("done", &ProgressReport::done, "units done (== total when final)")
        .def_readonly("total", &ProgressReport::total, "units in all")
        .def_readonly("seconds", &ProgressReport::seconds, "since the call began")
        .def_readonly("final", &ProgressReport::final, "the call's last report")
        .def("__repr__", [](const ProgressReport& r) {
            return "<ProgressReport " + r.what + " " + std::to_string(r.done) + "/" +
                   std::to_string(r.total) + " " + r.unit + (r.final ? " final>" : ">");
        });
    m.def(
        "set_progress_handler",
        [](py::object fn) {
            if (fn.is_none()) {
                set_progress_handler({});
                return;
            }
            if (!PyCallable_Check(fn.ptr()))
                throw InvalidArgument("handler", "a callable or None",
                                      py::str(py::type::of(fn)).cast<std::string>());
            std::shared_ptr<py::object> held(new py::object(std::move(fn)), [](py::object* o) {
                py::gil_scoped_acquire gil;
                delete o;
            });
            set_progress_handler([held](const ProgressReport& r) {
                py::gil_scoped_acquire gil;
                try {
                    (*held)(r);
                } catch (py::error_already_set& e) {
                    // Shown as Python shows an exception it cannot raise ("Exception
                    // ignored in ..."), under the GIL; then this call's reports end.
                    e.discard_as_unraisable("nearfield progress handler");
                    throw std::runtime_error("the progress handler raised");
                }
            });
        },
        py::arg("handler"),
        "Calls handler(ProgressReport) at most 10 times a second and at the end of each long "
        "call (simulate, convert, ...); None (the default) reports nothing. An exception the "
        "handler raises ends that call's reports, not the call.");
    py::module_::import("atexit").attr("register")(
        py::cpp_function([] { set_progress_handler({}); }));
}

// LuminaireTransform: the luminaire's frame in a renderer's world (transform.h).
void bind_transform(py::module_& m) {
    auto apply = [](const LuminaireTransform& t, const Array& a, const char* name,
                    Vec3 (LuminaireTransform::*f)(Vec3) const noexcept) {
        const auto v = vectors(a, name);
        py::array_t<double> out = new_array({py::ssize_t(v.size()), 3});
        double* p = out.mutable_data();
        for (std::size_t i = 0; i < v.size(); ++i) {
            const Vec3 r = (t.*f)(v[i]);
            p[3 * i] = r.x, p[3 * i + 1] = r.y, p[3 * i + 2] = r.z;
        }
        return out;
    };
    py::class_<LuminaireTransform> cls(m, "LuminaireTransform",
                                       "A rigid placement of the luminaire frame (origin at the "
                                       "source, axis +z) in the world (transform.h).");
    cls.def(py::init<>(), "The identity.")
        .def_static("from_matrix", &LuminaireTransform::from_matrix, py::arg("matrix"),
                    "From a row-major 4x4 luminaire-to-world matrix (16 numbers); raises "
                    "ValueError unless it is a rotation and a translation.")
        .def_static(
            "look_at",
            [](std::array<double, 3> position, std::array<double, 3> axis) {
                return LuminaireTransform::look_at({position[0], position[1], position[2]},
                                                   {axis[0], axis[1], axis[2]});
            },
            py::arg("position"), py::arg("axis"),
            "The luminaire at `position` with its optical axis along `axis` (world, m).")
        .def("matrix", &LuminaireTransform::matrix, "The row-major 4x4 luminaire-to-world matrix.");
    // Points and directions, both ways: (N, 3) arrays in and out.
    struct Mapping {
        const char* name;
        const char* arg;
        Vec3 (LuminaireTransform::*f)(Vec3) const noexcept;
        const char* doc;
    };
    for (const Mapping& mp :
         {Mapping{"to_world_points", "points", &LuminaireTransform::to_world_point,
                  "Luminaire-frame points (N, 3) in the world."},
          Mapping{"to_world_directions", "directions", &LuminaireTransform::to_world_dir,
                  "Luminaire-frame directions (N, 3) in the world."},
          Mapping{"to_luminaire_points", "points", &LuminaireTransform::to_luminaire_point,
                  "World points (N, 3) in the luminaire frame."},
          Mapping{"to_luminaire_directions", "directions", &LuminaireTransform::to_luminaire_dir,
                  "World directions (N, 3) in the luminaire frame."}})
        cls.def(
            mp.name,
            [apply, mp](const LuminaireTransform& t, const Array& a) {
                return apply(t, a, mp.arg, mp.f);
            },
            py::arg(mp.arg), mp.doc);
}

void bind_threads(py::module_& m) {
    m.def("set_default_threads", &set_default_threads, py::arg("threads"),
          "Sets how many threads the library's parallel calls start when given threads=0 "
          "(threads.h); 0 restores the hardware concurrency. Returns the previous setting.");
    m.def(
        "default_threads", [] { return thread_count(0); },
        "The number of threads a call given threads=0 starts now.");
}

// LightField: reading, evaluation, walls, far field and photons (light_field.h).
void bind_light_field(py::module_& m) {
    // Held by shared_ptr: a LightSource shares the file with the Python object (light_source.h).
    py::class_<LightField, std::shared_ptr<LightField>>(
        m, "LightField", "A .nfl light field: radiance, flux, wall irradiance, far field, photons.")
        .def(py::init([](const std::string& path) {
                 py::gil_scoped_release release;
                 return std::make_shared<LightField>(read_nfl(path));
             }),
             py::arg("path"),
             "Read and validate a .nfl file (raises nearfield.Error naming the problem).")
        .def_property_readonly("header",
                               [](const LightField& lf) { return header_dict(lf.header()); })
        .def_property_readonly(
            "configuration",
            [](const LightField& lf) { return std::string(to_string(lf.header().configuration)); })
        .def_property_readonly("channels",
                               [](const LightField& lf) { return lf.header().channels; })
        .def_property_readonly("counts",
                               [](const LightField& lf) {
                                   return py::make_tuple(lf.basis(0).count(), lf.basis(1).count(),
                                                         lf.basis(2).count(), lf.basis(3).count());
                               })
        .def(
            "coefficients",
            [](py::object self, int channel) {
                const LightField& lf = self.cast<const LightField&>();
                lf.check_channel(channel);
                const std::vector<py::ssize_t> shape = {
                    py::ssize_t(lf.basis(0).count()), py::ssize_t(lf.basis(1).count()),
                    py::ssize_t(lf.basis(2).count()), py::ssize_t(lf.basis(3).count())};
                std::vector<py::ssize_t> strides(4, py::ssize_t(sizeof(float)));
                for (int a = 2; a >= 0; --a)
                    strides[std::size_t(a)] =
                        strides[std::size_t(a + 1)] * shape[std::size_t(a + 1)];
                // The runtime's buffer itself; `self` is the array's base, so it lives as
                // long as the array; read-only, since the runtime's flux tables depend on it.
                py::array a(py::dtype::of<float>(), shape, strides, lf.coefficient_data(channel),
                            self);
                a.attr("setflags")(py::arg("write") = false);
                return a;
            },
            py::arg("channel") = 0,
            "The coefficients L[m, n, k, l] of a channel (float32, W·m⁻⁴ or lm·m⁻⁴): a read-only "
            "view, no copy.")
        .def(
            "flux",
            [](const LightField& lf, int channel) {
                lf.check_channel(channel);
                return lf.flux(channel);
            },
            py::arg("channel") = 0, "Σ coefficients · h⁴ (W or lm).")
        .def("min_coefficient", &LightField::min_coefficient,
             "The smallest coefficient: >= 0 means L >= 0 everywhere.")
        .def("abs_flux_ratio", &LightField::abs_flux_ratio,
             "Σ|c| / Σc: 1 for a non-negative light field.")
        .def(
            "radiance",
            [](const LightField& lf, const Array& origins, const Array& directions, int channel) {
                lf.check_channel(
                    channel);  // the C++ call gives 0 for a channel the file lacks; Python raises
                const auto [o, d] = paired_vectors(origins, "origins", directions, "directions");
                py::array_t<double> out = new_array({py::ssize_t(o.size())});
                double* p = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    std::vector<Ray> rays(o.size());
                    for (std::size_t i = 0; i < o.size(); ++i) rays[i] = {o[i], d[i]};
                    lf.radiance(rays.data(), rays.size(), p, channel);
                }
                return out;
            },
            py::arg("origins"), py::arg("directions"), py::arg("channel") = 0,
            "Radiance (W·m⁻²·sr⁻¹ or cd·m⁻²) along N rays given as (N, 3) origins and directions; "
            "0 outside the measured set.")
        .def("wall_irradiance", wall(&LightField::wall_irradiance), py::arg("distance"),
             py::arg("xs"), py::arg("ys"), py::arg("channel") = 0,
             "Irradiance on the wall z = distance at the points (x, y): an array (len(ys), "
             "len(xs)).")
        .def("far_field_wall", wall(&LightField::far_field_wall), py::arg("distance"),
             py::arg("xs"), py::arg("ys"), py::arg("channel") = 0,
             "The same wall lit by the file's far-field point source.")
        .def(
            "irradiance",
            [](const LightField& lf, const Array& points, const Array& normals, int channel) {
                lf.check_channel(channel);
                const auto [x, n] = paired_vectors(points, "points", normals, "normals");
                py::array_t<double> out = new_array({py::ssize_t(x.size())});
                double* p = out.mutable_data();
                py::gil_scoped_release release;
                for (std::size_t i = 0; i < x.size(); ++i)
                    p[i] = lf.irradiance(x[i], n[i], channel);
                return out;
            },
            py::arg("points"), py::arg("normals"), py::arg("channel") = 0,
            "Irradiance (W/m² or lx) at N points (N, 3) on surfaces of unit normals (N, 3), "
            "integrated over S by the wall quadrature (light_field.h irradiance).")
        .def_property_readonly("s_distance", &LightField::s_distance,
                               "The plane S's distance from the origin (m): z_S, or R_S for a "
                               "cylindrical file.")
        .def(
            "extent_on_s", [](const LightField& lf) { return lf.extent_on_s(); },
            "(xmin, ymin, xmax, ymax) of the region of S the basis covers (m; for a cylindrical "
            "file arc length and height).")
        .def("support_on_s", &LightField::support_on_s, py::arg("share_left_out") = 1e-3,
             "The smallest (xmin, ymin, xmax, ymax) on S holding all but share_left_out of Σ|c|.")
        .def(
            "covers_direction",
            [](const LightField& lf, const Array& directions) {
                return each_direction(directions, [&](Vec3 d) { return lf.covers_direction(d); });
            },
            py::arg("directions"),
            "Whether the file measured light leaving in each of N directions (N, 3).")
        .def(
            "intensity",
            [](const LightField& lf, const Array& directions, int channel) {
                const auto d = vectors(directions, "directions");
                py::array_t<double> out = new_array({py::ssize_t(d.size())});
                double* p = out.mutable_data();
                py::gil_scoped_release release;
                for (std::size_t i = 0; i < d.size(); ++i) p[i] = lf.intensity(d[i], channel);
                return out;
            },
            py::arg("directions"), py::arg("channel") = 0,
            "Far-field intensity (W/sr or cd) in N directions (N, 3).")
        .def(
            "sample_photons",
            [](const LightField& lf, std::size_t n, std::uint64_t seed) {
                py::array_t<double> origins = new_array({py::ssize_t(n), 3}),
                                    dirs = new_array({py::ssize_t(n), 3});
                py::array_t<double> power = new_array({py::ssize_t(n)});
                double *o = origins.mutable_data(), *d = dirs.mutable_data(),
                       *w = power.mutable_data();
                {
                    py::gil_scoped_release release;
                    const EmissionSampler es(lf);
                    Rng rng(seed);
                    for (std::size_t i = 0; i < n; ++i) {
                        const Photon ph = es.sample(rng);
                        o[3 * i] = ph.origin.x, o[3 * i + 1] = ph.origin.y,
                              o[3 * i + 2] = ph.origin.z;
                        d[3 * i] = ph.direction.x, d[3 * i + 1] = ph.direction.y,
                              d[3 * i + 2] = ph.direction.z;
                        w[i] = ph.power;
                    }
                }
                return py::make_tuple(origins, dirs, power);
            },
            py::arg("n"), py::arg("seed") = 1,
            "n signed photons (origins (n, 3), unit directions (n, 3), power (n,) in W): their "
            "mean power is the flux.");
}

// The acquisition chain: headers, conversion and the virtual rig (converter.h, rig_knobs.h).
void bind_conversion(py::module_& m) {
    m.def(
        "read_header", [](const std::string& path) { return header_dict(read_nfl_header(path)); },
        py::arg("path"), "The header of a .nfl file as a dict (no coefficients read).");
    m.def(
        "convert",
        [](const std::string& manifest, const std::string& out, const std::string& dual,
           int threads, bool nonnegative, const py::object& method, const py::object& iterations,
           const py::object& refine, const py::object& tolerance) {
            ConvertOptions opt;
            opt.dual = dual;
            opt.threads = threads;
            opt.nonnegative = nonnegative;
            // None keeps the library's default (nonnegative.h), declared there only.
            NonnegativeSettings& s = opt.nonnegative_settings;
            s.threads = threads;
            if (!method.is_none()) s.method = nonnegative_method(method.cast<std::string>());
            if (!iterations.is_none()) s.iterations = iterations.cast<int>();
            if (!refine.is_none()) set_refinement(s, refine.cast<std::string>());
            if (!tolerance.is_none()) s.tolerance = tolerance.cast<double>();
            ConvertReport r;
            {
                py::gil_scoped_release release;
                r = convert_acquisition(manifest, out, opt);
            }
            py::dict d;
            d["images"] = r.images;
            d["counts"] = py::make_tuple(r.counts[0], r.counts[1], r.counts[2], r.counts[3]);
            d["seconds"] = r.seconds;
            d["flux"] = r.flux;
            d["negative_fraction"] = r.negative_fraction;
            d["border_energy_fraction"] = r.border_energy_fraction;
            d["roundtrip_residual"] = r.roundtrip_residual;
            d["min_coefficient"] = r.min_coefficient;
            d["abs_flux_ratio"] = r.abs_flux_ratio;
            d["nonnegative"] = r.nonnegative;
            if (r.nonnegative) {
                py::dict solve;
                solve["method"] = std::string(to_string(r.solve.method));
                solve["iterations"] = r.solve.iterations;
                solve["residual"] = r.solve.residual;
                solve["seconds"] = r.solve.seconds;
                solve["refined_s"] = r.solve.refined_s;
                solve["refined_m"] = r.solve.refined_m;
                d["solve"] = solve;
            }
            d["warnings"] = r.warnings;
            return d;
        },
        py::arg("manifest"), py::arg("out"), py::arg("dual") = "exact", py::arg("threads") = 0,
        py::arg("nonnegative") = false, py::arg("method") = py::none(),
        py::arg("iterations") = py::none(), py::arg("refine") = py::none(),
        py::arg("tolerance") = py::none(),
        "Convert an acquisition (manifest.json and its images) to a .nfl file; returns the report. "
        "nonnegative=True: the "
        "non-negative projection (method 'rl' or 'l2', iterations, refine 'all'|'s'|'m'|'none', "
        "tolerance; None keeps "
        "the library's defaults).");
    m.def(
        "simulate",
        [](const std::string& kind, const std::string& out, const std::string& rig,
           const std::string& preset, std::uint64_t rays, std::uint64_t seed, double size,
           double strength, const py::object& filter_distance, const py::object& filter_spacing,
           const py::object& degree, const py::object& screen_spacing, const py::object& margin) {
            const auto lum = luminaire(kind, size, strength);
            RigKnobs k;
            k.rig = rig;
            k.preset = preset;
            if (rays) k.rays = rays;
            k.seed = seed;
            // The rig's knobs as `nearfield simulate` has them (rig_knobs.h decides).
            auto knob = [](const py::object& v, auto& out) {
                if (!v.is_none()) out = v.cast<typename std::decay_t<decltype(out)>::value_type>();
            };
            knob(filter_distance, k.filter_distance_m);
            knob(filter_spacing, k.filter_spacing_m);
            knob(degree, k.degree);
            knob(screen_spacing, k.screen_spacing_m);
            knob(margin, k.margin);
            SimulationReport r;
            {
                py::gil_scoped_release release;
                r = simulate_rig(*lum, k, out).report;
            }
            py::dict d;
            d["rays"] = r.rays;
            d["seconds"] = r.seconds;
            d["images"] = r.images;
            d["grid"] = py::make_tuple(r.grid[0], r.grid[1]);
            d["flux_emitted"] = r.flux_emitted_w;
            d["manifest"] = out + "/manifest.json";
            return d;
        },
        py::arg("luminaire"), py::arg("out"), py::arg("rig") = "planar",
        py::arg("preset") = "small", py::arg("rays") = 0, py::arg("seed") = 1,
        py::arg("size") = 0.0, py::arg("strength") = 0.0, py::arg("filter_distance") = py::none(),
        py::arg("filter_spacing") = py::none(), py::arg("degree") = py::none(),
        py::arg("screen_spacing") = py::none(), py::arg("margin") = py::none(),
        "Simulate the virtual acquisition of a synthetic luminaire ('disk': size = radius m, "
        "strength = radiance; "
        "'point': strength = intensity W/sr; 'headlight': strength = flux W) into out/. The planar "
        "rig's geometry "
        "(filter_distance m, filter_spacing m, degree, screen_spacing m) and the margin "
        "(positions, "
        "both rigs) override the preset's (rig_knobs.h).");
}

// Ray sets into the basis and the disk's closed form (ray_projection.h, tm25.h).
void bind_ray_sets(py::module_& m) {
    // Ray sets into the basis (sdk/ray_projection.h): settings as keyword arguments.
    auto projection_settings = [](double s_z, double m_z, int degree, double s_spacing,
                                  double m_spacing, int margin, double half_angle,
                                  bool photometric) {
        RayProjectionSettings st;
        st.s_z_m = s_z, st.m_z_m = m_z, st.degree = degree, st.s_spacing_m = s_spacing,
        st.m_spacing_m = m_spacing;
        st.margin = margin, st.half_angle_deg = half_angle, st.photometric = photometric;
        return st;
    };
    auto projection_report = [](const RayProjectionReport& r) {
        py::dict d;
        d["rays"] = r.rays;
        d["used"] = r.used;
        d["flux_in"] = r.flux_in;
        d["flux_used"] = r.flux_used;
        d["flux"] = r.flux;
        d["counts"] = py::make_tuple(r.counts[0], r.counts[1], r.counts[2], r.counts[3]);
        d["photometric"] = r.photometric;
        d["seconds"] = r.seconds;
        d["s_z_m"] = r.s_z_m;
        d["s_spacing_m"] = r.s_spacing_m;
        d["origin_extent_m"] = r.origin_extent_m;
        return d;
    };
    m.def(
        "project_rays",
        [=](const Array& origins, const Array& directions, const Array& flux,
            const std::string& out, double s_z, double m_z, int degree, double s_spacing,
            double m_spacing, int margin, double half_angle, bool photometric) {
            const auto o = vectors(origins, "origins"), d = vectors(directions, "directions");
            const auto f = values(flux, "flux");
            if (o.size() != d.size() || o.size() != f.size())
                throw InvalidArgument("origins, directions, flux", "the same number of rays",
                                      std::to_string(o.size()) + ", " + std::to_string(d.size()) +
                                          ", " + std::to_string(f.size()));
            std::vector<FluxRay> rays(o.size());
            for (std::size_t i = 0; i < rays.size(); ++i) rays[i] = {o[i], d[i], f[i]};
            const auto st = projection_settings(s_z, m_z, degree, s_spacing, m_spacing, margin,
                                                half_angle, photometric);
            RayProjectionReport r;
            {
                py::gil_scoped_release release;
                r = project_rays(rays, out, st);
            }
            return projection_report(r);
        },
        py::arg("origins"), py::arg("directions"), py::arg("flux"), py::arg("out"),
        py::arg("s_z") = RayProjectionSettings{}.s_z_m,
        py::arg("m_z") = RayProjectionSettings{}.m_z_m,
        py::arg("degree") = RayProjectionSettings{}.degree,
        py::arg("s_spacing") = RayProjectionSettings{}.s_spacing_m,
        py::arg("m_spacing") = RayProjectionSettings{}.m_spacing_m,
        py::arg("margin") = RayProjectionSettings{}.margin,
        py::arg("half_angle") = RayProjectionSettings{}.half_angle_deg,
        py::arg("photometric") = false,
        "Project a ray set ((N, 3) origins in m, (N, 3) directions, (N,) flux in W or lm) onto the "
        "planar basis and write "
        "the .nfl file `out`: each ray's flux times the four B-splines at its crossings of S (z = "
        "s_z) and M (z = m_z), "
        "then the exact dual. s_z = 0 and s_spacing = 0 choose S from the rays' origins (just in "
        "front of them, a sixth of "
        "their extent). Returns the report.");
    m.def(
        "import_tm25",
        [=](const std::string& path, const std::string& out, double s_z, double m_z, int degree,
            double s_spacing, double m_spacing, int margin, double half_angle) {
            const auto st = projection_settings(s_z, m_z, degree, s_spacing, m_spacing, margin,
                                                half_angle, false);
            RayProjectionReport r;
            {
                py::gil_scoped_release release;
                r = import_tm25(path, out, st);
            }
            return projection_report(r);
        },
        py::arg("path"), py::arg("out"), py::arg("s_z") = RayProjectionSettings{}.s_z_m,
        py::arg("m_z") = RayProjectionSettings{}.m_z_m,
        py::arg("degree") = RayProjectionSettings{}.degree,
        py::arg("s_spacing") = RayProjectionSettings{}.s_spacing_m,
        py::arg("m_spacing") = RayProjectionSettings{}.m_spacing_m,
        py::arg("margin") = RayProjectionSettings{}.margin,
        py::arg("half_angle") = RayProjectionSettings{}.half_angle_deg,
        "Import a TM-25 ray file into the basis directly (as `nearfield import`); the file's "
        "units. Returns the report.");
    m.def(
        "disk_irradiance",
        [](double radius, double radiance, double distance, const Array& rho) {
            const auto r = values(rho, "rho");
            py::array_t<double> out = new_array({py::ssize_t(r.size())});
            for (std::size_t i = 0; i < r.size(); ++i)
                out.mutable_data()[i] =
                    disk_irradiance_closed_form(radius, radiance, distance, r[i]);
            return out;
        },
        py::arg("radius"), py::arg("radiance"), py::arg("distance"), py::arg("rho"),
        "Closed-form irradiance of a Lambertian disk on a parallel wall at distance, radial "
        "offsets rho (docs/DESIGN.md §6).");
}

}  // namespace

PYBIND11_MODULE(_nearfield, m) {
    m.doc() = "nearfield: measured near-field light sources (B-spline light fields, .nfl files)";
    // The pybind11 the module was built with: 2.10 (Debian's) deadlocked threads (issue 16).
    m.attr("_pybind11_version") =
        py::make_tuple(PYBIND11_VERSION_MAJOR, PYBIND11_VERSION_MINOR, PYBIND11_VERSION_PATCH);
    static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
    // The library's Error as nearfield.Error, InvalidArgument as ValueError; both carry the
    // parts of the message as attributes: file, field, expected, found (error.h).
    py::register_exception_translator([](std::exception_ptr p) {
        auto raise = [](PyObject* type, const Error& e) {
            py::object inst = py::reinterpret_borrow<py::object>(type)(e.what());
            inst.attr("file") = e.file();
            inst.attr("field") = e.field();
            inst.attr("expected") = e.expected();
            inst.attr("found") = e.found();
            PyErr_SetObject(type, inst.ptr());
        };
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InvalidArgument& e) {
            raise(PyExc_ValueError, e);
        } catch (const Error& e) {
            raise(error.ptr(), e);
        }
    });

    bind_light_field(m);
    bind_light_source(m);
    bind_progress(m);
    bind_threads(m);
    bind_transform(m);
    bind_conversion(m);
    bind_ray_sets(m);

    m.attr("__version__") = NEARFIELD_VERSION_STRING;
}

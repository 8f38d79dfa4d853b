// Wall maps and the far field (wall_map.h, wall_image.h, far_field.h): walls as classes with
// their pixels as numpy arrays, the comparisons users read (lit region, cut-off), and
// intensity tables.
#include <pybind11/stl.h>

#include <array>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "nearfield/far_field.h"
#include "nearfield/light_field.h"
#include "nearfield/output_file.h"
#include "nearfield/renderer/wall_render.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

namespace nearfield::python {

namespace {

py::array_t<double> grid(const std::vector<double>& v, std::size_t rows, std::size_t cols) {
    if (v.size() != rows * cols)
        throw InvalidArgument("values", std::to_string(rows) + " x " + std::to_string(cols),
                              std::to_string(v.size()) + " values");
    py::array_t<double> a = new_array({py::ssize_t(rows), py::ssize_t(cols)});
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

// The wall's pixels from the light field: near field (the exact quadrature) or far field,
// with the share of each pixel's light the file measured, as the CLI's render writes them.
WallMap light_field_wall(const LightField& lf, WallMap w, int channel, bool far_field) {
    lf.check_channel(channel);
    py::gil_scoped_release release;
    const auto xs = w.xs(), ys = w.ys();
    w.values = far_field ? lf.far_field_wall(w.distance_m, xs, ys, channel)
                         : lf.wall_irradiance(w.distance_m, xs, ys, channel);
    w.covered = lf.wall_coverage(w.distance_m, xs, ys, far_field);
    w.units = to_string(lf.header().units);
    return w;
}

void bind_wall_map(py::module_& m) {
    Struct<WallMap> w(m, "WallMap", DOC(WallMap));
    w.cls.def(py::init<>());
    w.rw("distance_m", &WallMap::distance_m, DOC(WallMap, distance_m))
        .rw("extent_m", &WallMap::extent_m, DOC(WallMap, extent_m))
        .ro("nx", &WallMap::nx, DOC(WallMap, nx))
        .ro("ny", &WallMap::ny, DOC(WallMap, ny))
        .get_set(
            "values", [](const WallMap& w) { return grid(w.values, w.ny, w.nx); },
            [](WallMap& w, const py::object& v) {
                const py::array a = as_array(v, "values");
                if (a.ndim() != 2) throw InvalidArgument("values", "a 2-D array", shape_of(a));
                w.ny = int(a.shape(0)), w.nx = int(a.shape(1));
                w.values = with_values(
                    a, [&](const auto* p) { return std::vector<double>(p, p + a.size()); });
                w.covered.clear();
            },
            doc(DOC(WallMap, values),
                "Python: a (ny, nx) array (a copy); setting it sets nx, ny "
                "and clears `covered`."))
        .rw("units", &WallMap::units, DOC(WallMap, units))
        .get(
            "covered",
            [](const WallMap& w) -> std::optional<py::array_t<double>> {
                if (w.covered.empty()) return std::nullopt;
                return grid(std::vector<double>(w.covered.begin(), w.covered.end()), w.ny, w.nx);
            },
            doc(DOC(WallMap, covered), "Python: (ny, nx) or None."))
        .repr();
    w.cls.def("xs", &WallMap::xs, DOC(WallMap, xs)).def("ys", &WallMap::ys, DOC(WallMap, ys));
    Struct<WallWindow>(m, "WallWindow", DOC(WallWindow))
        .rw("x_min_deg", &WallWindow::x_min_deg, DOC(WallWindow, x_min_deg))
        .rw("y_min_deg", &WallWindow::y_min_deg, DOC(WallWindow, y_min_deg))
        .rw("x_max_deg", &WallWindow::x_max_deg, DOC(WallWindow, x_max_deg))
        .rw("y_max_deg", &WallWindow::y_max_deg, DOC(WallWindow, y_max_deg))
        .rw("pixel_deg", &WallWindow::pixel_deg, DOC(WallWindow, pixel_deg))
        .keyword_init()
        .repr();
    // None: the C++ default argument (declared in the header only).
    m.def(
        "make_wall",
        [](double d, std::optional<double> half_angle, std::optional<int> pixels) {
            if (pixels && !half_angle)
                throw InvalidArgument("pixels", "half_angle_deg given with it", "pixels alone");
            return pixels       ? make_wall(d, *half_angle, *pixels)
                   : half_angle ? make_wall(d, *half_angle)
                                : make_wall(d);
        },
        py::arg("distance_m"), py::arg("half_angle_deg") = py::none(),
        py::arg("pixels") = py::none(), doc(DOC(make_wall), "Python: None keeps the C++ default."));
    m.def("make_wall", py::overload_cast<double, const WallWindow&>(&make_wall),
          py::arg("distance_m"), py::arg("window"), DOC(make_wall_2));
    m.def("read_wall_map", &read_wall_map, py::arg("path"), DOC(read_wall_map));
    m.def("write_wall_map", &write_wall_map, py::arg("dir"), py::arg("wall"),
          py::arg("title") = std::string(), DOC(write_wall_map));
    m.def("write_difference_map", &write_difference_map, py::arg("dir"), py::arg("a"), py::arg("b"),
          py::arg("title") = std::string(), DOC(write_difference_map));
}

void bind_wall_comparisons(py::module_& m) {
    Struct<WallError>(m, "WallError", DOC(WallError))
        .ro("rms_lit", &WallError::rms_lit, DOC(WallError, rms_lit))
        .ro("max_lit", &WallError::max_lit, DOC(WallError, max_lit))
        .ro("peak_ratio", &WallError::peak_ratio, DOC(WallError, peak_ratio))
        .ro("lit_threshold", &WallError::lit_threshold, DOC(WallError, lit_threshold))
        .ro("lit_pixels", &WallError::lit_pixels, DOC(WallError, lit_pixels))
        .ro("rms_rel_peak", &WallError::rms_rel_peak, DOC(WallError, rms_rel_peak))
        .ro("max_rel_peak", &WallError::max_rel_peak, DOC(WallError, max_rel_peak))
        .ro("peak", &WallError::peak, DOC(WallError, peak))
        .ro("pixels", &WallError::pixels, DOC(WallError, pixels))
        .repr();
    m.def(
        "compare_walls",
        [](const WallMap& a, const WallMap& b, double half_angle, std::optional<double> lit) {
            return lit ? compare_walls(a, b, half_angle, *lit) : compare_walls(a, b, half_angle);
        },
        py::arg("a"), py::arg("b"), py::arg("half_angle_deg"),
        py::arg("lit_threshold") = py::none(),
        doc(DOC(compare_walls), "Python: lit_threshold None keeps the C++ default."));
    Struct<CutOff>(m, "CutOff", DOC(CutOff))
        .ro("x_deg", &CutOff::x_deg, DOC(CutOff, x_deg))
        .ro("position_deg", &CutOff::position_deg, DOC(CutOff, position_deg))
        .ro("sharpness", &CutOff::sharpness, DOC(CutOff, sharpness))
        .ro("found", &CutOff::found, DOC(CutOff, found))
        .repr();
    m.def("find_cut_off", &find_cut_off, py::arg("wall"), py::arg("x_deg"),
          py::arg("floor") = kCutOffFloor, DOC(find_cut_off));
    Struct<WallProfile>(m, "WallProfile", DOC(WallProfile))
        .ro("x_deg", &WallProfile::x_deg, DOC(WallProfile, x_deg))
        .ro("beta_deg", &WallProfile::beta_deg, DOC(WallProfile, beta_deg))
        .ro("values", &WallProfile::values, DOC(WallProfile, values))
        .repr();
    m.def("vertical_profile", &vertical_profile, py::arg("wall"), py::arg("x_deg"),
          DOC(vertical_profile));
    m.def("hot_spot_x_deg", &hot_spot_x_deg, py::arg("wall"), DOC(hot_spot_x_deg));
    m.def("bin_wall", &bin_wall, py::arg("wall"), py::arg("n"), DOC(bin_wall));
}

void bind_far_field(py::module_& m) {
    Struct<IntensityTable>(m, "IntensityTable", DOC(IntensityTable))
        .ro("c_deg", &IntensityTable::c_deg, DOC(IntensityTable, c_deg))
        .ro("gamma_deg", &IntensityTable::gamma_deg, DOC(IntensityTable, gamma_deg))
        .get(
            "values",
            [](const IntensityTable& t) {
                return grid(t.values, t.c_deg.size(), t.gamma_deg.size());
            },
            doc(DOC(IntensityTable, values), "Python: a (len(c_deg), len(gamma_deg)) array."));
    m.def(
        "intensity_table",
        [](const LightField& lf, const std::vector<double>& c, const std::vector<double>& g,
           int channel) {
            return interruptible([&] { return intensity_table(lf, c, g, channel); });
        },
        py::arg("light_field"), py::arg("c_deg"), py::arg("gamma_deg"), py::arg("channel") = 0,
        doc(DOC(intensity_table), "Python: Ctrl-C stops it (KeyboardInterrupt)."));
    m.def(
        "intensity_grid",
        [](const LightField& lf, double c_step, double gamma_step, double gamma_max, int channel) {
            return interruptible(
                [&] { return intensity_grid(lf, c_step, gamma_step, gamma_max, channel); });
        },
        py::arg("light_field"), py::arg("c_step_deg"), py::arg("gamma_step_deg"),
        py::arg("gamma_max_deg") = 180.0, py::arg("channel") = 0,
        doc(DOC(intensity_grid), "Python: Ctrl-C stops it (KeyboardInterrupt)."));
    m.def(
        "flux_in_cone",
        [](const LightField& lf, std::array<double, 3> axis, double half_angle_deg, int channel) {
            lf.check_channel(channel);
            return flux_in_cone(lf, {axis[0], axis[1], axis[2]}, half_angle_deg, channel);
        },
        py::arg("light_field"), py::arg("axis"), py::arg("half_angle_deg"), py::arg("channel") = 0,
        DOC(flux_in_cone));
    Struct<NearFarDiscrepancy>(m, "NearFarDiscrepancy", DOC(NearFarDiscrepancy))
        .ro("distance_m", &NearFarDiscrepancy::distance_m, DOC(NearFarDiscrepancy, distance_m))
        .ro("rms_rel_peak", &NearFarDiscrepancy::rms_rel_peak,
            DOC(NearFarDiscrepancy, rms_rel_peak))
        .ro("max_rel_peak", &NearFarDiscrepancy::max_rel_peak,
            DOC(NearFarDiscrepancy, max_rel_peak))
        .repr();
    m.def(
        "near_far_discrepancy",
        [](const LightField& lf, double d, std::optional<double> half_angle,
           std::optional<int> pixels) {
            if (pixels && !half_angle)
                throw InvalidArgument("pixels", "half_angle_deg given with it", "pixels alone");
            py::gil_scoped_release release;
            return pixels       ? near_far_discrepancy(lf, d, *half_angle, *pixels)
                   : half_angle ? near_far_discrepancy(lf, d, *half_angle)
                                : near_far_discrepancy(lf, d);
        },
        py::arg("light_field"), py::arg("distance_m"), py::arg("half_angle_deg") = py::none(),
        py::arg("pixels") = py::none(),
        doc(DOC(near_far_discrepancy), "Python: None keeps the C++ default; channel 0."));
    m.def(
        "far_field_distance",
        [](const LightField& lf, double tol, double d_min, double d_max,
           std::optional<double> half_angle) {
            py::gil_scoped_release release;
            return half_angle ? far_field_distance(lf, tol, d_min, d_max, *half_angle)
                              : far_field_distance(lf, tol, d_min, d_max);
        },
        py::arg("light_field"), py::arg("tolerance"), py::arg("d_min"), py::arg("d_max"),
        py::arg("half_angle_deg") = py::none(),
        doc(DOC(far_field_distance), "Python: None keeps the C++ default; channel 0."));
}

// Walls as `nearfield render FILE --wall-distance ...` renders them (wall_render.h): the
// same library call, the same lines printed ("render: ..."), the same files in `out`.
void bind_wall_render(py::module_& m) {
    Struct<PhotonStats>(m, "PhotonStats",
                        "What a photon map traced: its photons, queries and times.")
        .ro("emitted", &PhotonStats::emitted, "photons emitted")
        .ro("stored", &PhotonStats::stored, "photons stored on a diffuse surface")
        .ro("rays", &PhotonStats::rays, DOC(PhotonStats, rays))
        .ro("seconds_tracing", &PhotonStats::seconds_tracing, "Embree tracing, thread time (s)")
        .ro("seconds_sampling", &PhotonStats::seconds_sampling,
            "emission sampling, thread time (s)")
        .repr();
    Struct<WallRenderSettings>(m, "WallRenderSettings", DOC(WallRenderSettings))
        .rw("distances_m", &WallRenderSettings::distances_m, DOC(WallRenderSettings, distances_m))
        .rw("method", &WallRenderSettings::method, DOC(WallRenderSettings, method))
        .rw("half_angle_deg", &WallRenderSettings::half_angle_deg,
            DOC(WallRenderSettings, half_angle_deg))
        .rw("pixels", &WallRenderSettings::pixels, DOC(WallRenderSettings, pixels))
        .rw("window", &WallRenderSettings::window, DOC(WallRenderSettings, window))
        .rw("photons", &WallRenderSettings::photons, DOC(WallRenderSettings, photons))
        .rw("k", &WallRenderSettings::k, DOC(WallRenderSettings, k))
        .rw("seed", &WallRenderSettings::seed, DOC(WallRenderSettings, seed))
        .rw("positive_photons", &WallRenderSettings::positive_photons,
            DOC(WallRenderSettings, positive_photons))
        .rw("far_field", &WallRenderSettings::far_field, DOC(WallRenderSettings, far_field))
        .rw("near_field", &WallRenderSettings::near_field, DOC(WallRenderSettings, near_field))
        .rw("far_tolerance", &WallRenderSettings::far_tolerance,
            DOC(WallRenderSettings, far_tolerance))
        .rw("difference", &WallRenderSettings::difference, DOC(WallRenderSettings, difference))
        .rw("within_deg", &WallRenderSettings::within_deg, DOC(WallRenderSettings, within_deg))
        .keyword_init()
        .repr();
    Struct<RenderedWall>(m, "RenderedWall", DOC(RenderedWall))
        .ro("distance_m", &RenderedWall::distance_m, DOC(RenderedWall, distance_m))
        .ro("far_field", &RenderedWall::far_field, DOC(RenderedWall, far_field))
        .ro("wall", &RenderedWall::wall, DOC(RenderedWall, wall))
        .ro("title", &RenderedWall::title, DOC(RenderedWall, title))
        .ro("seconds", &RenderedWall::seconds, DOC(RenderedWall, seconds))
        .ro("k", &RenderedWall::k, DOC(RenderedWall, k))
        .ro("photon_stats", &RenderedWall::photon_stats, DOC(RenderedWall, photon_stats))
        .ro("vs_quadrature", &RenderedWall::vs_quadrature, DOC(RenderedWall, vs_quadrature))
        .ro("far_wall", &RenderedWall::far_wall, DOC(RenderedWall, far_wall))
        .ro("near_vs_far", &RenderedWall::near_vs_far, DOC(RenderedWall, near_vs_far))
        .repr();
    Struct<WallRenderReport>(m, "WallRenderReport", DOC(WallRenderReport))
        .ro("far_field_distance_m", &WallRenderReport::far_field_distance_m,
            DOC(WallRenderReport, far_field_distance_m))
        .ro("far_field_found", &WallRenderReport::far_field_found,
            DOC(WallRenderReport, far_field_found))
        .ro("plan", &WallRenderReport::plan, DOC(WallRenderReport, plan))
        .ro("walls", &WallRenderReport::walls, DOC(WallRenderReport, walls))
        .repr();
    m.def(
        "render_walls",
        [](const LightField& lf, std::optional<WallRenderSettings> settings,
           std::optional<std::string> out, bool quiet, const py::kwargs& fields) {
            WallRenderSettings s = settings.value_or(WallRenderSettings{});
            set_fields(s, fields);
            // Every file written, checked before any work (output_file.h), as the CLI does.
            if (out) {
                OutputPlan files;
                for (double d : s.distances_m)
                    plan_rendered_wall(files, *out, d, !s.far_field && s.difference);
                files.check();
            }
            // The lines printed as the CLI prints them, on Python's stdout (GIL taken for
            // each: the call runs on a worker thread, interruptible's).
            const auto log = [quiet](const std::string& line) {
                if (quiet) return;
                const py::gil_scoped_acquire gil;
                py::print("render: " + line, py::arg("flush") = true);
            };
            WallRenderReport r = interruptible([&] { return render_walls(lf, s, log); });
            if (out) {
                const OutputFolder folder(*out);
                for (const auto& w : r.walls) {
                    const auto written = write_rendered_wall(*out, w.wall, w.title,
                                                             w.far_wall ? &*w.far_wall : nullptr);
                    char secs[32];
                    std::snprintf(secs, sizeof secs, "%.2f", w.seconds);
                    log(written.wall + " in " + secs + " s");
                    if (w.far_wall) {
                        std::snprintf(secs, sizeof secs, "%.2f", w.distance_m);
                        log(std::string("near - far at ") + secs + " m: " + written.difference +
                            " (far field " + written.far_field + ")");
                    }
                }
            }
            return r;
        },
        py::arg("light_field"), py::arg("settings") = py::none(), py::arg("out") = py::none(),
        py::kw_only(), py::arg("quiet").noconvert() = false,
        doc(DOC(render_walls),
            "Python: settings (a WallRenderSettings) and/or its fields as keywords "
            "(distances_m=[1.2, 3], method='quadrature', ...); `out`: the folder the walls are "
            "written into as `nearfield render --out` writes them (wall, far-field wall, "
            "difference), every file checked before any work; the lines the command prints "
            "are printed unless quiet. Ctrl-C stops it (KeyboardInterrupt)."));
}

}  // namespace

void bind_walls(py::module_& m) {
    bind_wall_map(m);
    bind_wall_comparisons(m);
    bind_far_field(m);
    bind_wall_render(m);
    py::type::of<LightField>().attr("wall") = py::cpp_function(
        &light_field_wall, py::is_method(py::type::of<LightField>()), py::name("wall"),
        py::arg("wall"), py::arg("channel") = 0, py::arg("far_field").noconvert() = false,
        doc(DOC(LightField, wall_irradiance),
            "Python: the pixels of `wall` (a WallMap, e.g. make_wall(...)) filled, near field "
            "or far_field, with `covered` (LightField.wall_coverage): a new WallMap."));
}

}  // namespace nearfield::python

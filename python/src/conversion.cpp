// The acquisition chain and its settings and reports as classes (converter.h, nonnegative.h,
// rig_knobs.h, ray_projection.h, tm25.h, ies.h, eulumdat.h, header.h): the settings start
// from the C++ defaults (declared in the headers only) and the long calls stop on Ctrl-C.
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "nearfield/converter.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/ray_projection.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/luminaire_factory.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/simulator/rig_knobs.h"

namespace nearfield::python {

namespace {

// What simulate() returns: the rig's report and where its manifest is.
struct Simulation {
    SimulationReport report;
    std::string manifest;
};

template <typename T>
py::tuple tuple_of(const T& a) {
    py::tuple t(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) t[i] = a[i];
    return t;
}

void bind_nonnegative_settings(py::module_& m) {
    Struct<NonnegativeSettings>(m, "NonnegativeSettings", DOC(NonnegativeSettings))
        .get_set(
            "method", [](const NonnegativeSettings& s) { return std::string(to_string(s.method)); },
            [](NonnegativeSettings& s, const std::string& v) { s.method = nonnegative_method(v); },
            DOC(nonnegative_method))
        .get_set(
            "refine", [](const NonnegativeSettings& s) { return refinement_name(s); },
            [](NonnegativeSettings& s, const std::string& v) { set_refinement(s, v); },
            DOC(set_refinement))
        .get_set(
            "refine_axes", [](const NonnegativeSettings& s) { return tuple_of(s.refine); },
            [](NonnegativeSettings& s, std::array<StrictBool, 4> v) {
                for (std::size_t a = 0; a < 4; ++a) s.refine[a] = v[a].value;
            },
            DOC(NonnegativeSettings, refine))
        .rw("max_coefficients", &NonnegativeSettings::max_coefficients,
            DOC(NonnegativeSettings, max_coefficients))
        .rw("iterations", &NonnegativeSettings::iterations, DOC(NonnegativeSettings, iterations))
        .rw("max_iterations", &NonnegativeSettings::max_iterations,
            DOC(NonnegativeSettings, max_iterations))
        .rw("tolerance", &NonnegativeSettings::tolerance, DOC(NonnegativeSettings, tolerance))
        .get_set(
            "weight", [](const NonnegativeSettings& s) { return std::string(to_string(s.weight)); },
            [](NonnegativeSettings& s, const std::string& v) { s.weight = nonnegative_weight(v); },
            DOC(nonnegative_weight))
        .rw("keep_flux", &NonnegativeSettings::keep_flux, DOC(NonnegativeSettings, keep_flux))
        .rw("threads", &NonnegativeSettings::threads, DOC(NonnegativeSettings, threads))
        .keyword_init()
        .repr();
}

void bind_convert_options(py::module_& m) {
    Struct<ConvertOptions>(m, "ConvertOptions", DOC(ConvertOptions))
        .rw("dual", &ConvertOptions::dual, DOC(ConvertOptions, dual))
        .rw("threads", &ConvertOptions::threads, DOC(ConvertOptions, threads))
        .rw("nonnegative", &ConvertOptions::nonnegative, DOC(ConvertOptions, nonnegative))
        .rw("nonnegative_settings", &ConvertOptions::nonnegative_settings,
            DOC(ConvertOptions, nonnegative_settings))
        .get_set(
            "storage",
            [](const ConvertOptions& o) { return std::string(to_string(o.sample_type)); },
            [](ConvertOptions& o, const std::string& v) {
                o.sample_type = sample_type_from_name(v);
            },
            DOC(ConvertOptions, sample_type))
        .keyword_init()
        .repr();
}

void bind_rig_knobs(py::module_& m) {
    Struct<RigKnobs> k(m, "RigKnobs", DOC(RigKnobs));
    k.rw("rig", &RigKnobs::rig, DOC(RigKnobs, rig))
        .rw("preset", &RigKnobs::preset, DOC(RigKnobs, preset))
        .rw("rays", &RigKnobs::rays, DOC(RigKnobs, rays))
        .rw("seed", &RigKnobs::seed, DOC(RigKnobs, seed))
        .rw("threads", &RigKnobs::threads, DOC(RigKnobs, threads))
        .rw("slide_range", &RigKnobs::slide_range, DOC(RigKnobs, slide_range))
        .rw("margin", &RigKnobs::margin, DOC(RigKnobs, margin))
        .rw("filter_distance_m", &RigKnobs::filter_distance_m, DOC(RigKnobs, filter_distance_m))
        .rw("filter_spacing_m", &RigKnobs::filter_spacing_m, DOC(RigKnobs, filter_spacing_m))
        .rw("screen_distance_m", &RigKnobs::screen_distance_m, DOC(RigKnobs, screen_distance_m))
        .rw("screen_spacing_m", &RigKnobs::screen_spacing_m, DOC(RigKnobs, screen_spacing_m))
        .rw("degree", &RigKnobs::degree, DOC(RigKnobs, degree))
        .rw("screen_size_m", &RigKnobs::screen_size_m, DOC(RigKnobs, screen_size_m))
        .rw("screen_pixels", &RigKnobs::screen_pixels, DOC(RigKnobs, screen_pixels))
        .rw("camera_noise", &RigKnobs::camera_noise, DOC(RigKnobs, camera_noise))
        .rw("full_well_e", &RigKnobs::full_well_e, DOC(RigKnobs, full_well_e))
        .rw("read_noise_e", &RigKnobs::read_noise_e, DOC(RigKnobs, read_noise_e))
        .rw("projection", &RigKnobs::projection, DOC(RigKnobs, projection))
        .rw("position", &RigKnobs::position, DOC(RigKnobs, position))
        .rw("screen", &RigKnobs::screen, DOC(RigKnobs, screen))
        .keyword_init()
        .repr();
}

void bind_projection_settings(py::module_& m) {
    Struct<RayProjectionSettings>(m, "RayProjectionSettings", DOC(RayProjectionSettings))
        .rw("s_z_m", &RayProjectionSettings::s_z_m, DOC(RayProjectionSettings, s_z_m))
        .rw("m_z_m", &RayProjectionSettings::m_z_m, DOC(RayProjectionSettings, m_z_m))
        .rw("degree", &RayProjectionSettings::degree, DOC(RayProjectionSettings, degree))
        .rw("s_spacing_m", &RayProjectionSettings::s_spacing_m,
            DOC(RayProjectionSettings, s_spacing_m))
        .rw("m_spacing_m", &RayProjectionSettings::m_spacing_m,
            DOC(RayProjectionSettings, m_spacing_m))
        .rw("margin", &RayProjectionSettings::margin, DOC(RayProjectionSettings, margin))
        .rw("half_angle_deg", &RayProjectionSettings::half_angle_deg,
            DOC(RayProjectionSettings, half_angle_deg))
        .rw("photometric", &RayProjectionSettings::photometric,
            DOC(RayProjectionSettings, photometric))
        .rw("threads", &RayProjectionSettings::threads, DOC(RayProjectionSettings, threads))
        .rw("nonnegative", &RayProjectionSettings::nonnegative,
            DOC(RayProjectionSettings, nonnegative))
        .rw("nonnegative_settings", &RayProjectionSettings::nonnegative_settings,
            DOC(RayProjectionSettings, nonnegative_settings))
        .keyword_init()
        .repr();
}

void bind_export_options(py::module_& m) {
    Struct<IesExportOptions>(m, "IesExportOptions", DOC(IesExportOptions))
        .rw("c_step_deg", &IesExportOptions::c_step_deg, DOC(IesExportOptions, c_step_deg))
        .rw("gamma_step_deg", &IesExportOptions::gamma_step_deg,
            DOC(IesExportOptions, gamma_step_deg))
        .rw("gamma_max_deg", &IesExportOptions::gamma_max_deg, DOC(IesExportOptions, gamma_max_deg))
        .rw("flux_tolerance", &IesExportOptions::flux_tolerance,
            DOC(IesExportOptions, flux_tolerance))
        .rw("height_m", &IesExportOptions::height_m, DOC(IesExportOptions, height_m))
        .rw("efficacy_lm_per_w", &IesExportOptions::efficacy_lm_per_w,
            DOC(IesExportOptions, efficacy_lm_per_w))
        .rw("test", &IesExportOptions::test, DOC(IesExportOptions, test))
        .rw("luminaire", &IesExportOptions::luminaire, DOC(IesExportOptions, luminaire))
        .keyword_init()
        .repr();
    Struct<EulumdatExportOptions>(m, "EulumdatExportOptions", DOC(EulumdatExportOptions))
        .rw("c_step_deg", &EulumdatExportOptions::c_step_deg,
            DOC(EulumdatExportOptions, c_step_deg))
        .rw("gamma_step_deg", &EulumdatExportOptions::gamma_step_deg,
            DOC(EulumdatExportOptions, gamma_step_deg))
        .rw("flux_tolerance", &EulumdatExportOptions::flux_tolerance,
            DOC(EulumdatExportOptions, flux_tolerance))
        .rw("height_mm", &EulumdatExportOptions::height_mm, DOC(EulumdatExportOptions, height_mm))
        .rw("efficacy_lm_per_w", &EulumdatExportOptions::efficacy_lm_per_w,
            DOC(EulumdatExportOptions, efficacy_lm_per_w))
        .keyword_init()
        .repr();
}

}  // namespace

void bind_settings(py::module_& m) {
    bind_nonnegative_settings(m);
    bind_convert_options(m);
    bind_rig_knobs(m);
    bind_projection_settings(m);
    bind_export_options(m);
}

namespace {

void bind_header(py::module_& m) {
    Struct<BasisInfo>(m, "BasisInfo", DOC(BasisInfo))
        .ro("degree", &BasisInfo::degree, DOC(BasisInfo, degree))
        .get(
            "spacing_m", [](const BasisInfo& b) { return tuple_of(b.spacing_m); },
            DOC(BasisInfo, spacing_m))
        .get(
            "origin_m", [](const BasisInfo& b) { return tuple_of(b.origin_m); },
            DOC(BasisInfo, origin_m))
        .get(
            "count", [](const BasisInfo& b) { return tuple_of(b.count); }, DOC(BasisInfo, count))
        .repr();
    Struct<Provenance>(m, "Provenance", DOC(Provenance))
        .ro("software", &Provenance::software, DOC(Provenance, software))
        .ro("manifest_hash", &Provenance::manifest_hash, DOC(Provenance, manifest_hash))
        .ro("dual_method", &Provenance::dual_method, DOC(Provenance, dual_method))
        .ro("dual_taps", &Provenance::dual_taps, DOC(Provenance, dual_taps))
        .ro("nonnegative", &Provenance::nonnegative, DOC(Provenance, nonnegative))
        .ro("nonnegative_method", &Provenance::nonnegative_method,
            DOC(Provenance, nonnegative_method))
        .ro("nonnegative_iterations", &Provenance::nonnegative_iterations,
            DOC(Provenance, nonnegative_iterations))
        .ro("nonnegative_residual", &Provenance::nonnegative_residual,
            DOC(Provenance, nonnegative_residual))
        .ro("nonnegative_converged", &Provenance::nonnegative_converged,
            DOC(Provenance, nonnegative_converged))
        .ro("nonnegative_measurement_residual", &Provenance::nonnegative_measurement_residual,
            DOC(Provenance, nonnegative_measurement_residual))
        .ro("created_utc", &Provenance::created_utc, DOC(Provenance, created_utc))
        .repr();
    Struct<NflHeader>(m, "NflHeader", DOC(NflHeader))
        .ro("format_version", &NflHeader::version, DOC(NflHeader, version))
        .get(
            "configuration",
            [](const NflHeader& h) { return std::string(to_string(h.configuration)); },
            DOC(NflHeader, configuration))
        .get(
            "s_z_m", [](const NflHeader& h) { return h.planar.s_z_m; }, DOC(PlanarGeometry, s_z_m))
        .get(
            "m_z_m", [](const NflHeader& h) { return h.planar.m_z_m; }, DOC(PlanarGeometry, m_z_m))
        .get(
            "radius_s_m", [](const NflHeader& h) { return h.cylindrical.radius_s_m; },
            DOC(CylindricalGeometry, radius_s_m))
        .get(
            "radius_m_m", [](const NflHeader& h) { return h.cylindrical.radius_m_m; },
            DOC(CylindricalGeometry, radius_m_m))
        .ro("basis_s", &NflHeader::basis_s, DOC(NflHeader, basis_s))
        .ro("basis_m", &NflHeader::basis_m, DOC(NflHeader, basis_m))
        .ro("channels", &NflHeader::channels, DOC(NflHeader, channels))
        .ro("wavelengths_nm", &NflHeader::wavelengths_nm, DOC(NflHeader, wavelengths_nm))
        .get(
            "units", [](const NflHeader& h) { return std::string(to_string(h.units)); },
            DOC(NflHeader, units))
        .ro("flux", &NflHeader::flux, DOC(NflHeader, flux))
        .ro("scale", &NflHeader::scale, DOC(NflHeader, scale))
        .ro("min_coefficient", &NflHeader::min_coefficient, DOC(NflHeader, min_coefficient))
        .ro("abs_flux_ratio", &NflHeader::abs_flux_ratio, DOC(NflHeader, abs_flux_ratio))
        .ro("provenance", &NflHeader::provenance, DOC(NflHeader, provenance))
        .get(
            "storage", [](const NflHeader& h) { return std::string(to_string(h.sample_type)); },
            DOC(NflHeader, sample_type))
        .ro("checksum", &NflHeader::checksum, DOC(NflHeader, checksum))
        .get(
            "luminaire_to_world", [](const NflHeader& h) { return tuple_of(h.luminaire_to_world); },
            DOC(NflHeader, luminaire_to_world))
        .repr();
}

void bind_conversion_reports(py::module_& m) {
    Struct<NonnegativeReport>(m, "NonnegativeReport", DOC(NonnegativeReport))
        .get(
            "method", [](const NonnegativeReport& r) { return std::string(to_string(r.method)); },
            DOC(NonnegativeReport, method))
        .ro("iterations", &NonnegativeReport::iterations, DOC(NonnegativeReport, iterations))
        .ro("residual", &NonnegativeReport::residual, DOC(NonnegativeReport, residual))
        .ro("converged", &NonnegativeReport::converged, DOC(NonnegativeReport, converged))
        .ro("measurement_residual", &NonnegativeReport::measurement_residual,
            DOC(NonnegativeReport, measurement_residual))
        .ro("misfit", &NonnegativeReport::misfit, DOC(NonnegativeReport, misfit))
        .ro("min_exact", &NonnegativeReport::min_exact, DOC(NonnegativeReport, min_exact))
        .ro("negative_exact", &NonnegativeReport::negative_exact,
            DOC(NonnegativeReport, negative_exact))
        .ro("zero", &NonnegativeReport::zero, DOC(NonnegativeReport, zero))
        .ro("flux_scale", &NonnegativeReport::flux_scale, DOC(NonnegativeReport, flux_scale))
        .get(
            "refined", [](const NonnegativeReport& r) { return refinement_name(r.refined); },
            DOC(NonnegativeReport, refined))
        .get(
            "refined_axes", [](const NonnegativeReport& r) { return tuple_of(r.refined); },
            DOC(NonnegativeReport, refined))
        .ro("seconds", &NonnegativeReport::seconds, DOC(NonnegativeReport, seconds))
        .repr();
    Struct<ConvertReport>(m, "ConvertReport", DOC(ConvertReport))
        .ro("images", &ConvertReport::images, DOC(ConvertReport, images))
        .get(
            "counts", [](const ConvertReport& r) { return tuple_of(r.counts); },
            DOC(ConvertReport, counts))
        .ro("seconds", &ConvertReport::seconds, DOC(ConvertReport, seconds))
        .ro("flux", &ConvertReport::flux, DOC(ConvertReport, flux))
        .ro("negative_fraction", &ConvertReport::negative_fraction,
            DOC(ConvertReport, negative_fraction))
        .ro("border_energy_fraction", &ConvertReport::border_energy_fraction,
            DOC(ConvertReport, border_energy_fraction))
        .ro("roundtrip_residual", &ConvertReport::roundtrip_residual,
            DOC(ConvertReport, roundtrip_residual))
        .ro("min_coefficient", &ConvertReport::min_coefficient, DOC(ConvertReport, min_coefficient))
        .ro("abs_flux_ratio", &ConvertReport::abs_flux_ratio, DOC(ConvertReport, abs_flux_ratio))
        .ro("nonnegative", &ConvertReport::nonnegative, DOC(ConvertReport, nonnegative))
        .get(
            "solve",
            [](const ConvertReport& r) -> std::optional<NonnegativeReport> {
                if (!r.nonnegative) return std::nullopt;
                return r.solve;
            },
            doc(DOC(ConvertReport, solve), "Python: None unless the projection was used."))
        .ro("negative_pixels", &ConvertReport::negative_pixels, DOC(ConvertReport, negative_pixels))
        .ro("saturated_pixels", &ConvertReport::saturated_pixels,
            DOC(ConvertReport, saturated_pixels))
        .ro("warnings", &ConvertReport::warnings, DOC(ConvertReport, warnings))
        .repr();
    Struct<RayProjectionReport>(m, "RayProjectionReport", DOC(RayProjectionReport))
        .ro("rays", &RayProjectionReport::rays, DOC(RayProjectionReport, rays))
        .ro("used", &RayProjectionReport::used, DOC(RayProjectionReport, used))
        .ro("s_z_m", &RayProjectionReport::s_z_m, DOC(RayProjectionReport, s_z_m))
        .ro("s_spacing_m", &RayProjectionReport::s_spacing_m, DOC(RayProjectionReport, s_spacing_m))
        .ro("origin_extent_m", &RayProjectionReport::origin_extent_m,
            DOC(RayProjectionReport, origin_extent_m))
        .ro("flux_in", &RayProjectionReport::flux_in, DOC(RayProjectionReport, flux_in))
        .ro("flux_used", &RayProjectionReport::flux_used, DOC(RayProjectionReport, flux_used))
        .ro("flux", &RayProjectionReport::flux, DOC(RayProjectionReport, flux))
        .get(
            "counts", [](const RayProjectionReport& r) { return tuple_of(r.counts); },
            DOC(RayProjectionReport, counts))
        .ro("photometric", &RayProjectionReport::photometric, DOC(RayProjectionReport, photometric))
        .ro("seconds", &RayProjectionReport::seconds, DOC(RayProjectionReport, seconds))
        .ro("nonnegative", &RayProjectionReport::nonnegative, DOC(RayProjectionReport, nonnegative))
        .ro("warnings", &RayProjectionReport::warnings, DOC(RayProjectionReport, warnings))
        .repr();
}

void bind_other_reports(py::module_& m) {
    Struct<Simulation>(m, "SimulationReport", DOC(SimulationReport))
        .get(
            "rays", [](const Simulation& s) { return s.report.rays; }, DOC(SimulationReport, rays))
        .get(
            "seconds", [](const Simulation& s) { return s.report.seconds; },
            DOC(SimulationReport, seconds))
        .get(
            "images", [](const Simulation& s) { return s.report.images; },
            DOC(SimulationReport, images))
        .get(
            "grid", [](const Simulation& s) { return tuple_of(s.report.grid); },
            DOC(SimulationReport, grid))
        .get(
            "flux_emitted_w", [](const Simulation& s) { return s.report.flux_emitted_w; },
            DOC(SimulationReport, flux_emitted_w))
        .get(
            "lab_seconds", [](const Simulation& s) { return s.report.cost.lab_seconds; },
            DOC(AcquisitionCost, lab_seconds))
        .ro("manifest", &Simulation::manifest, "The acquisition's manifest.json (its path).")
        .repr();
    Struct<TableFluxRules>(m, "TableFluxRules", DOC(TableFluxRules))
        .ro("exact", &TableFluxRules::exact, DOC(TableFluxRules, exact))
        .ro("trapezoid", &TableFluxRules::trapezoid, DOC(TableFluxRules, trapezoid))
        .ro("zonal", &TableFluxRules::zonal, DOC(TableFluxRules, zonal))
        .ro("plane_mean", &TableFluxRules::plane_mean, DOC(TableFluxRules, plane_mean))
        .repr();
    Struct<IesFile>(m, "IesFile", DOC(IesFile))
        .ro("vertical_deg", &IesFile::vertical_deg, DOC(IesFile, vertical_deg))
        .ro("horizontal_deg", &IesFile::horizontal_deg, DOC(IesFile, horizontal_deg))
        .get(
            "candela",
            [](const IesFile& f) {
                py::array_t<double> a = new_array(
                    {py::ssize_t(f.horizontal_deg.size()), py::ssize_t(f.vertical_deg.size())});
                std::copy(f.candela.begin(), f.candela.end(), a.mutable_data());
                return a;
            },
            doc(DOC(IesFile, candela), "Python: (horizontal, vertical) array."))
        .ro("clamped_values", &IesFile::clamped_values, DOC(IesFile, clamped_values))
        .ro("clamped_flux_fraction", &IesFile::clamped_flux_fraction,
            DOC(IesFile, clamped_flux_fraction))
        .ro("flux_ratio", &IesFile::flux_ratio, DOC(IesFile, flux_ratio))
        .ro("flux_ratios", &IesFile::flux_ratios, DOC(IesFile, flux_ratios))
        .ro("uncovered_values", &IesFile::uncovered_values, DOC(IesFile, uncovered_values))
        .ro("covered_gamma_max_deg", &IesFile::covered_gamma_max_deg,
            DOC(IesFile, covered_gamma_max_deg));
    Struct<EulumdatFile>(m, "EulumdatFile", DOC(EulumdatFile))
        .ro("c_deg", &EulumdatFile::c_deg, DOC(EulumdatFile, c_deg))
        .ro("gamma_deg", &EulumdatFile::gamma_deg, DOC(EulumdatFile, gamma_deg))
        .get(
            "cd_per_klm",
            [](const EulumdatFile& f) {
                py::array_t<double> a =
                    new_array({py::ssize_t(f.c_deg.size()), py::ssize_t(f.gamma_deg.size())});
                std::copy(f.cd_per_klm.begin(), f.cd_per_klm.end(), a.mutable_data());
                return a;
            },
            doc(DOC(EulumdatFile, cd_per_klm), "Python: (C, gamma) array."))
        .ro("lamp_flux_lm", &EulumdatFile::lamp_flux_lm, DOC(EulumdatFile, lamp_flux_lm))
        .ro("clamped_values", &EulumdatFile::clamped_values, DOC(EulumdatFile, clamped_values))
        .ro("clamped_flux_fraction", &EulumdatFile::clamped_flux_fraction,
            DOC(EulumdatFile, clamped_flux_fraction))
        .ro("flux_ratio", &EulumdatFile::flux_ratio, DOC(EulumdatFile, flux_ratio))
        .ro("flux_ratios", &EulumdatFile::flux_ratios, DOC(EulumdatFile, flux_ratios))
        .ro("uncovered_values", &EulumdatFile::uncovered_values,
            DOC(EulumdatFile, uncovered_values));
    m.def("read_ies", &read_ies, py::arg("path"), DOC(read_ies));
    m.def("read_eulumdat", &read_eulumdat, py::arg("path"), DOC(read_eulumdat));
}

}  // namespace

void bind_reports(py::module_& m) {
    bind_header(m);
    bind_conversion_reports(m);
    bind_other_reports(m);
}

namespace {

ConvertReport convert(const std::string& manifest, const std::string& out,
                      std::optional<ConvertOptions> options, std::optional<std::string> dual,
                      std::optional<int> threads, std::optional<bool> nonnegative,
                      std::optional<std::string> method, std::optional<int> iterations,
                      std::optional<std::string> refine, std::optional<double> tolerance,
                      std::optional<std::string> storage) {
    ConvertOptions opt = options.value_or(ConvertOptions{});
    NonnegativeSettings& s = opt.nonnegative_settings;
    if (dual) opt.dual = *dual;
    if (threads) opt.threads = *threads;
    if (nonnegative) opt.nonnegative = *nonnegative;
    if (method) s.method = nonnegative_method(*method);
    if (iterations) s.iterations = *iterations;
    if (refine) set_refinement(s, *refine);
    if (tolerance) s.tolerance = *tolerance;
    if (storage) opt.sample_type = sample_type_from_name(*storage);
    return interruptible([&] { return convert_acquisition(manifest, out, opt); });
}

// `size` and `strength` (None: the library's default) as LuminaireSpec's fields of the kind;
// a value given is the library's to check (make_luminaire), never replaced by the default.
std::unique_ptr<Luminaire> luminaire(const std::string& kind, std::optional<double> size,
                                     std::optional<double> strength) {
    LuminaireSpec spec;
    spec.kind = kind;
    if (kind == "tm25")
        throw InvalidArgument("luminaire", "'disk', 'point' or 'headlight'", "'" + kind + "'");
    if (size && kind != "disk")
        throw InvalidArgument("size", "no size for a '" + kind + "' luminaire (the disk's radius)",
                              message_number(*size));
    if (size) spec.disk_radius_m = *size;
    if (strength) spec.radiance = spec.intensity_w_sr = spec.headlight_flux_w = *strength;
    return make_luminaire(spec);
}

Simulation simulate(const std::string& kind, const std::string& out, std::optional<RigKnobs> knobs,
                    std::optional<double> size, std::optional<double> strength,
                    const py::kwargs& fields) {
    const auto lum = luminaire(kind, size, strength);
    RigKnobs k = knobs.value_or(RigKnobs{});
    set_fields(k, fields);  // by name: rig_knobs.h decides what they mean
    Simulation s;
    s.report = interruptible([&] { return simulate_rig(*lum, k, out).report; });
    s.manifest = out + "/manifest.json";
    return s;
}

}  // namespace

void bind_conversion(py::module_& m) {
    m.def(
        "read_header", [](const std::string& path) { return read_nfl_header(path); },
        py::arg("path"), DOC(read_nfl_header));
    m.def("convert", &convert, py::arg("manifest"), py::arg("out"), py::arg("options") = py::none(),
          py::kw_only(), py::arg("dual") = py::none(), py::arg("threads") = py::none(),
          py::arg("nonnegative").noconvert() = py::none(), py::arg("method") = py::none(),
          py::arg("iterations") = py::none(), py::arg("refine") = py::none(),
          py::arg("tolerance") = py::none(), py::arg("storage") = py::none(),
          doc(DOC(convert_acquisition),
              "Python: options (ConvertOptions; None: its defaults), then keyword arguments "
              "that override its fields: dual, threads, nonnegative, storage, and the "
              "non-negative projection's method, iterations, refine, tolerance. Returns the "
              "ConvertReport. Ctrl-C stops it (KeyboardInterrupt; nothing is written)."));
    m.def("simulate", &simulate, py::arg("luminaire"), py::arg("out"),
          py::arg("knobs") = py::none(), py::kw_only(), py::arg("size") = py::none(),
          py::arg("strength") = py::none(),
          doc(DOC(simulate_rig),
              "Python: the luminaire by kind ('disk': size = radius m, strength = radiance; "
              "'point': strength = intensity W/sr; 'headlight': strength = flux W; None: the "
              "library's default; a value given is checked, never replaced), knobs (RigKnobs; "
              "None: its defaults) and keyword "
              "arguments that set RigKnobs' fields by name (rays=..., filter_distance_m=...). "
              "Returns a SimulationReport. Ctrl-C stops it (KeyboardInterrupt)."));
}

namespace {

// A TM-25 file's rays as arrays in the luminaire frame (flux_rays) and its header.
struct Tm25Rays {
    py::array_t<double> origins, directions, flux;
    bool photometric = false;
    std::string name, manufacturer, date;
    double header_flux = 0, rays_flux = 0;
    std::vector<std::string> warnings;
};

Tm25Rays read_tm25_rays(const std::string& path) {
    Tm25Rays r;
    std::vector<FluxRay> rays;
    Tm25RaySet set;
    {
        py::gil_scoped_release release;
        set = read_tm25(path);
        rays = flux_rays(set);
    }
    const auto n = py::ssize_t(rays.size());
    r.origins = new_array({n, 3}), r.directions = new_array({n, 3}), r.flux = new_array({n});
    for (std::size_t i = 0; i < rays.size(); ++i) {
        put(r.origins.mutable_data(), i, rays[i].origin);
        put(r.directions.mutable_data(), i, rays[i].direction);
        r.flux.mutable_data()[i] = rays[i].flux;
    }
    r.photometric = set.photometric();
    r.name = set.name, r.manufacturer = set.manufacturer, r.date = set.date;
    r.header_flux = r.photometric ? set.luminous_flux : set.radiant_flux;
    r.rays_flux = set.rays_flux;
    r.warnings = set.warnings;
    return r;
}

}  // namespace

void bind_ray_sets(py::module_& m) {
    Struct<Tm25Rays>(m, "Tm25Rays", doc(DOC(read_tm25), DOC(flux_rays)))
        .ro("origins", &Tm25Rays::origins, "(N, 3), m, luminaire frame")
        .ro("directions", &Tm25Rays::directions, "(N, 3), unit")
        .ro("flux", &Tm25Rays::flux, "(N,), W or lm (the file's primary quantity)")
        .ro("photometric", &Tm25Rays::photometric, "the flux is lm (else W)")
        .ro("name", &Tm25Rays::name, "the file's name field")
        .ro("manufacturer", &Tm25Rays::manufacturer, "the file's manufacturer field")
        .ro("date", &Tm25Rays::date, "the file's date field")
        .ro("header_flux", &Tm25Rays::header_flux, DOC(Tm25RaySet, luminous_flux))
        .ro("rays_flux", &Tm25Rays::rays_flux, DOC(Tm25RaySet, rays_flux))
        .ro("warnings", &Tm25Rays::warnings, DOC(Tm25RaySet, warnings))
        .repr();
    m.def("read_tm25", &read_tm25_rays, py::arg("path"),
          doc(DOC(read_tm25), "Python: the rays as arrays (Tm25Rays); project_rays takes them."));
    m.def(
        "project_rays",
        [](const py::object& origins, const py::object& directions, const py::object& flux,
           const std::string& out, std::optional<RayProjectionSettings> settings,
           const py::kwargs& fields) {
            const auto o = vectors(origins, "origins"), d = vectors(directions, "directions");
            const auto f = values(flux, "flux");
            if (o.size() != d.size() || o.size() != f.size())
                throw InvalidArgument("origins, directions, flux", "the same number of rays",
                                      std::to_string(o.size()) + ", " + std::to_string(d.size()) +
                                          ", " + std::to_string(f.size()));
            std::vector<FluxRay> rays(o.size());
            for (std::size_t i = 0; i < rays.size(); ++i) rays[i] = {o[i], d[i], f[i]};
            RayProjectionSettings st = settings.value_or(RayProjectionSettings{});
            set_fields(st, fields);
            return interruptible([&] { return project_rays(rays, out, st); });
        },
        py::arg("origins"), py::arg("directions"), py::arg("flux"), py::arg("out"),
        py::arg("settings") = py::none(),
        doc(DOC(project_rays),
            "Python: (N, 3) origins in m, (N, 3) directions, (N,) flux in W or lm, the .nfl "
            "file `out`, settings (RayProjectionSettings; None: its defaults) and keyword "
            "arguments that set its fields by name. Returns the RayProjectionReport."));
    m.def(
        "import_tm25",
        [](const std::string& path, const std::string& out,
           std::optional<RayProjectionSettings> settings, const py::kwargs& fields) {
            RayProjectionSettings st = settings.value_or(RayProjectionSettings{});
            set_fields(st, fields);
            return interruptible([&] { return import_tm25(path, out, st); });
        },
        py::arg("path"), py::arg("out"), py::arg("settings") = py::none(),
        doc(DOC(import_tm25), "Python: settings and keyword arguments as project_rays."));
    m.def(
        "disk_irradiance",
        [](double radius, double radiance, double distance, const py::object& rho) {
            const auto r = values(rho, "rho");
            py::array_t<double> out = new_array({py::ssize_t(r.size())});
            for (std::size_t i = 0; i < r.size(); ++i)
                out.mutable_data()[i] =
                    disk_irradiance_closed_form(radius, radiance, distance, r[i]);
            return out;
        },
        py::arg("radius"), py::arg("radiance"), py::arg("distance"), py::arg("rho"),
        doc(DOC(disk_irradiance_closed_form), "Python: radial offsets rho (N,) give (N,)."));
}

}  // namespace nearfield::python

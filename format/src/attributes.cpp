#include "attributes.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatVectorAttribute.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "nearfield/format/format_error.h"

namespace nearfield::detail {

namespace {

const char* const kPrefix = "nearfield.";

std::set<std::string> known_names(const std::vector<std::string>& channels) {
    std::set<std::string> s = {"nearfield.version",
                               "nearfield.configuration",
                               "nearfield.frame.luminaire_to_world",
                               "nearfield.planar.s_z_m",
                               "nearfield.planar.m_z_m",
                               "nearfield.cylinder.axis_origin_m",
                               "nearfield.cylinder.axis_direction",
                               "nearfield.cylinder.angular_origin",
                               "nearfield.cylinder.radius_s_m",
                               "nearfield.cylinder.radius_m_m",
                               "nearfield.channels",
                               "nearfield.channels.wavelengths_nm",
                               "nearfield.units",
                               "nearfield.scale",
                               "nearfield.provenance.software",
                               "nearfield.provenance.manifest_hash",
                               "nearfield.provenance.dual_method",
                               "nearfield.provenance.dual_taps",
                               "nearfield.provenance.created_utc",
                               "nearfield.checksum",
                               "nearfield.provenance.nonnegative",
                               "nearfield.provenance.nonnegative_method",
                               "nearfield.provenance.nonnegative_iterations",
                               "nearfield.provenance.nonnegative_residual",
                               "nearfield.provenance.nonnegative_converged",
                               "nearfield.provenance.nonnegative_measurement_residual",
                               "nearfield.min_coefficient",
                               "nearfield.abs_flux_ratio"};
    for (const char* b : {"basis_s", "basis_m"})
        for (const char* f : {"degree", "spacing_m", "origin_m", "count"})
            s.insert(std::string(kPrefix) + b + "." + f);
    for (const auto& c : channels) s.insert("nearfield.flux." + c);
    return s;
}

template <typename A>
const A* find(const Imf::Header& in, const std::string& name, const std::string& file,
              bool required = true) {
    const Imf::Attribute* a = nullptr;
    for (auto it = in.begin(); it != in.end(); ++it)
        if (name == it.name()) a = &it.attribute();
    if (!a) {
        if (!required) return nullptr;
        throw FormatError(FormatErrorCode::MissingAttribute, "required attribute is absent", file,
                          name);
    }
    const A* typed = dynamic_cast<const A*>(a);
    if (!typed)
        throw FormatError(FormatErrorCode::WrongType, "attribute has the wrong type", file, name,
                          A::staticTypeName(), a->typeName());
    return typed;
}

std::array<double, 2> v2(const Imath::V2d& v) { return {{v.x, v.y}}; }
std::array<double, 3> v3(const Imath::V3d& v) { return {{v.x, v.y, v.z}}; }

}  // namespace

void to_imf(const NflHeader& h, Imf::Header& out) {
    out.insert("nearfield.version", Imf::IntAttribute(h.version));
    out.insert("nearfield.configuration", Imf::StringAttribute(to_string(h.configuration)));
    Imath::M44d m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[r][c] = h.luminaire_to_world[std::size_t(r * 4 + c)];
    out.insert("nearfield.frame.luminaire_to_world", Imf::M44dAttribute(m));
    if (h.configuration == Configuration::Planar) {
        out.insert("nearfield.planar.s_z_m", Imf::DoubleAttribute(h.planar.s_z_m));
        out.insert("nearfield.planar.m_z_m", Imf::DoubleAttribute(h.planar.m_z_m));
    } else {
        const auto& c = h.cylindrical;
        auto V = [](const std::array<double, 3>& a) { return Imath::V3d(a[0], a[1], a[2]); };
        out.insert("nearfield.cylinder.axis_origin_m", Imf::V3dAttribute(V(c.axis_origin_m)));
        out.insert("nearfield.cylinder.axis_direction", Imf::V3dAttribute(V(c.axis_direction)));
        out.insert("nearfield.cylinder.angular_origin", Imf::V3dAttribute(V(c.angular_origin)));
        out.insert("nearfield.cylinder.radius_s_m", Imf::DoubleAttribute(c.radius_s_m));
        out.insert("nearfield.cylinder.radius_m_m", Imf::DoubleAttribute(c.radius_m_m));
    }
    for (const auto& [name, b] :
         {std::pair{"basis_s", &h.basis_s}, std::pair{"basis_m", &h.basis_m}}) {
        const std::string p = std::string(kPrefix) + name + ".";
        out.insert(p + "degree", Imf::IntAttribute(b->degree));
        out.insert(p + "spacing_m",
                   Imf::V2dAttribute(Imath::V2d(b->spacing_m[0], b->spacing_m[1])));
        out.insert(p + "origin_m", Imf::V2dAttribute(Imath::V2d(b->origin_m[0], b->origin_m[1])));
        out.insert(p + "count", Imf::V2iAttribute(Imath::V2i(int(b->count[0]), int(b->count[1]))));
    }
    out.insert("nearfield.channels", Imf::StringAttribute(channel_set_name(h.channels)));
    if (!h.wavelengths_nm.empty()) {
        std::vector<float> w(h.wavelengths_nm.begin(), h.wavelengths_nm.end());
        out.insert("nearfield.channels.wavelengths_nm", Imf::FloatVectorAttribute(w));
    }
    out.insert("nearfield.units", Imf::StringAttribute(to_string(h.units)));
    for (std::size_t c = 0; c < h.channels.size() && c < h.flux.size(); ++c)
        out.insert("nearfield.flux." + h.channels[c], Imf::DoubleAttribute(h.flux[c]));
    out.insert("nearfield.scale", Imf::DoubleAttribute(h.scale));
    const auto& pv = h.provenance;
    out.insert("nearfield.provenance.software", Imf::StringAttribute(pv.software));
    out.insert("nearfield.provenance.manifest_hash", Imf::StringAttribute(pv.manifest_hash));
    out.insert("nearfield.provenance.dual_method", Imf::StringAttribute(pv.dual_method));
    out.insert("nearfield.provenance.dual_taps", Imf::IntAttribute(pv.dual_taps));
    out.insert("nearfield.provenance.created_utc", Imf::StringAttribute(pv.created_utc));
    out.insert("nearfield.provenance.nonnegative", Imf::IntAttribute(pv.nonnegative ? 1 : 0));
    if (!pv.nonnegative_method.empty()) {
        out.insert("nearfield.provenance.nonnegative_method",
                   Imf::StringAttribute(pv.nonnegative_method));
        out.insert("nearfield.provenance.nonnegative_iterations",
                   Imf::IntAttribute(pv.nonnegative_iterations));
        out.insert("nearfield.provenance.nonnegative_residual",
                   Imf::DoubleAttribute(pv.nonnegative_residual));
        out.insert("nearfield.provenance.nonnegative_converged",
                   Imf::IntAttribute(pv.nonnegative_converged ? 1 : 0));
        out.insert("nearfield.provenance.nonnegative_measurement_residual",
                   Imf::DoubleAttribute(pv.nonnegative_measurement_residual));
    }
    if (!std::isnan(h.min_coefficient))
        out.insert("nearfield.min_coefficient", Imf::DoubleAttribute(h.min_coefficient));
    if (!std::isnan(h.abs_flux_ratio))
        out.insert("nearfield.abs_flux_ratio", Imf::DoubleAttribute(h.abs_flux_ratio));
    out.insert("nearfield.checksum", Imf::StringAttribute(h.checksum));

    const Imf::PixelType type = h.sample_type == SampleType::Half ? Imf::HALF : Imf::FLOAT;
    for (const auto& c : h.channels) out.channels().insert(c, Imf::Channel(type));
    out.compression() =
        h.compression == Compression::Zip ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
}

NflHeader from_imf(const Imf::Header& in, const std::string& file) {
    NflHeader h;
    // Phase: version first, so a future file is reported as such, not as a list of
    // unknown attributes.
    h.version = find<Imf::IntAttribute>(in, "nearfield.version", file)->value();
    if (h.version != kNflVersion)
        throw FormatError(FormatErrorCode::UnsupportedVersion, "unsupported format version", file,
                          "nearfield.version", std::to_string(kNflVersion),
                          std::to_string(h.version));

    const std::string channels =
        find<Imf::StringAttribute>(in, "nearfield.channels", file)->value();
    if (channels == "Y") {
        h.channels = {"Y"};
    } else if (channels == "R,G,B") {
        h.channels = {"R", "G", "B"};
    } else if (channels == "spectral") {
        const auto* w =
            find<Imf::FloatVectorAttribute>(in, "nearfield.channels.wavelengths_nm", file);
        h.wavelengths_nm.assign(w->value().begin(), w->value().end());
        h.channels.clear();
        for (std::size_t i = 0; i < h.wavelengths_nm.size() && i < 1000; ++i) {
            char name[24];
            std::snprintf(name, sizeof name, "S%03zu", i);
            h.channels.push_back(name);
        }
    } else {
        throw FormatError(FormatErrorCode::BadValue, "unknown channel set", file,
                          "nearfield.channels", "'Y', 'R,G,B' or 'spectral'", "'" + channels + "'");
    }

    // Phase: no attribute under nearfield. that version 1 does not define.
    const std::set<std::string> known = known_names(h.channels);
    for (auto it = in.begin(); it != in.end(); ++it) {
        const std::string name = it.name();
        if (name.compare(0, std::strlen(kPrefix), kPrefix) == 0 && !known.count(name))
            throw FormatError(FormatErrorCode::UnknownAttribute,
                              "attribute not defined by format version 1", file, name);
    }

    const std::string conf =
        find<Imf::StringAttribute>(in, "nearfield.configuration", file)->value();
    if (conf == "planar") {
        h.configuration = Configuration::Planar;
        h.planar.s_z_m = find<Imf::DoubleAttribute>(in, "nearfield.planar.s_z_m", file)->value();
        h.planar.m_z_m = find<Imf::DoubleAttribute>(in, "nearfield.planar.m_z_m", file)->value();
    } else if (conf == "cylindrical") {
        h.configuration = Configuration::Cylindrical;
        auto& c = h.cylindrical;
        c.axis_origin_m =
            v3(find<Imf::V3dAttribute>(in, "nearfield.cylinder.axis_origin_m", file)->value());
        c.axis_direction =
            v3(find<Imf::V3dAttribute>(in, "nearfield.cylinder.axis_direction", file)->value());
        c.angular_origin =
            v3(find<Imf::V3dAttribute>(in, "nearfield.cylinder.angular_origin", file)->value());
        c.radius_s_m =
            find<Imf::DoubleAttribute>(in, "nearfield.cylinder.radius_s_m", file)->value();
        c.radius_m_m =
            find<Imf::DoubleAttribute>(in, "nearfield.cylinder.radius_m_m", file)->value();
    } else {
        throw FormatError(FormatErrorCode::BadValue, "unknown configuration", file,
                          "nearfield.configuration", "'planar' or 'cylindrical'", "'" + conf + "'");
    }
    const Imath::M44d m =
        find<Imf::M44dAttribute>(in, "nearfield.frame.luminaire_to_world", file)->value();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) h.luminaire_to_world[std::size_t(r * 4 + c)] = m[r][c];

    for (const auto& [name, b] :
         {std::pair{"basis_s", &h.basis_s}, std::pair{"basis_m", &h.basis_m}}) {
        const std::string p = std::string(kPrefix) + name + ".";
        b->degree = find<Imf::IntAttribute>(in, p + "degree", file)->value();
        b->spacing_m = v2(find<Imf::V2dAttribute>(in, p + "spacing_m", file)->value());
        b->origin_m = v2(find<Imf::V2dAttribute>(in, p + "origin_m", file)->value());
        const Imath::V2i n = find<Imf::V2iAttribute>(in, p + "count", file)->value();
        b->count = {{n.x, n.y}};
    }

    const std::string units = find<Imf::StringAttribute>(in, "nearfield.units", file)->value();
    if (units == "radiometric")
        h.units = Units::Radiometric;
    else if (units == "photometric")
        h.units = Units::Photometric;
    else
        throw FormatError(FormatErrorCode::BadValue, "unknown units", file, "nearfield.units",
                          "'radiometric' or 'photometric'", "'" + units + "'");

    h.flux.clear();
    for (const auto& c : h.channels)
        h.flux.push_back(find<Imf::DoubleAttribute>(in, "nearfield.flux." + c, file)->value());
    h.scale = find<Imf::DoubleAttribute>(in, "nearfield.scale", file)->value();
    auto& pv = h.provenance;
    pv.software = find<Imf::StringAttribute>(in, "nearfield.provenance.software", file)->value();
    pv.manifest_hash =
        find<Imf::StringAttribute>(in, "nearfield.provenance.manifest_hash", file)->value();
    pv.dual_method =
        find<Imf::StringAttribute>(in, "nearfield.provenance.dual_method", file)->value();
    pv.dual_taps = find<Imf::IntAttribute>(in, "nearfield.provenance.dual_taps", file)->value();
    pv.created_utc =
        find<Imf::StringAttribute>(in, "nearfield.provenance.created_utc", file)->value();
    // Optional (added after the first files of version 1 were written).
    if (const auto* a =
            find<Imf::IntAttribute>(in, "nearfield.provenance.nonnegative", file, false)) {
        if (a->value() != 0 && a->value() != 1)
            throw FormatError(FormatErrorCode::BadValue, "must be 0 or 1", file,
                              "nearfield.provenance.nonnegative", "0 or 1",
                              std::to_string(a->value()));
        pv.nonnegative = a->value() == 1;
    }
    // Optional: the solver's report (added with the projected gradient, issue 30).
    if (const auto* a =
            find<Imf::StringAttribute>(in, "nearfield.provenance.nonnegative_method", file, false))
        pv.nonnegative_method = a->value();
    if (const auto* a =
            find<Imf::IntAttribute>(in, "nearfield.provenance.nonnegative_iterations", file, false))
        pv.nonnegative_iterations = a->value();
    if (const auto* a = find<Imf::DoubleAttribute>(in, "nearfield.provenance.nonnegative_residual",
                                                   file, false))
        pv.nonnegative_residual = a->value();
    if (const auto* a =
            find<Imf::IntAttribute>(in, "nearfield.provenance.nonnegative_converged", file, false))
        pv.nonnegative_converged = a->value() != 0;
    if (const auto* a = find<Imf::DoubleAttribute>(
            in, "nearfield.provenance.nonnegative_measurement_residual", file, false))
        pv.nonnegative_measurement_residual = a->value();
    if (const auto* a = find<Imf::DoubleAttribute>(in, "nearfield.min_coefficient", file, false))
        h.min_coefficient = a->value();
    if (const auto* a = find<Imf::DoubleAttribute>(in, "nearfield.abs_flux_ratio", file, false))
        h.abs_flux_ratio = a->value();
    h.checksum = find<Imf::StringAttribute>(in, "nearfield.checksum", file)->value();

    h.compression = in.compression() == Imf::NO_COMPRESSION ? Compression::None : Compression::Zip;
    return h;
}

}  // namespace nearfield::detail

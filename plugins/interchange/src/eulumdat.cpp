#include "nearfield/interchange/eulumdat.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/text_file.h"
#include "nearfield/utc_time.h"

namespace nearfield {

EulumdatFile export_eulumdat(const LightField& lf, const std::string& path, const EulumdatExportOptions& opt) {
    const double mc = 360.0 / opt.c_step_deg, ng = 180.0 / opt.gamma_step_deg;
    if (!(opt.c_step_deg > 0) || std::fabs(mc - std::round(mc)) > 1e-9 || !(opt.gamma_step_deg > 0) ||
        std::fabs(ng - std::round(ng)) > 1e-9)
        throw InvalidArgument("EULUMDAT grid", "steps dividing 360° (C) and 180° (γ)",
                              std::to_string(opt.c_step_deg) + ", " + std::to_string(opt.gamma_step_deg));
    const bool photometric = lf.header().units == Units::Photometric;
    if (!photometric && !(opt.efficacy_lm_per_w > 0))
        throw InvalidArgument("efficacy", "lm/W > 0 for a radiometric light field (EULUMDAT holds cd/klm)", "none given");
    const double to_lm = photometric ? 1.0 : opt.efficacy_lm_per_w;
    EulumdatFile f;
    for (long i = 0; i < std::lround(mc); ++i) f.c_deg.push_back(double(i) * opt.c_step_deg);
    for (long i = 0; i <= std::lround(ng); ++i) f.gamma_deg.push_back(double(i) * opt.gamma_step_deg);
    f.lamp_flux_lm = lf.flux() * to_lm;
    if (!(f.lamp_flux_lm > 0)) throw InvalidArgument("light field", "a positive flux", std::to_string(f.lamp_flux_lm));
    // The same frame as the IES export: EULUMDAT (C, γ) is (sin γ cos C, −sin γ sin C, cos γ).
    std::vector<double> c_ours(f.c_deg.size());
    for (std::size_t i = 0; i < c_ours.size(); ++i) c_ours[i] = -f.c_deg[i];
    const IntensityTable t = intensity_table(lf, c_ours, f.gamma_deg);
    f.cd_per_klm.resize(t.values.size());
    for (std::size_t i = 0; i < t.values.size(); ++i) f.cd_per_klm[i] = std::max(0.0, t.values[i] * to_lm) * 1000.0 / f.lamp_flux_lm;
    const auto e = lf.extent_on_s();
    f.length_mm = f.lum_length_mm = 1000 * (e[2] - e[0]);
    f.width_mm = f.lum_width_mm = 1000 * (e[3] - e[1]);
    f.company = "nearfield (computed from a measured light field)";
    f.report = "far-field intensity of " + lf.header().checksum;
    f.luminaire = opt.luminaire;
    f.luminaire_number = "-";
    const auto slash = path.find_last_of('/');
    f.file_name = path.substr(slash == std::string::npos ? 0 : slash + 1);
    f.date = utc_now("%Y-%m-%d");
    write_text_file(path, [&](std::ostream& o) {
        auto line = [&](const std::string& s) { o << s.substr(0, 78) << "\r\n"; };
        auto num = [&](double v) {
            char b[32];
            std::snprintf(b, sizeof b, "%.6g", v);
            o << b << "\r\n";
        };
        line(f.company);
        num(f.type);
        num(f.symmetry);
        num(double(f.c_deg.size()));
        num(opt.c_step_deg);
        num(double(f.gamma_deg.size()));
        num(opt.gamma_step_deg);
        line(f.report);
        line(f.luminaire);
        line(f.luminaire_number);
        line(f.file_name);
        line(f.date);
        num(f.length_mm), num(f.width_mm), num(f.height_mm);
        num(f.lum_length_mm), num(f.lum_width_mm);
        for (int i = 0; i < 4; ++i) num(0);  // heights of the luminous area at C0, C90, C180, C270
        num(f.downward_flux_percent), num(f.lor_percent), num(f.conversion_factor), num(f.tilt_deg);
        num(1);           // one set of lamps
        num(1);           // number of lamps
        line("near-field light field (absolute photometry)");
        num(f.lamp_flux_lm);
        line("-");        // colour temperature
        line("-");        // colour rendering
        num(0);           // wattage
        for (int i = 0; i < 10; ++i) num(0);  // direct ratios (not modelled)
        for (double c : f.c_deg) num(c);
        for (double g : f.gamma_deg) num(g);
        for (double v : f.cd_per_klm) num(v);
    });
    return f;
}

EulumdatFile read_eulumdat(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open EULUMDAT file", path);
    std::vector<std::string> lines;
    for (std::string s; std::getline(in, s);) {
        while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
        lines.push_back(s);
    }
    std::size_t at = 0;
    auto text = [&](const char* field) {
        if (at >= lines.size()) throw Error("file ends early", path, "line " + std::to_string(at + 1) + ": " + field, "a line", "end of file");
        return lines[at++];
    };
    auto number = [&](const char* field) {
        const std::string s = text(field);
        // EULUMDAT files from some tools use a decimal comma.
        std::string t = s;
        for (char& c : t)
            if (c == ',') c = '.';
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        while (end && *end == ' ') ++end;
        if (t.empty() || !end || *end != '\0' || !std::isfinite(v))
            throw Error("not a number", path, "line " + std::to_string(at) + ": " + field, "a number", "'" + s + "'");
        return v;
    };
    auto count = [&](const char* field, double lo, double hi) {
        const double v = number(field);
        if (v != std::floor(v) || v < lo || v > hi)
            throw Error("bad value", path, "line " + std::to_string(at) + ": " + field,
                        "an integer " + std::to_string(int(lo)) + "…" + std::to_string(int(hi)), std::to_string(v));
        return int(v);
    };
    EulumdatFile f;
    f.company = text("company");
    f.type = count("Ityp", 0, 3);
    f.symmetry = count("Isym", 0, 4);
    if (f.symmetry > 1)
        throw Error("symmetry indicators 2-4 are not read yet", path, "line 3: Isym", "0 (none) or 1 (about the vertical axis)",
                    std::to_string(f.symmetry));
    const int mc = count("Mc", 1, 3600);
    number("Dc");
    const int ng = count("Ng", 1, 1801);
    number("Dg");
    f.report = text("measurement report");
    f.luminaire = text("luminaire name");
    f.luminaire_number = text("luminaire number");
    f.file_name = text("file name");
    f.date = text("date/user");
    f.length_mm = number("length"), f.width_mm = number("width"), f.height_mm = number("height");
    f.lum_length_mm = number("luminous length"), f.lum_width_mm = number("luminous width");
    for (int i = 0; i < 4; ++i) number("luminous area height");
    f.downward_flux_percent = number("DFF"), f.lor_percent = number("LORL"), f.conversion_factor = number("conversion factor");
    f.tilt_deg = number("tilt");
    const int sets = count("number of lamp sets", 1, 20);
    for (int s = 0; s < sets; ++s) {
        count("number of lamps", -1000, 1000);  // negative: absolute photometry in some files
        text("type of lamps");
        const double flux = number("total luminous flux of lamps");
        if (s == 0) f.lamp_flux_lm = flux;
        text("colour temperature");
        text("colour rendering");
        number("wattage");
    }
    for (int i = 0; i < 10; ++i) number("direct ratio");
    for (int i = 0; i < mc; ++i) f.c_deg.push_back(number("C angle"));
    for (int i = 0; i < ng; ++i) f.gamma_deg.push_back(number("gamma angle"));
    const int stored = f.symmetry == 1 ? 1 : mc;
    if (f.symmetry == 1) f.c_deg.resize(1);
    for (int i = 0; i < stored * ng; ++i) {
        const double v = number("luminous intensity");
        if (v < 0) throw Error("negative intensity", path, "line " + std::to_string(at) + ": luminous intensity", ">= 0", std::to_string(v));
        f.cd_per_klm.push_back(v * f.conversion_factor);
    }
    return f;
}

}  // namespace nearfield

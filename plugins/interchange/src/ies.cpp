#include "nearfield/interchange/ies.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/input_file.h"
#include "nearfield/output_file.h"
#include "nearfield/text_file.h"
#include "nearfield/utc_time.h"

namespace nearfield {

IesFile export_ies(const LightField& lf, const std::string& path, const IesExportOptions& opt) {
    OutputPlan().output(path, "the IES file").check();  // before any work
    check_header_text("luminaire", opt.luminaire);
    check_header_text("test", opt.test);
    const bool photometric = lf.header().units == Units::Photometric;
    const double to_cd = lumens_per_unit(lf, opt.efficacy_lm_per_w, "IES files hold candela");
    FarFieldGridRequest q;
    q.c_step_deg = opt.c_step_deg, q.gamma_step_deg = opt.gamma_step_deg,
    q.gamma_max_deg = opt.gamma_max_deg;
    q.close_circle = true;
    q.flux_tolerance = opt.flux_tolerance;
    q.format = "IES";
    const FarFieldGrid grid = far_field_grid(lf, q);
    const IntensityTable& t = grid.table;
    IesFile f;
    f.vertical_deg = t.gamma_deg;
    f.horizontal_deg = t.c_deg;
    f.flux_ratio = grid.flux_ratio;
    f.flux_ratios = grid.flux_ratios;
    f.uncovered_values = grid.uncovered;
    f.covered_gamma_max_deg = grid.covered_gamma_max_deg;
    f.candela.resize(t.values.size());
    // Candela cannot be negative; a signed light field rings below 0 outside its beam.
    const ClampCost clamp = negative_intensity(t);
    f.clamped_values = clamp.values;
    f.clamped_flux_fraction = clamp.flux_fraction;
    for (std::size_t i = 0; i < t.values.size(); ++i)
        f.candela[i] = std::max(0.0, t.values[i] * to_cd);
    const auto e = lf.support_on_s();  // the luminous area, not the rig's basis extent
    f.length = e[2] - e[0];            // X = +x
    f.width = e[3] - e[1];             // Y = −y
    if (!(opt.height_m >= 0) || !(opt.height_m <= 1e3))
        throw InvalidArgument("height_m", "a height of 0 to 1000 m", message_number(opt.height_m));
    f.height = opt.height_m;
    f.keywords = {
        {"TEST", opt.test},
        {"TESTLAB", "nearfield (computed from a measured light field)"},
        {"ISSUEDATE", utc_now("%d-%b-%Y")},
        {"MANUFAC", "nearfield"},
        {"LUMINAIRE", opt.luminaire.empty() ? "near-field light source" : opt.luminaire},
        {"_NEARFIELD",
         std::string("far-field intensity of the light field (") +
             (lf.planar() ? "exact quadrature over S" : "Gauss-Legendre quadrature over S") +
             "); optical axis +z = nadir, +x = C 0, IES Y = -y"},
        {"_NEARFIELD_FILE_CHECKSUM", lf.header().checksum},
        {"_NEARFIELD_CLAMPED",
         std::to_string(clamp.values) + " negative values (basis ringing) written as 0, holding " +
             std::to_string(100 * clamp.flux_fraction) + "% of the table's flux"}};
    if (!photometric)
        f.keywords.push_back(
            {"_NEARFIELD_EFFICACY", std::to_string(to_cd) + " lm/W applied to W/sr"});

    write_text_file(path, [&](std::ostream& o) {
        o << "IESNA:LM-63-2002\r\n";
        for (const auto& [k, v] : f.keywords) o << '[' << k << "] " << v << "\r\n";
        o << "TILT=NONE\r\n";
        char line[256];
        std::snprintf(line, sizeof line, "%d %g %g %zu %zu %d %d %.6g %.6g %.6g\r\n", f.lamps,
                      f.lumens_per_lamp, f.multiplier, f.vertical_deg.size(),
                      f.horizontal_deg.size(), f.photometric_type, f.units_type, f.width, f.length,
                      f.height);
        o << line;
        std::snprintf(line, sizeof line, "%g 1 %g\r\n", f.ballast_factor, f.input_watts);
        o << line;
        // Lines of at most 10 values (LM-63-2002 limits lines to 256 characters).
        auto write_list = [&](const double* v, std::size_t n, const char* fmt) {
            for (std::size_t i = 0; i < n; ++i) {
                std::snprintf(line, sizeof line, fmt, v[i]);
                o << line << ((i + 1) % 10 == 0 || i + 1 == n ? "\r\n" : " ");
            }
        };
        write_list(f.vertical_deg.data(), f.vertical_deg.size(), "%.6g");
        write_list(f.horizontal_deg.data(), f.horizontal_deg.size(), "%.6g");
        for (std::size_t h = 0; h < f.horizontal_deg.size(); ++h)
            write_list(f.candela.data() + h * f.vertical_deg.size(), f.vertical_deg.size(), "%.7g");
    });
    return f;
}

namespace {

// The numbers after an IES file's TILT line, read in place from the file's text: separated
// by blanks, commas or line breaks, each a finite number, with its line for messages.
class IesNumbers {
  public:
    IesNumbers(const std::string& text, std::size_t pos, int line, const std::string& path)
        : m_text(text), m_pos(pos), m_line(line), m_path(path) {}

    // The next number; "file ends early" naming `field` when there is none.
    std::pair<double, int> next(const char* field) {
        if (!skip()) throw Error("file ends early", m_path, field, "more numbers", "end of file");
        const std::size_t a = m_pos;
        while (m_pos < m_text.size() && !separator(m_text[m_pos])) ++m_pos;
        const std::string tok = m_text.substr(a, std::min<std::size_t>(m_pos - a, 64));
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (m_pos - a > 64 || end == tok.c_str() || *end != '\0' || !std::isfinite(v))
            throw Error("not a number", m_path, "line " + std::to_string(m_line), "a finite number",
                        "'" + tok + "'");
        return {v, m_line};
    }

    // Whether anything but separators is left (and where it starts, for the message).
    bool more() { return skip(); }
    int line() const { return m_line; }

    struct Mark {
        std::size_t pos;
        int line;
    };
    Mark mark() const { return {m_pos, m_line}; }
    void rewind(Mark m) { m_pos = m.pos, m_line = m.line; }

  private:
    static bool separator(char c) {
        return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\n';
    }
    bool skip() {
        while (m_pos < m_text.size() && separator(m_text[m_pos])) {
            if (m_text[m_pos] == '\n') ++m_line;
            ++m_pos;
        }
        return m_pos < m_text.size();
    }

    const std::string& m_text;
    std::size_t m_pos;
    int m_line;
    const std::string& m_path;
};

// LM-63 sets no limit on either; real tables are at most 181 x 361 angles, and these bound
// what a hostile file can make the reader hold before it is rejected.
constexpr std::uint64_t kMaxIesBytes = 64u << 20;
constexpr std::size_t kMaxIesKeywords = 1000;

}  // namespace

IesFile read_ies(const std::string& path) {
    // The file's text is the only thing held until the whole table has been checked; the
    // arrays are allocated once, at their size, for a file that is known to be valid.
    const std::string text = read_input_file(path, "IES file", kMaxIesBytes);
    IesFile f;
    int lineno = 0;
    std::size_t pos = 0;
    bool tilt = false;
    auto trim = [](std::string s) {
        while (!s.empty() &&
               (s.back() == '\r' || s.back() == '\n' || s.back() == ' ' || s.back() == '\t'))
            s.pop_back();
        std::size_t a = 0;
        while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
        return s.substr(a);
    };
    while (pos < text.size()) {
        const std::size_t eol = std::min(text.find('\n', pos), text.size());
        const std::string line = trim(text.substr(pos, eol - pos));
        pos = std::min(eol + 1, text.size());
        ++lineno;
        if (lineno == 1 && line.rfind("IESNA", 0) == 0)
            continue;  // format line (LM-63-1986 files have none)
        if (line.rfind("TILT=", 0) == 0) {
            if (line != "TILT=NONE")
                throw Error("unsupported tilt data", path,
                            "line " + std::to_string(lineno) + ": TILT", "TILT=NONE",
                            line.substr(0, 80));
            tilt = true;
            break;
        }
        if (!line.empty() && line[0] == '[') {
            const auto close = line.find(']');
            if (close == std::string::npos)
                throw Error("keyword without closing bracket", path,
                            "line " + std::to_string(lineno), "[KEYWORD] text", line.substr(0, 80));
            if (f.keywords.size() == kMaxIesKeywords)
                throw Error("too many keyword lines", path, "line " + std::to_string(lineno),
                            "at most " + std::to_string(kMaxIesKeywords), "more");
            f.keywords.push_back({line.substr(1, close - 1), trim(line.substr(close + 1))});
        }
    }
    if (!tilt)
        throw Error("no TILT= line: not an IES LM-63 file", path, "TILT", "a line TILT=NONE",
                    "end of file");
    IesNumbers in(text, pos, lineno + 1, path);
    auto count = [&](const char* field) {
        const auto [v, ln] = in.next(field);
        if (!(v >= 1) || v != std::floor(v) || v > 1e6)
            throw Error("bad count", path, "line " + std::to_string(ln) + ": " + field,
                        "an integer >= 1", message_number(v));
        return std::size_t(v);
    };
    f.lamps = int(count("number of lamps"));
    f.lumens_per_lamp = in.next("lumens per lamp").first;
    {
        const auto [m, ml] = in.next("candela multiplier");
        // A multiplier makes candela of the values; 0, negative or overflowing ones do not.
        if (!(m > 0) || !(m <= 1e12))
            throw Error("bad candela multiplier", path,
                        "line " + std::to_string(ml) + ": candela multiplier",
                        "a value in (0, 1e12]", message_number(m));
        f.multiplier = m;
    }
    const std::size_t nv = count("number of vertical angles"),
                      nh = count("number of horizontal angles");
    // Each number takes at least two bytes (a digit and a separator): a table larger than
    // the file's text can hold is refused before anything is read for it (a 412 KB file
    // declaring 10^6 x 10^6 angles once asked for 3.25 GB). nv, nh ≤ 10^6: no overflow.
    const std::size_t needed = nv * nh + nv + nh;
    if (needed > text.size() / 2)
        throw Error("file ends early", path, "candela values",
                    std::to_string(nv) + " x " + std::to_string(nh) + " values and their angles (" +
                        std::to_string(needed) + " numbers, at least " +
                        std::to_string(2 * needed) + " bytes)",
                    std::to_string(text.size()) + " bytes in the file");
    const auto [pt, ptl] = in.next("photometric type");
    if (pt != 1 && pt != 2 && pt != 3)
        throw Error("bad photometric type", path,
                    "line " + std::to_string(ptl) + ": photometric type", "1 (C), 2 (B) or 3 (A)",
                    message_number(pt));
    f.photometric_type = int(pt);
    const auto [ut, utl] = in.next("units type");
    if (ut != 1 && ut != 2)
        throw Error("bad units type", path, "line " + std::to_string(utl) + ": units type",
                    "1 (feet) or 2 (metres)", message_number(ut));
    f.units_type = int(ut);
    f.width = in.next("width").first;
    f.length = in.next("length").first;
    f.height = in.next("height").first;
    f.ballast_factor = in.next("ballast factor").first;
    in.next("future use");
    f.input_watts = in.next("input watts").first;
    // Two passes over the table: the first checks every number without storing any, the
    // second (only for a valid table) stores them.
    const IesNumbers::Mark table = in.mark();
    for (int store = 0; store < 2; ++store) {
        in.rewind(table);
        if (store) {
            f.vertical_deg.reserve(nv);
            f.horizontal_deg.reserve(nh);
            f.candela.reserve(nv * nh);
        }
        auto angles = [&](std::size_t n, const char* field, std::vector<double>& out) {
            double last = 0;
            for (std::size_t i = 0; i < n; ++i) {
                const auto [v, ln] = in.next(field);
                if (i > 0 && !(v > last))
                    throw Error("angles not ascending", path,
                                "line " + std::to_string(ln) + ": " + field,
                                "> " + message_number(last), message_number(v));
                last = v;
                if (store) out.push_back(v);
            }
        };
        angles(nv, "vertical angles", f.vertical_deg);
        angles(nh, "horizontal angles", f.horizontal_deg);
        for (std::size_t i = 0; i < nv * nh; ++i) {
            const auto [v, ln] = in.next("candela values");
            if (v < 0)
                throw Error("negative candela", path,
                            "line " + std::to_string(ln) + ": candela values", ">= 0",
                            message_number(v));
            const double cd = v * f.multiplier;
            if (!std::isfinite(cd))
                throw Error("candela value overflows with the multiplier", path,
                            "line " + std::to_string(ln) + ": candela values", "a finite product",
                            message_number(v) + " x " + message_number(f.multiplier));
            if (store) f.candela.push_back(cd);
        }
        if (in.more()) {
            std::size_t extra = 0;
            const int ln = in.line();
            while (in.more() && extra < 1000000)
                in.next("numbers after the candela values"), ++extra;
            throw Error("numbers after the candela values", path, "line " + std::to_string(ln),
                        "end of file",
                        std::to_string(extra) + (in.more() ? " or more" : "") + " more");
        }
    }
    return f;
}

}  // namespace nearfield

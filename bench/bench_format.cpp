// .nfl read/write throughput against a plain OpenEXR read/write of the same pixels, side by
// side in one run: what validation, checksums and the atomic write cost.
// Usage: bench_format [--side N] [--repeat R] [--dir D]   (N^4 coefficients; default 100 → 10^8)
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "nearfield/format/nfl_io.h"

using namespace nearfield;
using clk = std::chrono::steady_clock;

namespace {

double seconds_since(clk::time_point t0) {
    return std::chrono::duration<double>(clk::now() - t0).count();
}

void plain_write(const std::string& path, const std::vector<float>& px, int w, int h, int threads) {
    Imf::Header hd(w, h);
    hd.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    hd.compression() = Imf::ZIP_COMPRESSION;
    Imf::OutputFile out(path.c_str(), hd, threads);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, (char*)px.data(), 4, 4 * std::size_t(w)));
    out.setFrameBuffer(fb);
    out.writePixels(h);
}

void plain_read(const std::string& path, std::vector<float>& px, int threads) {
    Imf::InputFile in(path.c_str(), threads);
    const auto dw = in.header().dataWindow();
    const int w = dw.max.x + 1, h = dw.max.y + 1;
    px.assign(std::size_t(w) * std::size_t(h), 0.0f);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, (char*)px.data(), 4, 4 * std::size_t(w)));
    in.setFrameBuffer(fb);
    in.readPixels(0, h - 1);
}

}  // namespace

int main(int argc, char** argv) {
    int side = 100, repeat = 3;
    std::string dir = "/tmp";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--side") && i + 1 < argc)
            side = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_format [--side N] [--repeat R] [--dir D]\n");
            return 2;
        }
    }
    NflHeader h;
    h.planar = {0.30, 1.05};
    h.basis_s = {2, {{0.0455, 0.0455}}, {{0, 0}}, {{side, side}}};
    h.basis_m = {2, {{0.01638, 0.01638}}, {{0, 0}}, {{side, side}}};
    h.provenance.dual_method = "exact";
    NflCoefficients c;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.resize(std::size_t(c.width * c.height));
    // A smooth light field with negative lobes and a wide range: compresses like real data.
    for (std::size_t i = 0; i < c.data.size(); ++i) {
        const double x = double(i % std::size_t(c.width)) / double(c.width),
                     y = double(i / std::size_t(c.width)) / double(c.height);
        c.data[i] = float(1e3 * std::exp(-20 * ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5))) *
                              std::cos(60 * x) +
                          0.01 * std::sin(i * 0.37));
    }
    const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    const std::string nfl = dir + "/bench_format.nfl", exr = dir + "/bench_format_plain.exr";
    double tw_plain = 1e30, tw_nfl = 1e30, tw_fast = 1e30, tr_plain = 1e30, tr_nfl = 1e30;
    std::vector<float> back;
    for (int r = 0; r < repeat; ++r) {
        auto t0 = clk::now();
        plain_write(exr, c.data, int(c.width), int(c.height), threads);
        tw_plain = std::min(tw_plain, seconds_since(t0));
        t0 = clk::now();
        write_nfl(nfl, h, c);
        tw_nfl = std::min(tw_nfl, seconds_since(t0));
        WriteOptions fast;
        fast.durable = false;
        t0 = clk::now();
        write_nfl(nfl, h, c, fast);
        tw_fast = std::min(tw_fast, seconds_since(t0));
        t0 = clk::now();
        plain_read(exr, back, threads);
        tr_plain = std::min(tr_plain, seconds_since(t0));
        back.clear();
        back.shrink_to_fit();
        t0 = clk::now();
        {
            NflFile f = read_nfl(nfl);
            tr_nfl = std::min(tr_nfl, seconds_since(t0));
        }
    }
    const double mb = double(c.data.size()) * 4 / 1e6;
    std::printf(
        "# .nfl vs plain OpenEXR (ZIP, float32, %d threads), %zu coefficients (%.0f MB), best of "
        "%d\n",
        threads, c.data.size(), mb, repeat);
    std::printf("%-8s %14s %14s %10s\n", "op", "plain EXR", ".nfl", "ratio");
    std::printf("%-8s %9.3f s %5.0f %9.3f s %5.0f %9.3f\n", "write", tw_plain, mb / tw_plain,
                tw_nfl, mb / tw_nfl, tw_nfl / tw_plain);
    std::printf("%-8s %9.3f s %5.0f %9.3f s %5.0f %9.3f   (durable = false: no fsync)\n", "write",
                tw_plain, mb / tw_plain, tw_fast, mb / tw_fast, tw_fast / tw_plain);
    std::printf("%-8s %9.3f s %5.0f %9.3f s %5.0f %9.3f\n", "read", tr_plain, mb / tr_plain, tr_nfl,
                mb / tr_nfl, tr_nfl / tr_plain);
    std::printf(
        "# (MB/s after each time; .nfl adds validation, CRC-32C, flux, fsync and rename)\n");
    std::remove(nfl.c_str());
    std::remove(exr.c_str());
    return 0;
}

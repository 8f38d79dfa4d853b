// The photon-mapped walls of the converted Lambertian disk against the closed form.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"

using namespace nearfield;

TEST_CASE("photons: disk walls at 1.2 m and 3.0 m within 1% RMS of the peak inside 14 deg", "[renderer][photons][e2e][large]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0), "photons-disk");
    for (double d : {1.2, 3.0}) {
        RenderPlan plan = analyse_scene(wall_scene(d), 100.0);
        PhotonStats st;
        // The renderer's defaults (nearfield render): 10^8 signed photons, k = 10^5.
        const auto rec = trace_photons(lf, wall_scene(d), plan, 100'000'000, 1, &st);
        WallMap w = make_wall(d);
        estimate_wall(rec, 0, 100000, w);
        const WallMap closed = disk_closed_form_wall(w, 0.05, 1.0);
        WallMap quad = w;
        quad.values = lf.wall_irradiance(d, w.xs(), w.ys());
        const WallError e = compare_walls(w, closed, 14.0), eq = compare_walls(w, quad, 14.0);
        WARN("D = " << d << " m: photon map vs closed form RMS " << 100 * e.rms_rel_peak << "%, vs quadrature " << 100 * eq.rms_rel_peak
                    << "%; sampling " << st.seconds_sampling << " s, tracing " << st.seconds_tracing << " s (thread time)");
        CHECK(e.rms_rel_peak < 0.01);
        CHECK(eq.rms_rel_peak < 0.01);  // the quadrature cross-check agrees
        CHECK(st.stored > 95'000'000u);  // a lone wall: every photon towards it lands
    }
}

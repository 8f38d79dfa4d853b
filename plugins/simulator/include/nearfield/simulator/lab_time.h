#pragma once
/// \file lab_time.h
/// What an acquisition costs a lab, by a stated model (docs/RIG.md): each filter position
/// is one image; taking it means stepping and settling the filter stage, then the camera's
/// exposure bracket. So lab time = images × (stage_s + Σ exposures). The stage's 2 s is an
/// assumption of this project (a motorised linear stage moving ~16–45 mm and settling), not
/// a measured figure; the bracket is the rig's own (PlanarRigSettings::exposures_s).

#include <array>
#include <cstdint>
#include <vector>

namespace nearfield {

/// Seconds to step the filter stage to the next position and let it settle (the model's
/// assumption).
inline constexpr double kStageSettleSeconds = 2.0;

struct AcquisitionCost {
    int images = 0;                  ///< filter positions, one HDR image each
    std::int64_t camera_pixels = 0;  ///< pixels of one image (the sensor's, as the rig uses them)
    double seconds_per_image = 0;    ///< stage + exposure bracket
    double lab_seconds = 0;          ///< images × seconds_per_image
};

/// The model for `images` positions, a camera of `pixels` and an exposure bracket (seconds
/// each); throws InvalidArgument for negative counts, non-finite or negative times.
AcquisitionCost acquisition_cost(int images, std::array<int, 2> pixels,
                                 const std::vector<double>& exposures_s,
                                 double stage_s = kStageSettleSeconds);

}  // namespace nearfield

#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "indexer/calibration/calibration_capture.h"
#include "indexer/calibration/light_calibration.h"

namespace textile::calibration {

// The report: the spheres' circles and, per light, the image, the highlight (x, y, peak,
// pixels, saturated_pixels, spread_px), direction, intensity, fit_residual (the matte fit's
// relative RMS residual), matte_pixels and, for a refused light, its cause.
nlohmann::json CalibrationJson(const Calibration& calibration);

// A picture of the detected highlights (8-bit BGR): the per-pixel maximum of the chrome images,
// gamma-encoded, cropped to the sphere and scaled to 560 px; the fitted circle in green, each
// accepted highlight a red cross, each refused one an orange one, numbered by light (1-based,
// filenames.txt's order): all of up to 32 lights, else every tenth and the refused ones.
cv::Mat DrawHighlights(const CalibrationCapture& chrome, const Calibration& calibration);

// Writes into `out` (created): calibration.json (CalibrationJson), highlights.png
// (DrawHighlights) and, only when no light was refused (a partial list would pair lights with
// the wrong images), light_directions.txt and, with a matte target, light_intensities.txt in
// DiLiGenT's format ("%.6f %.6f %.6f" per line, filenames.txt's order). Throws CalibrationError
// when a file cannot be written.
void WriteCalibration(const std::filesystem::path& out, const CalibrationCapture& chrome,
                      const Calibration& calibration);

}  // namespace textile::calibration

// textile-calibrate: a capture rig's light directions (from a mirror sphere) and relative
// intensities (from a matte white sphere or card) in DiLiGenT's format. docs/capture.md.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "indexer/calibration/calibration_capture.h"
#include "indexer/calibration/calibration_output.h"
#include "indexer/calibration/light_calibration.h"

using namespace textile::calibration;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{
      "textile-calibrate: light directions from a mirror (chrome) sphere's highlights and relative "
      "RGB intensities from a matte white sphere or card, one image per light in each directory "
      "(DiLiGenT layout: filenames.txt, the images, optional mask.png of the sphere or card).\n"
      "Writes OUT/light_directions.txt, OUT/light_intensities.txt (with --matte), "
      "OUT/calibration.json and OUT/highlights.png; a light whose images are unusable is refused "
      "with its cause, and then no light file is written."};
  std::string chrome_dir, matte_dir, out_dir;
  CalibrationOptions options;
  app.add_option("--chrome", chrome_dir, "the mirror sphere's capture")->required()->type_name("DIR");
  app.add_option("--matte", matte_dir, "the matte white sphere's (or card's) capture")
      ->type_name("DIR");
  app.add_flag("--matte-card", options.matte_card,
               "the matte target is a flat card facing the camera (its mask.png, or all pixels)");
  app.add_option("--out", out_dir, "output directory (created)")->required()->type_name("DIR");
  CLI11_PARSE(app, argc, argv);

  try {
    const CalibrationCapture chrome = ReadCalibrationCapture(chrome_dir);
    std::optional<CalibrationCapture> matte;
    if (!matte_dir.empty()) matte = ReadCalibrationCapture(matte_dir);
    const Calibration calibration =
        CalibrateLights(chrome, matte ? &*matte : nullptr, options);
    WriteCalibration(out_dir, chrome, calibration);
    const Circle& c = calibration.chrome;
    std::printf("textile-calibrate: chrome sphere at (%.2f, %.2f) radius %.2f px (%s), %zu lights, "
                "%d refused\n",
                c.cx, c.cy, c.radius, calibration.chrome_mask_given ? "mask.png" : "found",
                calibration.lights.size(), calibration.refused());
    for (const LightCalibration& light : calibration.lights)
      if (!light.accepted())
        std::fprintf(stderr, "textile-calibrate: %s: refused: %s\n",
                     (fs::path(light.refused.rfind("the matte", 0) == 0 ? matte_dir : chrome_dir) /
                      light.filename).c_str(),
                     light.refused.c_str());
    if (calibration.refused() > 0) {
      std::fprintf(stderr, "textile-calibrate: %d of %zu lights refused: no light file written; "
                   "see %s\n", calibration.refused(), calibration.lights.size(),
                   (fs::path(out_dir) / "calibration.json").c_str());
      return 1;
    }
    std::printf("textile-calibrate: wrote %s%s, calibration.json, highlights.png\n",
                (fs::path(out_dir) / "light_directions.txt").c_str(),
                calibration.has_intensities ? ", light_intensities.txt" : "");
    if (!calibration.has_intensities)
      std::printf("textile-calibrate: no --matte: intensities unknown; light_intensities.txt not "
                  "written (textile-reconstruct --estimate-intensities estimates them)\n");
  } catch (const CalibrationError& e) {
    std::fprintf(stderr, "textile-calibrate: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

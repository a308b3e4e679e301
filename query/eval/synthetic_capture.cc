#include "query/eval/synthetic_capture.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "indexer/synth/catalogue_writer.h"

namespace textile::eval {

SyntheticCapture Capture(const synth::TextileSpec& spec, double rotation_deg,
                         const CaptureConditions& c, uint64_t seed, const std::string& id) {
  synth::TextileSpec scaled = spec;
  scaled.warp_spacing *= c.scale;
  scaled.weft_spacing *= c.scale;
  scaled.thickness *= c.relief;
  SyntheticCapture out;
  out.truth = synth::GenerateSurface(scaled, c.size, c.size, rotation_deg, c.surface);
  synth::RenderOptions render = c.render;
  render.noise_seed = synth::HashCombine(seed, 0x5e75);
  std::vector<cv::Mat> images = synth::RenderCaptures(out.truth, c.lights, render, &out.stats);

  PhotometricSample& s = out.sample;
  s.id = id;
  s.mask = cv::Mat(c.size, c.size, CV_8UC1, cv::Scalar(255));
  cv::RNG rng(synth::HashCombine(seed, 0xca1b));
  for (size_t i = 0; i < images.size(); ++i) {
    if (c.blur_sigma_px > 0)
      cv::GaussianBlur(images[i], images[i], cv::Size(), c.blur_sigma_px, c.blur_sigma_px,
                       cv::BORDER_REFLECT);
    // 16-bit quantisation, as written to PNG and read back (round to nearest, clipped).
    cv::Mat q;
    images[i].convertTo(q, CV_16UC3, 65535.0);
    q.convertTo(images[i], CV_32FC3, 1.0 / 65535.0);
    s.images.push_back(images[i]);
    s.filenames.push_back(std::to_string(i + 1) + ".png");

    cv::Vec3d l = c.lights[i].direction;
    if (c.direction_error_deg > 0) {
      // A random unit axis perpendicular to l, then Rodrigues' rotation by the error angle.
      cv::Vec3d r(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
      cv::Vec3d axis = r - r.dot(l) * l;
      axis = cv::normalize(axis);
      const double a = c.direction_error_deg * M_PI / 180;
      l = l * std::cos(a) + axis.cross(l) * std::sin(a) + axis * axis.dot(l) * (1 - std::cos(a));
      if (l[2] <= 0.02) l[2] = 0.02;  // stays above the horizon, as a real light file would
      l = cv::normalize(l);
    }
    cv::Vec3d e = c.lights[i].intensity;
    for (int ch = 0; ch < 3 && c.intensity_error > 0; ++ch)
      e[ch] *= 1 + (rng.uniform(0, 2) ? 1 : -1) * c.intensity_error;
    s.light_directions.push_back(l);
    s.light_intensities.push_back(e);
  }
  return out;
}

synth::TextileSpec EvalTextile(uint64_t seed, int index, const std::vector<synth::Weave>& weaves,
                               int size, bool periodic) {
  synth::CatalogueOptions options;
  options.seed = seed;
  options.weaves = weaves;
  options.width = options.height = size;
  options.periodic = periodic;
  return synth::CatalogueClassSpec(options, index);
}

std::string EvalClassName(const std::vector<synth::Weave>& weaves, int index) {
  synth::CatalogueOptions options;
  options.weaves = weaves;
  return synth::CatalogueClassName(options, index);
}

}  // namespace textile::eval

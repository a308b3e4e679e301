#include "render/cpu_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec4.hpp>

#include "render/camera.h"
#include "render/geometry.h"

namespace textile::render {
namespace {

// Bilinear lookup with repeat wrap at texel coordinates (x right, y up from the tile's bottom),
// as GL samples texture coordinate (x / W, -y / H); channels in [0, 1].
class MapSampler {
 public:
  MapSampler(const cv::Mat& rgba, double rotation_deg) : rgba_(rgba) {
    const double a = glm::radians(rotation_deg);
    cos_ = std::cos(a);
    sin_ = std::sin(a);
  }
  glm::dvec4 operator()(glm::dvec2 p) const {
    const double w = rgba_.cols, h = rgba_.rows;
    // The sample's own frame: turned back by the rotation about the tile centre.
    const glm::dvec2 c(w / 2, h / 2), d = p - c;
    const glm::dvec2 q(cos_ * d.x + sin_ * d.y + c.x, -sin_ * d.x + cos_ * d.y + c.y);
    const double x = q.x - 0.5, y = -q.y - 0.5;  // texel centres at integer + 0.5, row down
    const double fx = std::floor(x), fy = std::floor(y);
    const double ax = x - fx, ay = y - fy;
    const int x0 = Wrap(static_cast<long>(fx), rgba_.cols), x1 = Wrap(static_cast<long>(fx) + 1, rgba_.cols);
    const int y0 = Wrap(static_cast<long>(fy), rgba_.rows), y1 = Wrap(static_cast<long>(fy) + 1, rgba_.rows);
    return ((1 - ay) * ((1 - ax) * At(y0, x0) + ax * At(y0, x1)) +
            ay * ((1 - ax) * At(y1, x0) + ax * At(y1, x1))) / 255.0;
  }
  // The normal in the surface's frame: the map's normal turned with the sample, its slope
  // scaled with the relief.
  glm::dvec3 Normal(glm::dvec2 p, double relief_scale) const {
    const glm::dvec4 v = (*this)(p);
    glm::dvec3 n(2 * v.r - 1, 2 * v.g - 1, 2 * v.b - 1);
    n = glm::dvec3(relief_scale * (cos_ * n.x - sin_ * n.y), relief_scale * (sin_ * n.x + cos_ * n.y), n.z);
    return glm::dot(n, n) < 1e-8 ? glm::dvec3(0, 0, 1) : glm::normalize(n);
  }

 private:
  static int Wrap(long i, int n) { return static_cast<int>(((i % n) + n) % n); }
  glm::dvec4 At(int y, int x) const {
    const cv::Vec4b& v = rgba_.at<cv::Vec4b>(y, x);
    return glm::dvec4(v[0], v[1], v[2], v[3]);
  }
  const cv::Mat& rgba_;
  double cos_, sin_;
};

double EncodeSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

uchar ToByte(double v) { return static_cast<uchar>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); }

}  // namespace

cv::Mat RenderReference(const Scene& scene, const SampleMaps& maps, const ReferenceOptions& options) {
  if (scene.geometry != Geometry::kPlane)
    throw std::invalid_argument("the CPU reference renders the plane only");
  const int map_w = maps.albedo.cols, map_h = maps.albedo.rows;
  const Model model = BuildModel(Geometry::kPlane, static_cast<double>(map_w) / map_h);
  const glm::dvec2 plane = model.tile_size;
  const CameraView view = MakeCameraView(scene.camera, scene.width, scene.height, plane);
  const glm::dvec2 k = scene.tiling * glm::dvec2(map_w / plane.x, map_h / plane.y);  // texels per unit
  const double world_per_texel = std::sqrt(1 / (k.x * k.y));
  const double range = maps.height_scale * scene.relief_scale;
  const MapSampler albedo_map(maps.albedo, scene.rotation_deg);
  const MapSampler normal_map(maps.normalmap, scene.rotation_deg);
  auto depth_at = [&](glm::dvec2 p) { return (1 - normal_map(p).a) * range; };
  // A world direction in texel units (the plane's frame is x, y, z).
  auto to_texel = [&](const glm::dvec3& d) {
    return glm::dvec3(d.x * k.x, d.y * k.y, d.z / world_per_texel);
  };
  const bool relief = scene.mode == ShadingMode::kRelief || scene.mode == ShadingMode::kReliefShadow;

  cv::Mat out(scene.height, scene.width, CV_8UC4);
  const cv::Vec4b background(ToByte(scene.background.r), ToByte(scene.background.g),
                             ToByte(scene.background.b), ToByte(scene.background.a));
  for (int y = 0; y < scene.height; ++y) {
    for (int x = 0; x < scene.width; ++x) {
      glm::dvec3 origin, d;
      view.PixelRay(x, y, scene.width, scene.height, &origin, &d);
      out.at<cv::Vec4b>(y, x) = background;
      if (d.z >= 0) continue;
      const double t = -origin.z / d.z;
      const glm::dvec3 hit = origin + t * d;
      if (std::abs(hit.x) > plane.x / 2 || std::abs(hit.y) > plane.y / 2) continue;
      const glm::dvec2 p0((hit.x + plane.x / 2) * k.x, (hit.y + plane.y / 2) * k.y);

      glm::dvec2 p = p0;
      double depth = 0;
      if (relief && range > 0) {
        const glm::dvec3 r = to_texel(d);
        const glm::dvec2 travel = glm::dvec2(r) / -r.z;
        const double span = glm::length(travel) * range;
        const int n = std::max(options.depth_steps,
                               static_cast<int>(std::ceil(span / options.step_texels)));
        const double dz = range / n;
        double z = 0;
        for (int i = 1; i <= n; ++i) {
          z = i * dz;
          if (z >= depth_at(p0 + travel * z)) break;
        }
        double lo = z - dz, hi = z;
        for (int i = 0; i < options.bisections; ++i) {
          const double mid = (lo + hi) / 2;
          (mid >= depth_at(p0 + travel * mid) ? hi : lo) = mid;
        }
        p = p0 + travel * hi;
        depth = depth_at(p);
      }
      const glm::dvec4 albedo = albedo_map(p);
      glm::dvec3 color(0);
      if (scene.mode == ShadingMode::kTexture) {
        color = glm::dvec3(albedo);
      } else {
        const glm::dvec3 n = scene.mode == ShadingMode::kDiffuse ? glm::dvec3(0, 0, 1) : normal_map.Normal(p, scene.relief_scale);
        color = scene.ambient * glm::dvec3(albedo);
        for (const SceneLight& light : scene.lights) {
          glm::dvec3 l;
          double attenuation = 1;
          if (light.point) {
            const glm::dvec3 to_light = light.vector - hit;
            l = glm::normalize(to_light);
            attenuation = glm::dot(light.vector, light.vector) / glm::dot(to_light, to_light);
          } else {
            l = glm::normalize(light.vector);
          }
          if (l.z <= 0) continue;
          double visibility = 1;
          if (relief && range > 0) {
            const glm::dvec3 lt = to_texel(l);
            const glm::dvec2 travel = glm::dvec2(lt) / lt.z;
            const int steps = std::max(
                options.depth_steps, static_cast<int>(std::ceil(glm::length(travel) * depth / options.step_texels)));
            for (int s = 1; s < steps && visibility > 0; ++s) {
              const double rise = depth * s / steps;
              if (depth_at(p + travel * rise) < depth - rise - 1e-9 * range) visibility = 0;
            }
          }
          glm::dvec3 shade = glm::dvec3(albedo) * std::max(glm::dot(n, l), 0.0);
          if (scene.specular) {
            const glm::dvec3 reflected = glm::reflect(-l, n);
            shade += scene.specular_strength * albedo.a *
                     std::pow(std::max(glm::dot(reflected, -d), 0.0), scene.shininess);
          }
          color += light.color * (attenuation * visibility) * shade;
        }
      }
      for (int c = 0; c < 3; ++c) {
        const double v = scene.linear ? color[c] : EncodeSrgb(color[c]);
        out.at<cv::Vec4b>(y, x)[c] = ToByte(v);
      }
      out.at<cv::Vec4b>(y, x)[3] = 255;
    }
  }
  return out;
}

double Psnr(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != CV_8UC4 || b.type() != CV_8UC4)
    throw std::invalid_argument("Psnr: two CV_8UC4 images of one size expected");
  double sum = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        const double e = static_cast<double>(a.at<cv::Vec4b>(y, x)[c]) - b.at<cv::Vec4b>(y, x)[c];
        sum += e * e;
      }
  const double mse = sum / (3.0 * a.total());
  return mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace textile::render

#include "render/request_text.h"

#include <stdexcept>
#include <vector>

#include "indexer/core/parse_number.h"

namespace textile::render {
namespace {

std::vector<double> Numbers(const std::string& list, const std::string& whole, const std::string& expected) {
  std::vector<double> values;
  size_t start = 0;
  for (;;) {
    const size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto v = ParseFiniteDouble(item);
    if (!v) throw std::invalid_argument("'" + whole + "': '" + item + "' is not a number (expected " + expected + ")");
    values.push_back(*v);
    if (comma == std::string::npos) return values;
    start = comma + 1;
  }
}

}  // namespace

void ParseCamera(const std::string& text, v1::Camera* camera) {
  const std::string expected = "orbit:AZ,EL,DIST or top";
  if (text == "top") {
    camera->Clear();
    camera->set_top(true);
    return;
  }
  if (text.rfind("orbit:", 0) != 0) throw std::invalid_argument("camera '" + text + "': expected " + expected);
  const auto v = Numbers(text.substr(6), text, expected);
  if (v.size() != 3) throw std::invalid_argument("camera '" + text + "': expected three numbers, " + expected);
  camera->set_top(false);
  camera->set_azimuth_deg(v[0]);
  camera->set_elevation_deg(v[1]);
  camera->set_distance(v[2]);
}

v1::Light ParseLight(const std::string& text) {
  const std::string expected = "dir:X,Y,Z[,R,G,B] or point:X,Y,Z[,R,G,B]";
  v1::Light light;
  std::string rest;
  if (text.rfind("dir:", 0) == 0) {
    light.set_type(v1::Light::DIRECTIONAL);
    rest = text.substr(4);
  } else if (text.rfind("point:", 0) == 0) {
    light.set_type(v1::Light::POINT);
    rest = text.substr(6);
  } else {
    throw std::invalid_argument("light '" + text + "': expected " + expected);
  }
  const auto v = Numbers(rest, text, expected);
  if (v.size() != 3 && v.size() != 6)
    throw std::invalid_argument("light '" + text + "': expected 3 or 6 numbers, " + expected);
  light.set_x(static_cast<float>(v[0]));
  light.set_y(static_cast<float>(v[1]));
  light.set_z(static_cast<float>(v[2]));
  if (v.size() == 6) {
    light.mutable_color()->set_r(static_cast<float>(v[3]));
    light.mutable_color()->set_g(static_cast<float>(v[4]));
    light.mutable_color()->set_b(static_cast<float>(v[5]));
  }
  return light;
}

void ParseSize(const std::string& text, int* width, int* height) {
  const size_t x = text.find('x');
  const auto w = x == std::string::npos ? std::nullopt : ParseInt(text.substr(0, x));
  const auto h = x == std::string::npos ? std::nullopt : ParseInt(text.substr(x + 1));
  if (!w || !h || *w <= 0 || *h <= 0)
    throw std::invalid_argument("size '" + text + "': expected WxH with positive integers, e.g. 512x512");
  *width = *w;
  *height = *h;
}

v1::RenderRequest::Background ParseBackground(const std::string& text) {
  const auto v = Numbers(text, text, "R,G,B[,A] in [0, 1]");
  if (v.size() != 3 && v.size() != 4)
    throw std::invalid_argument("background '" + text + "': expected R,G,B[,A] in [0, 1]");
  v1::RenderRequest::Background b;
  b.set_r(static_cast<float>(v[0]));
  b.set_g(static_cast<float>(v[1]));
  b.set_b(static_cast<float>(v[2]));
  b.set_a(v.size() == 4 ? static_cast<float>(v[3]) : 1.f);
  return b;
}

}  // namespace textile::render

#pragma once

#include <string>

#include "proto/textile/v1/render.pb.h"

namespace textile::render {

// The text forms textile-render takes (docs/render.md); each throws
// std::invalid_argument quoting the text and saying what was expected. Numbers are parsed
// strictly (no trailing characters, no NaN).
//   camera:  "orbit:AZ,EL,DIST" (degrees, degrees, units) or "top"
//   light:   "dir:X,Y,Z[,R,G,B]" or "point:X,Y,Z[,R,G,B]"
//   size:    "WxH"
//   colour:  "R,G,B[,A]" in [0, 1]
void ParseCamera(const std::string& text, v1::Camera* camera);
v1::Light ParseLight(const std::string& text);
void ParseSize(const std::string& text, int* width, int* height);
v1::RenderRequest::Background ParseBackground(const std::string& text);

}  // namespace textile::render

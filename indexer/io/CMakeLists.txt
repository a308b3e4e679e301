# textile::io: the file formats every tool reads and writes (docs/formats.md).
textile_add_library(NAME io
  SRCS npy.cc image_header.cc diligent_format.cc png_fast_decode.cc catalogue.cc surface_io.cc
  DEPS textile::core textile::store opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::LIBDEFLATE ZLIB::ZLIB)

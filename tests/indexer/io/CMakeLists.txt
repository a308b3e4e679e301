textile_add_test(NAME npy_test SRCS npy_test.cc DEPS textile::io textile::testing)
textile_add_test(NAME diligent_format_test SRCS diligent_format_test.cc DEPS textile::io textile::testing)
textile_add_test(NAME catalogue_test SRCS catalogue_test.cc DEPS textile::io textile::testing)
textile_add_test(NAME surface_io_test SRCS surface_io_test.cc DEPS textile::io textile::testing)
textile_add_test(NAME png_fast_decode_test SRCS png_fast_decode_test.cc
  DEPS textile::io textile::testing PNG::PNG PkgConfig::LIBDEFLATE)
textile_add_test(NAME image_header_test SRCS image_header_test.cc
  DEPS textile::io textile::testing ZLIB::ZLIB)

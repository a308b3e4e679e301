# textile::render: the render worker (docs/render.md): headless EGL, Bezier geometry,
# relief and shadow mapping, a CPU reference, the render cache and queue, the gRPC service.
textile_add_library(NAME render
  SRCS egl_context.cc bezier_patch.cc teapot_data.cc geometry.cc tessellation.cc camera.cc
       scene.cc sample_maps.cc shader_program.cc relief_mapping.cc shaders.cc shadow_map.cc
       renderer.cc cpu_reference.cc render_request.cc render_cache.cc render_queue.cc map_source.cc
       previewer.cc render_service.cc request_text.cc png_encoding.cc
  DEPS textile::store textile::io textile::serving textile::render_proto opencv_core glm::glm
  PRIVATE_DEPS OpenGL::EGL OpenGL::OpenGL PNG::PNG opencv_imgproc opencv_imgcodecs)
add_subdirectory(tools)

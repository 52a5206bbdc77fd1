# ftasim_render_output: where rendered frames go (one PNG, numbered PNGs, or MP4 through ffmpeg).
find_package(PNG REQUIRED)
add_library(ftasim_render_output STATIC
  frame_sink.cpp
  png_file.cpp
)
# libpng stays inside png_file.cpp; ffmpeg is a program run at render time, not a library.
target_link_libraries(ftasim_render_output PUBLIC ftasim_replay PRIVATE PNG::PNG)

# ftasim_render: replays drawn offscreen with OpenGL ES 3 through EGL (Mesa's llvmpipe here, a
# vendor's EGL where there is one). GLES 3.0 needs no function loader: libGLESv2 exports it all.
find_package(Freetype REQUIRED)
find_library(EGL_LIBRARY EGL REQUIRED)
find_library(GLES_LIBRARY GLESv2 REQUIRED)
add_library(ftasim_render STATIC
  egl_context.cpp
  font_atlas.cpp
  scene.cpp
  renderer.cpp
  fxaa.cpp
  camera_rig.cpp
  replay_scene.cpp
  replay_values.cpp
  force_ramp.cpp
  truss_scene.cpp
)
target_link_libraries(ftasim_render PUBLIC ftasim_replay ftasim_assembly ftasim_render_output fmt::fmt
                      PRIVATE TBB::tbb Freetype::Freetype ${EGL_LIBRARY} ${GLES_LIBRARY})

# The eye views (issue 12 item 2; seed §3.4): cameras at the eye PoIs and the scene and body
# tessellated for drawing are part of veritas_sim (no GL); the renderer itself is the small static
# library veritas_render, the only one that links Mesa's OSMesa (software OpenGL, no display), so
# that only what renders pulls GL in. It links veritas_sim, not the other way round.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/render/eye_camera.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/render/eye_scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/render/target_visibility.cpp
)
add_library(veritas_render STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/render/eye_renderer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/render/eye_frames.cpp)
add_library(veritas::render ALIAS veritas_render)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
target_link_libraries(veritas_render PUBLIC veritas_sim PRIVATE PkgConfig::OSMESA veritas_warnings)

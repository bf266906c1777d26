# The scene module (seed §4): description, validation, meshes, and the run's scene state.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/scene_description.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/scene_validation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/scene_mesh.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/scene.cpp
)

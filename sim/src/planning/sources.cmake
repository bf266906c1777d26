# The Collision Avoidance Manager's motion planners (seed §3.3.1) on OMPL. OMPL's headers are a
# system include of this library only (they stay out of the public headers: motion_planner.hpp
# hides them behind its Impl), so users of veritas::sim need no OMPL include path.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planning/motion_planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planning/planning_world.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planning/roadmap_store.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planning/ompl_harness.cpp
)
find_package(ompl REQUIRED CONFIG)
# Only OMPL's own include directory: OMPL_INCLUDE_DIRS also lists /usr/include, which as a system
# include breaks libstdc++'s #include_next.
target_include_directories(veritas_sim SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
# libompl alone: OMPL_LIBRARIES also names Boost's development libraries (serialization, filesystem),
# which libompl-dev does not install; libompl.so carries its own dependencies on their runtimes.
find_library(VERITAS_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)
target_link_libraries(veritas_sim PRIVATE ${VERITAS_OMPL_LIBRARY})

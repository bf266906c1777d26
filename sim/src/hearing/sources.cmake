# The Hearing Model (seed §3.5): audiogram filters on OpenCV's DFT, WAV files, audibility, scene sounds at the ears.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hearing/hearing_filter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hearing/wav_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hearing/audibility.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hearing/scene_sound.cpp
)

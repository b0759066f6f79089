subdiv_embed_shaders(TARGET subdiv_shaders
  SOURCES mask_level.comp ifs_level.comp ifs_unrolled.comp copy.comp expand.comp
  WORDS64 mask_level.comp ifs_unrolled.comp copy.comp expand.comp
  TEXEL mask_level.comp ifs_unrolled.comp copy.comp expand.comp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/kernel_params.h ${CMAKE_CURRENT_SOURCE_DIR}/spec_constants.h
           ${CMAKE_CURRENT_SOURCE_DIR}/scalar.glsl ${CMAKE_CURRENT_SOURCE_DIR}/words.glsl)

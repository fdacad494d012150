# One static library per engine module; dependencies point downwards only:
# core <- scene, image, platform, gl <- passes <- render.
function(ml_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT M_SOURCES)
    return()  # module not written yet
  endif()
  add_library(${name} STATIC ${M_SOURCES})
  target_include_directories(${name} PUBLIC "${CMAKE_SOURCE_DIR}/engine" "${CMAKE_SOURCE_DIR}/glsl")
  target_compile_options(${name} PRIVATE ${ML_WARNINGS})
  target_link_libraries(${name} PUBLIC ${M_DEPS})
endfunction()

file(GLOB ML_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
ml_module(ml_core SOURCES ${ML_CORE_SOURCES} DEPS nlohmann_json::nlohmann_json glm::glm)

file(GLOB ML_SCENE_SOURCES CONFIGURE_DEPENDS scene/*.cpp)
if(MANYLIGHTS_FUZZ)
  # tinygltf from its header, instrumented (scene/fuzz/TinyGltfImplementation.cpp), instead of the shared library.
  list(APPEND ML_SCENE_SOURCES scene/fuzz/TinyGltfImplementation.cpp)
  ml_module(ml_scene SOURCES ${ML_SCENE_SOURCES} DEPS ml_core OpenVDB::openvdb ${STB_LIBRARY})
  target_include_directories(ml_scene SYSTEM PRIVATE /usr/include/stb)
else()
  ml_module(ml_scene SOURCES ${ML_SCENE_SOURCES} DEPS ml_core TinyGLTF::TinyGLTF OpenVDB::openvdb)
endif()
if(MANYLIGHTS_FUZZ)
  # oneTBB's concurrent_hash_map (inlined from OpenVDB's headers) casts sentinel integers to pointers: the alignment
  # check stays on but recoverable in this file, so tests/fuzz/ubsan.supp can silence exactly those reports.
  set_source_files_properties(scene/VdbLoader.cpp PROPERTIES COMPILE_OPTIONS "-fsanitize-recover=alignment")
endif()

file(GLOB ML_IMAGE_SOURCES CONFIGURE_DEPENDS image/*.cpp)
ml_module(ml_image SOURCES ${ML_IMAGE_SOURCES}
          DEPS ml_core OpenEXR::OpenEXR Imath::Imath PkgConfig::OCIO ${STB_LIBRARY})

file(GLOB ML_PLATFORM_SOURCES CONFIGURE_DEPENDS platform/*.cpp)
ml_module(ml_platform SOURCES ${ML_PLATFORM_SOURCES}
          DEPS ml_core ml_glad PkgConfig::EGL PkgConfig::OSMESA glfw ${CMAKE_DL_LIBS})

file(GLOB ML_GL_SOURCES CONFIGURE_DEPENDS gl/*.cpp)
ml_module(ml_gl SOURCES ${ML_GL_SOURCES} DEPS ml_core ml_glad)
if(TARGET ml_gl)
  target_compile_definitions(ml_gl PRIVATE ML_GLSL_DIR="${ML_GLSL_DIR}")
endif()

file(GLOB ML_PASS_SOURCES CONFIGURE_DEPENDS passes/*/*.cpp)
ml_module(ml_passes SOURCES ${ML_PASS_SOURCES} DEPS ml_gl ml_scene ml_image embree)

file(GLOB ML_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
ml_module(ml_render SOURCES ${ML_RENDER_SOURCES} DEPS ml_passes ml_platform)
